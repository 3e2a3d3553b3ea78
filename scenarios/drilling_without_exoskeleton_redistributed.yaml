# As drilling_without_exoskeleton.yaml (study 3), with the human's redistributed demand
# (docs/human_fmu.md, "The redistributed demand"); docs/studies.md compares it with the paper's law.
extends: drilling_without_exoskeleton.yaml
description: latent-space control with the redistributed demand, no exoskeleton (drill held in the hand), process wrench on
parameters:
  human:
    demand: redistributed
    # Start at rest under this law (docs/human_fmu.md, "Starting at rest"); to recompute them:
    # exocosim equilibrium scenarios/drilling_without_exoskeleton_redistributed.yaml --write
    q_H0: [-0.5951656959, 0.1391164389, 0.5077957889, 0.9291298674, -0.063122423, -0.1890209203, 0.9349302486, 0.3955584469, -0.8352231947, 1.4687304, 0.8255206783, -0.3015647752]
    u_0: [0.228554, 0.309193, 0.379097, 0, 0, 0.002834, 0.028719, 0, 0, 0.357716, 0, 0, 0.002421, 0.207125, 0.772954, 0.744013, 0.609771, 0, 0, 0, 0, 0, 0, 0.004886, 0.373308, 0, 0, 0.210231, 0, 0, 0, 0.142157, 0.072041, 0.167366, 0, 0.082723, 0, 0, 0, 0, 0.082791, 0.09782]
output: drilling_without_exoskeleton_redistributed.csv
