/* The redistributed demand, an option of the human FMU (`demand: redistributed`): the joint torque
 * that the paper's muscle-space law asks for, shared among the muscles by their current strength.
 *
 * The paper's law (eq. 6-8, 11) asks each muscle for its gain times its own length error, whatever
 * the muscle can give; weak muscles then sit at u = 1 while strong ones nearby idle. This keeps the
 * law's joint torque tau_d = J_M^T F_Md and replaces F_Md by the forces that make tau_d with the
 * least sum of squared activations (the criterion of static optimization):
 *
 *   F_d = F_P + Ψ u_d,   u_d = argmin Σ u_i²  subject to  J_M^T (F_P + Ψ u_d) = tau_d,  u_d >= 0,
 *
 * F_P the passive forces and Ψ the force-activation slopes (eq. 10) at the current state. Eq. 9 and
 * 10 then drive u towards u_d. Its optimality conditions give u_d,i = max(0, Ψ_i J_M,i λ) with a
 * multiplier λ (one per joint) that solves
 *
 *   Σ_i Ψ_i J_M,i^T max(0, Ψ_i J_M,i λ) + ε λ = tau_d - J_M^T F_P,
 *
 * the gradient of a convex piecewise quadratic function of λ, minimised by Newton's method with
 * a line search (each iteration one 12 x 12 solve; finished when the set of pulling muscles no
 * longer changes). ε, a millionth of the system's mean diagonal, keeps it solvable when the pulling
 * muscles span fewer than 12 joints; where tau_d lies outside what pulling muscles can make, the
 * result is the nearest torque they can. Pure C. */
#ifndef EXOCOSIM_REDISTRIBUTION_H
#define EXOCOSIM_REDISTRIBUTION_H

#include <stdbool.h>

#include "controller.h"

/* Replaces desired->F_Md (the paper's eq. 8 or 11) by F_d above, and with `derivatives` its
 * derivatives too: dF_d = Ψ_i J_M,i H^-1 J_M^T dF_Md for the pulling muscles (H the Newton
 * system at the solution; Ψ, F_P and J_M held over the step, as the paper's law holds J_M).
 * psi and passive are Ψ and F_P [N]. lambda is the multiplier: its value at a nearby state
 * (the previous step's) or zeros on entry, the solution on return; the start changes only how
 * many iterations are needed, not the optimum. Returns false if Newton's method did not converge
 * within its iterations (F_d is then that of its last iterate). */
bool redistribute_demand(const double J_M[HUMAN_MUSCLES][HUMAN_DOF],
                         const double psi[HUMAN_MUSCLES], const double passive[HUMAN_MUSCLES],
                         bool derivatives, double lambda[HUMAN_DOF], DesiredForces *desired);

#endif
