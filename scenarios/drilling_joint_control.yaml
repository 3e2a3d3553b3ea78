# Study 2: as drilling.yaml, but the human tracks all 12 joints of the demonstration with the
# joint-space controller of eq. (11), with the same gains (Sec. V-B).
extends: drilling.yaml
description: joint-space control, exoskeleton with gravity compensation, process wrench on
parameters:
  human: {mode: joint}
tables:
  trajectory: null
  demonstration:
    file: data/drilling_demo.csv
    connect: {q_demo: human.q_Hd, qd_demo: human.qd_Hd}
output: drilling_joint_control.csv
