/* The human motor controller (see controller.h). */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "controller.h"

/* How far W^T W may be from the identity (rounding of a W written as decimal numbers). */
#define ORTHONORMAL_TOLERANCE 1e-6

const char *latent_space_init(LatentSpace *ls, const double W[HUMAN_DOF][HUMAN_DOF], int s,
                              const double q_bar[HUMAN_DOF]) {
    if (s < 1 || s > HUMAN_DOF) return "s must be between 1 and 12";
    memset(ls, 0, sizeof *ls);
    ls->s = s;
    memcpy(ls->q_bar, q_bar, sizeof ls->q_bar);
    for (int i = 0; i < HUMAN_DOF; i++)
        for (int k = 0; k < s; k++) ls->W[i][k] = W[i][k];
    for (int a = 0; a < s; a++)
        for (int b = 0; b < s; b++) {
            double dot = 0;
            for (int i = 0; i < HUMAN_DOF; i++) dot += ls->W[i][a] * ls->W[i][b];
            if (fabs(dot - (a == b)) > ORTHONORMAL_TOLERANCE)
                return "the first s columns of W must be orthonormal (W^T W = I)";
        }
    /* Any orthonormal basis N of the null space of W^T completes W to an orthonormal basis of
     * R^12, so N N^T = I - W W^T: eq. (7) needs only this projector, not N itself. */
    for (int i = 0; i < HUMAN_DOF; i++)
        for (int j = 0; j < HUMAN_DOF; j++) {
            double wwt = 0;
            for (int k = 0; k < s; k++) wwt += ls->W[i][k] * ls->W[j][k];
            ls->null_projector[i][j] = (i == j) - wwt;
        }
    return NULL;
}

void latent_coordinates(const LatentSpace *ls, const double q[HUMAN_DOF],
                        const double qd[HUMAN_DOF], double q_L[HUMAN_DOF],
                        double qd_L[HUMAN_DOF]) {
    for (int k = 0; k < HUMAN_DOF; k++) {
        q_L[k] = 0;
        qd_L[k] = 0;
        for (int i = 0; i < HUMAN_DOF && k < ls->s; i++) {
            q_L[k] += ls->W[i][k] * (q[i] - ls->q_bar[i]);
            qd_L[k] += ls->W[i][k] * qd[i];
        }
    }
}

static void mat_vec12(const double A[HUMAN_DOF][HUMAN_DOF], const double x[HUMAN_DOF],
                      double y[HUMAN_DOF]) {
    for (int i = 0; i < HUMAN_DOF; i++) {
        y[i] = 0;
        for (int j = 0; j < HUMAN_DOF; j++) y[i] += A[i][j] * x[j];
    }
}

static double dot12(const double a[HUMAN_DOF], const double b[HUMAN_DOF]) {
    double sum = 0;
    for (int j = 0; j < HUMAN_DOF; j++) sum += a[j] * b[j];
    return sum;
}

/* A row of a muscle that does not pull. */
static void zero_row(DesiredForces *out, int m) {
    for (int j = 0; j < HUMAN_DOF; j++) out->dq[m][j] = out->dqd[m][j] = 0;
}

/* Keep the muscles that pull (F_Md = max(0, F_lin), eq. 8); the others have zero derivatives. */
static void clip_at_zero(const double F_lin[HUMAN_MUSCLES], DesiredForces *out) {
    for (int m = 0; m < HUMAN_MUSCLES; m++) {
        out->F_Md[m] = F_lin[m] > 0 ? F_lin[m] : 0;
        if (F_lin[m] <= 0) zero_row(out, m);
    }
}

/* A muscle's rows of ∂F/∂q and ∂F/∂q̇ of eq. (6)-(7) before the clip: with N N^T = I - W W^T,
 * ∂F/∂q = -(K_ML J_M W W^T + K_MP J_M N N^T) = -(K_ML (J_M - J_M N N^T) + K_MP J_M N N^T), and
 * so with the dampings for q̇. A muscle crosses only some joints: the zeros of its row of J_M are
 * skipped. The rows are distinct arrays (restrict), so the compiler takes the joints in pairs. */
static void latent_derivative_rows(const double *restrict J,
                                   const double (*restrict P)[HUMAN_DOF], double K_L, double K_P,
                                   double D_L, double D_P, double *restrict dq,
                                   double *restrict dqd) {
    double along_P[HUMAN_DOF] = {0};
    for (int i = 0; i < HUMAN_DOF; i++) {
        if (J[i] == 0) continue;
        for (int j = 0; j < HUMAN_DOF; j++) along_P[j] += J[i] * P[i][j];
    }
    for (int j = 0; j < HUMAN_DOF; j++) {
        double along_W = J[j] - along_P[j];
        dq[j] = -(K_L * along_W + K_P * along_P[j]);
        dqd[j] = -(D_L * along_W + D_P * along_P[j]);
    }
}

