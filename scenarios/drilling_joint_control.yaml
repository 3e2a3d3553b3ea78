# Study 2: as drilling.yaml, but the human tracks all 12 joints of the demonstration with the
# joint-space controller of eq. (11), with the same gains (Sec. V-B).
extends: drilling.yaml
description: joint-space control, exoskeleton with gravity compensation, process wrench on
parameters:
  # Start at rest (docs/human_fmu.md, "Starting at rest"): the posture and activations
  # at which the controller holds the arm; to recompute them:
  # exocosim equilibrium scenarios/drilling_joint_control.yaml --write
  human:
    mode: joint
    q_H0: [-0.5959521399, 0.1400473147, 0.5142221184, 0.9286224541, -0.0680624708, -0.1898415991, 0.9310210756, 0.3990896469, -0.8396265864, 1.470083634, 0.8294586747, -0.3005643706]
    u_0: [0.93985, 0.003815, 0.0929, 0, 0.019424, 0, 0, 0, 0, 0, 0.005913, 0.013423, 0, 0.094705, 0.17069, 0.17598, 0.119655, 0, 0.056763, 0, 0, 1, 0.063394, 0.062701, 0.004614, 0, 0.060552, 0.034199, 0, 0.004145, 0.000873, 0, 0, 0.018997, 0, 0.089249, 0, 0, 0, 0, 0.040991, 0.034418]
tables:
  trajectory: null
  demonstration:
    file: data/drilling_demo.csv
    connect: {q_demo: human.q_Hd, qd_demo: human.qd_Hd}
output: drilling_joint_control.csv
