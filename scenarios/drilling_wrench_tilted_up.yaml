# Sensitivity of the effort to the process wrench's direction (docs/studies.md): the task frame's z
# axis (the drilling direction) tilted 20 deg upwards from world +x (a rotation of 70 deg about y).
extends: drilling.yaml
description: latent-space control, exoskeleton, process wrench with the drilling axis tilted 20 deg up
parameters:
  process: {task_orientation: [0.8191520442889918, 0, 0.573576436351046, 0]}
output: drilling_wrench_tilted_up.csv
