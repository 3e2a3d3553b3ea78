# The k_r unit question (docs/studies.md): the paper gives k_r = 2.86 kN m/deg, which makes the grip
# rigid (a hand rotated 0.01 deg against the handle would feel 29 N m); 2.86 N m/deg = 163.9 N m/rad
# is a plausible grip stiffness. This run takes the latter; k_t stays the paper's 5 kN/m.
extends: drilling.yaml
description: latent-space control, exoskeleton, process wrench, rotational coupling stiffness 2.86 N m/deg
parameters:
  coupling: {k_r: [163.866, 163.866, 163.866]}
output: drilling_compliant_grip.csv
