# Drilling with the exoskeleton: the system of Fig. 4 of Kuehn et al. (SIMPAR 2018).
# Connections, power bonds, the initial handle pose (taken from the hand) and the Gauss-Seidel order
# are the Fig. 4 defaults of master/topology.py. The coupling (eq. 12-14: k_t = 5 kN/m,
# k_r = 2.86 kN m/deg) and the process wrench (eq. 15: [0 0 -10] N, [0 0 -2] N m over two drilling
# cycles) use the paper's values, which are their FMUs' defaults. The latent-space trajectory
# (q_Ld, qd_Ld) is to be fed from a table once the synergy data set exists; until then the human
# holds its mean posture.
description: drilling with exoskeleton assistance (Fig. 4 system, paper parameters)
fmus:
  human: human
  coupling: coupling
  exoskeleton: exoskeleton
  process: process
parameters:
  human: {mode: latent}
  exoskeleton: {mode: gravity_compensation}
start: 0.0
stop: 10.0
step: 1.0e-3
algorithm: {name: gauss_seidel}
record:
  variables: [human.q_H, human.qd_H, human.hand_pose, human.u, human.xi, human.q_L,
              exoskeleton.q_E, exoskeleton.tau_m, exoskeleton.handle_pose,
              coupling.F_Hc, coupling.r, coupling.phi, coupling.energy, coupling.power,
              process.F_Ee]
  interval: 0.01
output: drilling.csv
