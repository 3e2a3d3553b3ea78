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
    q_H0: [-0.5946482143, 0.1384782332, 0.5038699335, 0.9282868237, -0.0598465257, -0.1875760451, 0.9360760394, 0.3952885495, -0.8354184963, 1.468765056, 0.8267153614, -0.301234258]
    u_0: [1, 0.15619, 0.508717, 0, 0, 0, 0.002504, 0, 0, 0.194632, 0, 0.069045, 0, 0.201833, 0.63336, 0.718041, 0.821789, 0, 0, 0, 0, 0, 0, 0.104966, 0.355679, 0, 0.09275, 0.272616, 0, 0, 0, 0.044578, 0.7034, 0.063268, 0, 0.142869, 0, 0.069754, 0, 0, 0.113157, 0.076675]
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
