/* The human motor controller of Fig. 4 (Kuehn et al. 2018): latent-space trajectory control
 * (eq. 6), null-space posture control (eq. 7), the desired muscle forces (eq. 8), the joint-space
 * alternative (eq. 11) and the muscle-force controller that integrates the activations (eq. 9, 10).
 *
 * Muscle-space gains are per muscle (diagonal K, D, T^-1): a muscle's desired force is its gain
 * times its own length error J_M,i Δq, so K is in N/m and D in N s/m.
 *
 * The laws also return their derivatives with respect to q_H and q̇_H: with the paper's stiff
 * gains the muscle-force loop is integrated implicitly (human.c), which needs them. Pure C. */
#ifndef EXOCOSIM_CONTROLLER_H
#define EXOCOSIM_CONTROLLER_H

#include <stdbool.h>

#include "variables.h" /* generated from model.yaml: the numbers of joints and muscles */

#define HUMAN_DOF JOINT_COUNT
#define HUMAN_MUSCLES MUSCLE_COUNT

/* The kinematic synergies of eq. (5): q_H ≈ W q_L + q̄ with the first s columns of W. */
typedef struct {
    int s;
    double W[HUMAN_DOF][HUMAN_DOF];              /* columns s.. are zero */
    double q_bar[HUMAN_DOF];
    double null_projector[HUMAN_DOF][HUMAN_DOF]; /* N N^T = I - W W^T */
} LatentSpace;

/* Set up the latent space from the first s columns of W (row-major 12 x 12). Returns a static
 * description of the problem if those columns are not orthonormal, NULL otherwise. */
const char *latent_space_init(LatentSpace *ls, const double W[HUMAN_DOF][HUMAN_DOF], int s,
                              const double q_bar[HUMAN_DOF]);

/* q_L = W^T (q_H - q̄) and q̇_L = W^T q̇_H; slots s.. are zero. */
void latent_coordinates(const LatentSpace *ls, const double q[HUMAN_DOF],
                        const double qd[HUMAN_DOF], double q_L[HUMAN_DOF],
                        double qd_L[HUMAN_DOF]);

/* Per-muscle stiffness and damping of one control law. */
typedef struct {
    const double *K; /* [N/m], HUMAN_MUSCLES values */
    const double *D; /* [N s/m] */
} MuscleImpedance;

/* Desired forces and, when asked for, their derivatives (rows are zero where F_Md = 0). */
typedef struct {
    double F_Md[HUMAN_MUSCLES];
    double dq[HUMAN_MUSCLES][HUMAN_DOF];  /* ∂F_Md/∂q_H [N/rad] */
    double dqd[HUMAN_MUSCLES][HUMAN_DOF]; /* ∂F_Md/∂q̇_H [N s/rad] */
} DesiredForces;

/* F_Md = max(0, F_ML + F_MP), eq. (6)-(8), at q, q̇ with their latent coordinates q_L, q̇_L
 * (latent_coordinates). */
void desired_forces_latent(const LatentSpace *ls, const double J_M[HUMAN_MUSCLES][HUMAN_DOF],
                           const double q[HUMAN_DOF], const double qd[HUMAN_DOF],
                           const double q_L[HUMAN_DOF], const double qd_L[HUMAN_DOF],
                           const double q_Ld[HUMAN_DOF], const double qd_Ld[HUMAN_DOF],
                           MuscleImpedance trajectory, MuscleImpedance posture,
                           bool derivatives, DesiredForces *out);

/* F_Md = max(0, K_MJ J_M (q_Hd - q_H) + D_MJ J_M (q̇_Hd - q̇_H)), eq. (11). */
void desired_forces_joint(const double J_M[HUMAN_MUSCLES][HUMAN_DOF], const double q[HUMAN_DOF],
                          const double qd[HUMAN_DOF], const double q_d[HUMAN_DOF],
                          const double qd_d[HUMAN_DOF], MuscleImpedance joint,
                          bool derivatives, DesiredForces *out);

/* The rows of the derivatives for the muscles marked in `which` only, after the law ran without
 * derivatives (same state, J_M and gains; out holds its F_Md): the rows it would have given, zero
 * where F_Md = 0. The other rows are left as they are. */
void desired_force_rows_latent(const LatentSpace *ls,
                               const double J_M[HUMAN_MUSCLES][HUMAN_DOF],
                               MuscleImpedance trajectory, MuscleImpedance posture,
                               const bool which[HUMAN_MUSCLES], DesiredForces *out);
void desired_force_rows_joint(const double J_M[HUMAN_MUSCLES][HUMAN_DOF], MuscleImpedance joint,
                              const bool which[HUMAN_MUSCLES], DesiredForces *out);

/* One step h of the muscle-force controller u̇ = T^-1 Ψ^-1 (F_Md - F_M), eq. (9), with Ψ from
 * eq. (10) bounded below by psi_min (Ψ vanishes where a muscle cannot produce active force: far
 * from its optimal length or shortening at v_max). u stays in [0, 1]; since u is the integrator's
 * own state, the clip is also the anti-windup.
 *
 * The step is taken in two parts. activation_predict integrates with F_Md at the start of the
 * step; activation_correct then adds the change of F_Md over the step, which the implicit
 * mechanics determined. `gain` is the change of a muscle's force over the step per unit change
 * of its F_Md: h T^-1 Ψ / max(Ψ, psi_min) where u moves freely, 0 where it is clipped. */
typedef struct {
    double u[HUMAN_MUSCLES];     /* predicted u at the end of the step, in [0, 1] */
    double force[HUMAN_MUSCLES]; /* the muscle forces that go with it [N] */
    double gain[HUMAN_MUSCLES];  /* [1] */
} ActivationStep;

void activation_predict(const DesiredForces *desired, const double F_M[HUMAN_MUSCLES],
                        const double psi[HUMAN_MUSCLES], const double psi_min[HUMAN_MUSCLES],
                        const double T_inv[HUMAN_MUSCLES], double h,
                        const double u[HUMAN_MUSCLES], ActivationStep *out);

/* u at the end of the step, given the change of F_Md over it: ∂F_Md/∂q Δq + ∂F_Md/∂q̇ Δq̇. */
void activation_correct(const ActivationStep *step, const double psi[HUMAN_MUSCLES],
                        const double dF_Md[HUMAN_MUSCLES], double u[HUMAN_MUSCLES]);

#endif
