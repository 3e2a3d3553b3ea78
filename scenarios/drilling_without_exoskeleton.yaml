# Study 3: latent-space control without the exoskeleton. The drill (the exoskeleton's payload:
# 4.2 kg) is held in the hand, and the process wrench acts on it.
extends: drilling.yaml
description: latent-space control, no exoskeleton (drill held in the hand), process wrench on
fmus: {exoskeleton: null, coupling: null}
parameters:
  exoskeleton: null
  coupling: null
  # The drill's centre of mass 3 cm ahead of and 8 cm above the grip, in the hand_grip frame
  # (x along the hand, z along the handle towards the thumb): an estimate for a pistol-grip drill.
  human:
    payload_mass: 4.2
    payload_inertia: [0.0168, 0.0168, 0.0168]
    payload_offset: [0.03, 0, 0.08]
    # Start at rest (docs/human_fmu.md, "Starting at rest"): the posture and activations at which
    # the controller holds the arm, written by `exocosim equilibrium scenarios/drilling_without_exoskeleton.yaml`.
    q_H0: [-0.5950240865, 0.1388535757, 0.5055388438, 0.9287692967, -0.06106536, -0.1878479148, 0.9357195577, 0.3948278489, -0.8359298548, 1.469004559, 0.8261711513, -0.3013448667]
    u_0: [1, 0.075162, 0.436706, 0, 0, 0.079588, 0.172952, 0, 0, 0.321163, 0, 0.058468, 0, 0.324694, 0.61367, 0.690154, 0.704192, 0, 0, 0, 0, 0, 0, 0.104393, 0.242205, 0, 0.035856, 0.290221, 0, 0, 0, 0.010808, 0.390529, 0.070856, 0, 0.231881, 0, 0, 0, 0, 0.096743, 0.062164]
  # process.fmu gives the moment about the bit tip E_e; the hand takes it about H_c:
  # m_Hc = m + r x f with r = (0.2, 0, 0.08) m from the grip to the bit tip (world; the hand keeps
  # its orientation) and f = (-10, 0, 0) N (the task frame's z is the drilling direction, world +x),
  # so (-2, 0, 0) N m becomes (-2, -0.8, 0) N m: in the task frame (0, -0.8, -2) N m.
  process: {moment: [0, -0.8, -2]}
connections:
  - process.F_Ee -> human.F_hand
record:
  variables: [human.q_H, human.qd_H, human.q_L, human.u, human.xi, human.hand_pose, process.F_Ee]
output: drilling_without_exoskeleton.csv
