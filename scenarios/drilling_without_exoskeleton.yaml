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
    # Start at rest (docs/human_fmu.md, "Starting at rest"): the posture and activations
    # at which the controller holds the arm; to recompute them:
    # exocosim equilibrium scenarios/drilling_without_exoskeleton.yaml --write
    q_H0: [-0.5950241536, 0.1388534327, 0.5055371882, 0.9287699819, -0.0610639162, -0.1878461195, 0.9357215917, 0.3948235415, -0.8359351923, 1.46900869, 0.8261787547, -0.3016002636]
    u_0: [1, 0.075219, 0.436752, 0, 0, 0.079508, 0.17283, 0, 0, 0.321115, 0, 0.058505, 0, 0.325383, 0.613885, 0.690269, 0.703593, 0, 0, 0, 0, 0, 0, 0.104401, 0.242267, 0, 0.03515, 0.289585, 0, 0, 0, 0.010225, 0.382026, 0.070205, 0, 0.230638, 0, 0, 0, 0, 0.096033, 0.084689]
  # process.fmu gives the moment about the bit tip E_e; the hand takes it about H_c:
  # m_Hc = m + r x f with r = (0.2, 0, 0.08) m from the grip to the bit tip (world; the hand keeps
  # its orientation) and f = (-10, 0, 0) N (the task frame's z is the drilling direction, world +x),
  # so (-2, 0, 0) N m becomes (-2, -0.8, 0) N m: in the task frame (0, -0.8, -2) N m.
  process: {moment: [0, -0.8, -2]}
connections:
  - process.F_Ee -> human.F_hand
record:
  variables: [human.q_H, human.qd_H, human.q_L, human.u, human.xi, human.F_M, human.Psi, human.F_Md,
              human.l_M, human.hand_pose, process.F_Ee]
output: drilling_without_exoskeleton.csv
