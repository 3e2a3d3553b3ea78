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
    q_H0: [-0.5959581217, 0.1400523238, 0.5142199934, 0.9286254893, -0.0680628015, -0.1898275864, 0.9310161852, 0.3990816231, -0.8396246084, 1.470073633, 0.8294616724, -0.3005573672]
    u_0: [0.939842, 0.003824, 0.092895, 0, 0.019395, 0, 0, 0, 0, 0, 0.00591, 0.013426, 0, 0.0947, 0.170699, 0.175988, 0.119663, 0, 0.056763, 0, 0, 1, 0.06342, 0.062708, 0.004628, 0, 0.060562, 0.034192, 0, 0.004145, 0.000873, 0, 0, 0.018997, 0, 0.08925, 0, 0, 0, 0, 0.040991, 0.034419]
tables:
  trajectory: null
  demonstration:
    file: data/drilling_demo.csv
    connect: {q_demo: human.q_Hd, qd_demo: human.qd_Hd}
output: drilling_joint_control.csv
