# The coupling-stiffness study (the paper's Fig. 6) as a sweep: the hand moves 10 cm along y and back
# (../coupling_stiffness.yaml) and the gravity-compensated exoskeleton follows through the coupling
# spring, for multiples of the paper's stiffness k_t = 5 kN/m, k_r = 2.86 kN m/deg (eq. 13-14). The
# peaks of the spring's offset and wrench are taken from the start of the hand's motion.
#   exocosim sweep scenarios/sweeps/coupling_stiffness.yaml
description: coupling stiffness k_t, k_r from 0.1 to 100 times the paper's
scenario: ../coupling_stiffness.yaml
factors:
  stiffness:
    values: [0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0]
    scales: [coupling.k_t, coupling.k_r]
metrics: [peak_offset, peak_rotation, peak_force, peak_moment, energy_residual, wall_time,
          real_time_factor]
save_results: true   # the offset over time of each stiffness, as Fig. 6 draws it
