# Study 5: as drilling_without_exoskeleton.yaml without the process wrench.
extends: drilling_without_exoskeleton.yaml
description: latent-space control, no exoskeleton (drill held in the hand), no process wrench
parameters:
  process: {cycles: 0}
output: drilling_without_exoskeleton_no_process.csv
