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
    q_H0: [-0.5945848724, 0.1383659055, 0.5053216788, 0.9287565931, -0.0614365909, -0.188349481, 0.9351221315, 0.3955991208, -0.8351381045, 1.468711008, 0.8255654857, -0.301988255]
    u_0: [1, 0.074185, 0.436944, 0, 0, 0.080537, 0.173176, 0, 0, 0.320953, 0, 0.058529, 0, 0.325557, 0.613536, 0.690232, 0.703816, 0, 0, 0, 0, 0, 0, 0.104592, 0.242221, 0, 0.033633, 0.289949, 0, 0, 0, 0.010286, 0.383051, 0.070217, 0, 0.230562, 0, 0, 0, 0, 0.096539, 0.085032]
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
