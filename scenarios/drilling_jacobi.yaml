# drilling.yaml under a Jacobi exchange, the stepping of most FMI masters (libcosim's fixed step,
# `exocosim export-ssp` of this file): every FMU steps on its partners' outputs of the step's start.
# At the paper's coupling stiffness the algebraic spring-damper diverges so (its wrench reaches the
# sides one exchange late); the coupling is a transmission line instead, of the same stiffness, whose
# delay is twice the communication step (docs/coupling_and_process.md, "Under a Jacobi exchange").
extends: drilling.yaml
description: drilling.yaml under a Jacobi exchange, the coupling as a transmission line
parameters:
  coupling: {line_delay: 2.0e-3}
  human: {port_wave: true}
  exoskeleton: {port_wave: true}
algorithm: {name: jacobi}
output: drilling_jacobi.csv
