# Study 2: as drilling.yaml, but the human tracks all 12 joints of the demonstration with the
# joint-space controller of eq. (11), with the same gains (Sec. V-B).
extends: drilling.yaml
description: joint-space control, exoskeleton with gravity compensation, process wrench on
parameters:
  # Start at rest (docs/human_fmu.md, "Starting at rest"): the posture and activations at which
  # the controller holds the arm, written by `exocosim equilibrium scenarios/drilling_joint_control.yaml`.
  human:
    mode: joint
    q_H0: [-0.5943565998, 0.1382073934, 0.5143460008, 0.9219298366, -0.0709623817, -0.1882140261, 0.9315097384, 0.3992608726, -0.8395696529, 1.469879038, 0.8296437397, -0.3002401844]
    u_0: [1, 0.017343, 0.267197, 0, 0, 0, 0, 0, 0, 0, 0.033189, 0.026154, 0, 0.017373, 0.199937, 0.205404, 0.185705, 0, 0.010873, 0, 0, 1, 0.120364, 0.021321, 0.102293, 0, 0.173616, 0.040071, 0, 0, 0, 0.017064, 0.273504, 0.025378, 0, 0.05881, 0, 0.024126, 0, 0, 0.047319, 0.031539]
tables:
  trajectory: null
  demonstration:
    file: data/drilling_demo.csv
    connect: {q_demo: human.q_Hd, qd_demo: human.qd_Hd}
output: drilling_joint_control.csv
