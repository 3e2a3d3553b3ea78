# Sensitivity of the effort to the process wrench's direction (docs/studies.md): the paper's
# [0 0 -10] N, [0 0 -2] N m in a task frame whose z axis points out of the wall (world -x), so the
# force pushes the tool into the wall instead of back at the person (the default, drilling.yaml).
extends: drilling.yaml
description: latent-space control, exoskeleton, process wrench with the task frame reversed (z = world -x)
parameters:
  process: {task_orientation: [0.7071067811865476, 0, -0.7071067811865476, 0]}
output: drilling_wrench_reversed.csv
