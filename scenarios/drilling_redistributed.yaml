# As drilling.yaml (study 1), with the human's redistributed demand (docs/human_fmu.md, "The
# redistributed demand"): the joint torque that the paper's law asks for, shared among the muscles by
# the least sum of squared activations instead of each muscle's own length error. Not the paper's
# law; docs/studies.md compares the two.
extends: drilling.yaml
description: latent-space control with the redistributed demand, exoskeleton with gravity compensation, process wrench on
parameters:
  human:
    demand: redistributed
    # Start at rest under this law (docs/human_fmu.md, "Starting at rest"); to recompute them:
    # exocosim equilibrium scenarios/drilling_redistributed.yaml --write
    q_H0: [-0.595167009, 0.1387122407, 0.5111142933, 0.9286145383, -0.0667977679, -0.189792152, 0.933649503, 0.3973972739, -0.8392763194, 1.46882013, 0.8265600099, -0.301129394]
    u_0: [1, 0.002624, 0.091777, 0, 0, 0, 0, 0, 0, 0, 0.04529, 0.023626, 0, 0.102699, 0.196119, 0.164905, 0.067986, 0, 0.031967, 0, 0, 0.67334, 0.126315, 0, 0.019926, 0, 0, 0.067025, 0, 0.009, 0.002185, 0, 0.003693, 0.046072, 0, 0.030892, 0.001808, 0, 0, 0, 0.035701, 0.039914]
output: drilling_redistributed.csv
