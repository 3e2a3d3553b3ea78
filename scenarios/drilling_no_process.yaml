# Study 4: as drilling.yaml without the process wrench (free movement through the same path).
extends: drilling.yaml
description: latent-space control, exoskeleton with gravity compensation, no process wrench
parameters:
  process: {cycles: 0}
output: drilling_no_process.csv
