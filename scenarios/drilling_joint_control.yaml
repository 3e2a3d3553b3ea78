# Study 2: as drilling.yaml, but the human tracks all 12 joints of the demonstration with the
# joint-space controller of eq. (11), with the same gains (Sec. V-B).
extends: drilling.yaml
description: joint-space control, exoskeleton with gravity compensation, process wrench on
parameters:
  # Start at rest (docs/human_fmu.md, "Starting at rest"): the posture and activations at which
  # the controller holds the arm, written by `exocosim equilibrium scenarios/drilling_joint_control.yaml`.
  human:
    mode: joint
    q_H0: [-0.5959523344, 0.1400474174, 0.5142227718, 0.9286227647, -0.0680631397, -0.1898431485, 0.9310208002, 0.3990929437, -0.8396251451, 1.470077858, 0.829441906, -0.300426134]
    u_0: [0.938996, 0.003707, 0.092808, 0, 0.018788, 0, 0, 0, 0, 0, 0.005961, 0.013419, 0, 0.094061, 0.170493, 0.17581, 0.119931, 0, 0.056224, 0, 0, 1, 0.063496, 0.062509, 0.004509, 0, 0.062212, 0.035187, 0, 0.003858, 0.000813, 0, 0, 0.020194, 0, 0.092007, 0, 0, 0, 0, 0.043958, 0.02222]
tables:
  trajectory: null
  demonstration:
    file: data/drilling_demo.csv
    connect: {q_demo: human.q_Hd, qd_demo: human.qd_Hd}
output: drilling_joint_control.csv
