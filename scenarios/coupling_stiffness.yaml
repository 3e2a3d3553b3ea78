# Study 6, the coupling-stiffness study (the paper's Fig. 6): the hand H_c is moved 10 cm along y
# and back (a prescribed pose, data/lateral_hand_motion.csv) and the gravity-compensated
# exoskeleton follows through the coupling spring. `exocosim study` runs this file for several
# stiffnesses k_t, k_r (multiples of the paper's, set here) and plots the offset H_c - E_c.
description: hand moved along y, exoskeleton following through the coupling spring
system: paper   # the wiring of the paper's Fig. 4 (master/paper/topology.py)
fmus:
  coupling: coupling
  exoskeleton: exoskeleton
parameters:
  coupling:
    k_t: [5000, 5000, 5000]            # N/m, the paper's
    k_r: [163866, 163866, 163866]      # N m/rad = 2.86 kN m/deg, the paper's
  exoskeleton:
    mode: gravity_compensation
    init_from_handle_pose: true        # the handle starts at the hand: the spring starts relaxed
    handle_pose_init: [0.375, -0.2, 0.0, 0.965926, 0, -0.258819, 0]
tables:
  hand:
    file: data/lateral_hand_motion.csv
    connect: {hand_pose: coupling.hand_pose, hand_twist: coupling.hand_twist}
stop: 4.0
step: 1.0e-3    # the exoskeleton integrates the spring implicitly (docs/coupling_and_process.md)
record:
  interval: 0.005
  variables: [coupling.r, coupling.phi, coupling.F_Hc, coupling.hand_pose, exoskeleton.handle_pose,
              exoskeleton.q_E, exoskeleton.tau_m]
output: coupling_stiffness.csv
