# The monolithic reference of drilling.yaml: the same human, exoskeleton, coupling spring-damper and
# process wrench, but the human and the exoskeleton are integrated as one system. Each step is one
# linearly implicit Euler step of all 18 coordinates together, with the coupling spring taken at the
# end of the step (no exchange lag between them); the coupling and process FMUs are evaluated every
# step. Its step is a sixteenth of the paper scenario's, so that its own discretization error is
# small against the co-simulation's (docs/performance.md, "Monolithic reference", measures both).
extends: drilling.yaml
description: monolithic reference of the drilling scenario (human and exoskeleton as one system)
step: 6.25e-5
algorithm: {name: monolithic}
output: drilling_monolithic.csv