void desired_forces_latent(const LatentSpace *ls, const double J_M[HUMAN_MUSCLES][HUMAN_DOF],
                           const double q[HUMAN_DOF], const double qd[HUMAN_DOF],
                           const double q_L[HUMAN_DOF], const double qd_L[HUMAN_DOF],
                           const double q_Ld[HUMAN_DOF], const double qd_Ld[HUMAN_DOF],
                           MuscleImpedance trajectory, MuscleImpedance posture,
                           bool derivatives, DesiredForces *out) {
    double e_L[HUMAN_DOF], ed_L[HUMAN_DOF];
    for (int k = 0; k < HUMAN_DOF; k++) {
        e_L[k] = k < ls->s ? q_Ld[k] - q_L[k] : 0;
        ed_L[k] = k < ls->s ? qd_Ld[k] - qd_L[k] : 0;
    }
    /* Joint-space directions: W e_L and W ė_L (eq. 6), N N^T (q̄ - q) and N N^T q̇ (eq. 7). */
    double dq_L[HUMAN_DOF], dqd_L[HUMAN_DOF], q_err[HUMAN_DOF], dq_P[HUMAN_DOF], dqd_P[HUMAN_DOF];
    mat_vec12(ls->W, e_L, dq_L);
    mat_vec12(ls->W, ed_L, dqd_L);
    for (int i = 0; i < HUMAN_DOF; i++) q_err[i] = ls->q_bar[i] - q[i];
    mat_vec12(ls->null_projector, q_err, dq_P);
    mat_vec12(ls->null_projector, qd, dqd_P);
    double F_lin[HUMAN_MUSCLES];
    for (int m = 0; m < HUMAN_MUSCLES; m++) {
        double F_ML =
            trajectory.K[m] * dot12(J_M[m], dq_L) + trajectory.D[m] * dot12(J_M[m], dqd_L);
        double F_MP = posture.K[m] * dot12(J_M[m], dq_P) - posture.D[m] * dot12(J_M[m], dqd_P);
        F_lin[m] = F_ML + F_MP;
        if (!derivatives || F_lin[m] <= 0) continue; /* clip_at_zero clears this row */
        latent_derivative_rows(J_M[m], ls->null_projector, trajectory.K[m], posture.K[m],
                               trajectory.D[m], posture.D[m], out->dq[m], out->dqd[m]);
    }
    clip_at_zero(F_lin, out);
}

void desired_force_rows_latent(const LatentSpace *ls,
                               const double J_M[HUMAN_MUSCLES][HUMAN_DOF],
                               MuscleImpedance trajectory, MuscleImpedance posture,
                               const bool which[HUMAN_MUSCLES], DesiredForces *out) {
    for (int m = 0; m < HUMAN_MUSCLES; m++) {
        if (!which[m]) continue;
        if (out->F_Md[m] > 0)
            latent_derivative_rows(J_M[m], ls->null_projector, trajectory.K[m], posture.K[m],
                                   trajectory.D[m], posture.D[m], out->dq[m], out->dqd[m]);
        else
            zero_row(out, m);
    }
}

/* ∂F/∂q = -K_MJ J_M and ∂F/∂q̇ = -D_MJ J_M (eq. 11) before the clip. */
static void joint_derivative_rows(const double J[HUMAN_DOF], double K, double D,
                                  double dq[HUMAN_DOF], double dqd[HUMAN_DOF]) {
    for (int j = 0; j < HUMAN_DOF; j++) {
        dq[j] = -K * J[j];
        dqd[j] = -D * J[j];
    }
}

void desired_force_rows_joint(const double J_M[HUMAN_MUSCLES][HUMAN_DOF], MuscleImpedance joint,
                              const bool which[HUMAN_MUSCLES], DesiredForces *out) {
    for (int m = 0; m < HUMAN_MUSCLES; m++) {
        if (!which[m]) continue;
        if (out->F_Md[m] > 0)
            joint_derivative_rows(J_M[m], joint.K[m], joint.D[m], out->dq[m], out->dqd[m]);
        else
            zero_row(out, m);
    }
}

void desired_forces_joint(const double J_M[HUMAN_MUSCLES][HUMAN_DOF], const double q[HUMAN_DOF],
                          const double qd[HUMAN_DOF], const double q_d[HUMAN_DOF],
                          const double qd_d[HUMAN_DOF], MuscleImpedance joint,
                          bool derivatives, DesiredForces *out) {
    double e[HUMAN_DOF], ed[HUMAN_DOF], F_lin[HUMAN_MUSCLES];
    for (int i = 0; i < HUMAN_DOF; i++) {
        e[i] = q_d[i] - q[i];
        ed[i] = qd_d[i] - qd[i];
    }
    for (int m = 0; m < HUMAN_MUSCLES; m++) {
        F_lin[m] = joint.K[m] * dot12(J_M[m], e) + joint.D[m] * dot12(J_M[m], ed);
        if (!derivatives || F_lin[m] <= 0) continue; /* clip_at_zero clears this row */
        joint_derivative_rows(J_M[m], joint.K[m], joint.D[m], out->dq[m], out->dqd[m]);
    }
    clip_at_zero(F_lin, out);
}

void activation_predict(const DesiredForces *desired, const double F_M[HUMAN_MUSCLES],
                        const double psi[HUMAN_MUSCLES], const double psi_min[HUMAN_MUSCLES],
                        const double T_inv[HUMAN_MUSCLES], double h,
                        const double u[HUMAN_MUSCLES], ActivationStep *out) {
    for (int m = 0; m < HUMAN_MUSCLES; m++) {
        double slope = fmax(psi[m], psi_min[m]);
        double rate = slope > 0 ? h * T_inv[m] / slope : 0; /* du per N of force error */
        double next = u[m] + rate * (desired->F_Md[m] - F_M[m]);
        out->u[m] = fmin(1.0, fmax(0.0, next));
        out->force[m] = F_M[m] + psi[m] * (out->u[m] - u[m]);
        out->gain[m] = next > 0 && next < 1 ? rate * psi[m] : 0;
    }
}

void activation_correct(const ActivationStep *step, const double psi[HUMAN_MUSCLES],
                        const double dF_Md[HUMAN_MUSCLES], double u[HUMAN_MUSCLES]) {
    for (int m = 0; m < HUMAN_MUSCLES; m++) {
        double next = step->u[m];
        if (step->gain[m] > 0) next += step->gain[m] * dF_Md[m] / psi[m];
        u[m] = fmin(1.0, fmax(0.0, next));
    }
}
