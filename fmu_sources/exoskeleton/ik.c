/* Inverse kinematics of the handle for the initial posture (docs/exoskeleton.md, "Initialization").
 *
 * Damped least squares with task priority. The position task (3 rows) comes first; the weighted
 * orientation task (3 rows) acts in the null space of the position task; without orientation
 * (weight 0) a pull towards q_ref fills that null space instead. A joint whose step would leave
 * its range is locked for the iteration, and the step is clamped into the range.
 *
 * The 3rd Arm's forearm points along its last axis, so the handle's distal axis is tied to the arm
 * posture and a hand orientation is in general not reachable together with its position. Each
 * solve therefore ends with a position-only refinement (the position is met to round-off), and
 * several seeds are tried: the best orientation among those that reach the position wins.
 */
#include <math.h>
#include <string.h>

#include "exoskeleton.h"

#define MAX_STEP 0.2          /* rad per iteration */
#define DAMPING_POSITION 1e-3 /* m: damping of the position task near singular postures */
#define DAMPING_ORIENTATION 0.05
#define POSTURE_GAIN 0.1      /* fraction of the posture error corrected per iteration */
#define POSE_ITERATIONS 300
#define POSITION_ITERATIONS 100
#define POSITION_TOLERANCE 1e-9 /* m */
#define STEP_TOLERANCE 1e-10    /* rad */
#define REACHED 1e-6            /* m: a seed whose position error is below this reached the target */

typedef double Jacobian[3][EXO_DOF];

/* Position error (target - site) and world-frame rotation vector taking the site onto the target,
 * with the site's Jacobians, at joint angles q. */
static void pose_error(Exoskeleton *x, int site, const double target[7], const double q[EXO_DOF],
                       double e_p[3], double e_o[3], Jacobian J_p, Jacobian J_o) {
    const mjModel *m = x->mj.m;
    mjData *d = x->mj.d;
    mju_copy(d->qpos, q, EXO_DOF);
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mju_sub3(e_p, target, d->site_xpos + 3 * site);
    double quat[4], local[3];
    mju_mat2Quat(quat, d->site_xmat + 9 * site);
    mju_subQuat(local, target + 3, quat); /* quat * exp(local) = target, local in the site frame */
    mju_mulMatVec3(e_o, d->site_xmat + 9 * site, local);
    mj_jacSite(m, d, J_p[0], J_o[0], site);
}

/* dq = J^T (J J^T + lambda^2 I)^-1 e for a 3-row J. */
static void damped_solve(const Jacobian J, const double e[3], double lambda, double dq[EXO_DOF]) {
    double A[9], y[3];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            A[3 * r + c] = mju_dot(J[r], J[c], EXO_DOF) + (r == c ? lambda * lambda : 0);
    mju_cholFactor(A, 3, 1e-15);
    mju_cholSolve(y, A, e, 3);
    for (int i = 0; i < EXO_DOF; i++) dq[i] = J[0][i] * y[0] + J[1][i] * y[1] + J[2][i] * y[2];
}

/* N = W (I - J^+ J): moves of the unlocked joints (W) that leave J's task unchanged. */
static void null_space(const Jacobian J, const bool locked[EXO_DOF], double N[EXO_DOF][EXO_DOF]) {
    double P[EXO_DOF];
    for (int c = 0; c < EXO_DOF; c++) {
        double column[3] = {J[0][c], J[1][c], J[2][c]};
        damped_solve(J, column, 1e-6, P);
        for (int r = 0; r < EXO_DOF; r++) N[r][c] = locked[r] ? 0 : (r == c) - P[r];
    }
}

/* One iteration's step dq, with the joints in `locked` held. */
static void task_step(Jacobian J_p, Jacobian J_o, const double e_p[3], const double e_o[3],
                      double weight, const double posture[EXO_DOF], const bool locked[EXO_DOF],
                      double dq[EXO_DOF]) {
    Jacobian Jp, Jo;
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < EXO_DOF; c++) {
            Jp[r][c] = locked[c] ? 0 : J_p[r][c];
            Jo[r][c] = locked[c] ? 0 : J_o[r][c];
        }
    double N[EXO_DOF][EXO_DOF], secondary[EXO_DOF] = {0};
    damped_solve(Jp, e_p, DAMPING_POSITION, dq);
    null_space(Jp, locked, N);
    if (weight > 0) {
        /* orientation in the position task's null space: (w Jo N) z = w (e_o - Jo dq1) */
        Jacobian JoN;
        double rest[3];
        for (int r = 0; r < 3; r++) {
            rest[r] = weight * (e_o[r] - mju_dot(Jo[r], dq, EXO_DOF));
            for (int c = 0; c < EXO_DOF; c++) {
                JoN[r][c] = 0;
                for (int k = 0; k < EXO_DOF; k++) JoN[r][c] += weight * Jo[r][k] * N[k][c];
            }
        }
        damped_solve(JoN, rest, DAMPING_ORIENTATION, secondary);
    } else if (posture) {
        for (int i = 0; i < EXO_DOF; i++) secondary[i] = POSTURE_GAIN * posture[i];
    }
    for (int r = 0; r < EXO_DOF; r++) dq[r] += mju_dot(N[r], secondary, EXO_DOF);
    double largest = 0;
    for (int i = 0; i < EXO_DOF; i++) largest = fmax(largest, fabs(dq[i]));
    if (largest > MAX_STEP) mju_scl(dq, dq, MAX_STEP / largest, EXO_DOF);
}

/* Iterate from q (updated in place). weight 0: position only, pulled towards q_ref if given. */
static void iterate(Exoskeleton *x, int site, const double target[7], double weight,
                    const double *q_ref, int iterations, double q[EXO_DOF]) {
    const double *range = x->mj.m->jnt_range;
    for (int it = 0; it < iterations; it++) {
        double e_p[3], e_o[3], posture[EXO_DOF], dq[EXO_DOF];
        Jacobian J_p, J_o;
        pose_error(x, site, target, q, e_p, e_o, J_p, J_o);
        if (weight == 0 && !q_ref && mju_norm3(e_p) < POSITION_TOLERANCE) return;
        if (q_ref) mju_sub(posture, q_ref, q, EXO_DOF);
        bool locked[EXO_DOF] = {false};
        for (int attempt = 0; attempt <= EXO_DOF; attempt++) {
            task_step(J_p, J_o, e_p, e_o, weight, q_ref ? posture : NULL, locked, dq);
            bool changed = false;
            for (int i = 0; i < EXO_DOF; i++) {
                double next = q[i] + dq[i];
                if (!locked[i] && (next < range[2 * i] || next > range[2 * i + 1]))
                    locked[i] = changed = true;
            }
            if (!changed) break;
        }
        for (int i = 0; i < EXO_DOF; i++)
            q[i] = fmin(fmax(q[i] + dq[i], range[2 * i]), range[2 * i + 1]);
        if (mju_norm(dq, EXO_DOF) < STEP_TOLERANCE) return;
    }
}

static IkResult evaluate(Exoskeleton *x, int site, const double target[7],
                         const double q[EXO_DOF]) {
    double e_p[3], e_o[3];
    Jacobian J_p, J_o;
    pose_error(x, site, target, q, e_p, e_o, J_p, J_o);
    return (IkResult){mju_norm3(e_p), mju_norm3(e_o)};
}

IkResult ik_solve(Exoskeleton *x, int site, const double target[7], double orientation_weight,
                  const double q_ref[EXO_DOF], double q[EXO_DOF]) {
    const double *range = x->mj.m->jnt_range;
    enum { SEEDS = 5 };
    double seeds[SEEDS][EXO_DOF];
    for (int i = 0; i < EXO_DOF; i++) {
        double mid = 0.5 * (range[2 * i] + range[2 * i + 1]);
        seeds[0][i] = q_ref[i];
        seeds[1][i] = mid;
        seeds[2][i] = 0.5 * (q_ref[i] + mid);
        seeds[3][i] = seeds[4][i] = q_ref[i];
    }
    /* the forearm rotation turned a quarter each way: other branches of the orientation task */
    seeds[3][EXO_DOF - 1] = fmin(q_ref[EXO_DOF - 1] + M_PI / 2, range[2 * EXO_DOF - 1]);
    seeds[4][EXO_DOF - 1] = fmax(q_ref[EXO_DOF - 1] - M_PI / 2, range[2 * EXO_DOF - 2]);

    IkResult best = {INFINITY, INFINITY};
    for (int s = 0; s < SEEDS; s++) {
        double trial[EXO_DOF];
        mju_copy(trial, seeds[s], EXO_DOF);
        if (orientation_weight > 0)
            iterate(x, site, target, orientation_weight, NULL, POSE_ITERATIONS, trial);
        else
            iterate(x, site, target, 0, q_ref, POSE_ITERATIONS, trial);
        iterate(x, site, target, 0, NULL, POSITION_ITERATIONS, trial);
        IkResult r = evaluate(x, site, target, trial);
        bool reached = r.position_error <= REACHED, best_reached = best.position_error <= REACHED;
        bool better = reached ? !best_reached || r.orientation_error < best.orientation_error
                              : !best_reached && r.position_error < best.position_error;
        if (better) {
            best = r;
            mju_copy(q, trial, EXO_DOF);
        }
        /* position only: the posture decides, so the first seed that reaches the target wins */
        if (orientation_weight == 0 && reached) break;
    }
    evaluate(x, site, target, q); /* leave mj.d at the solution */
    return best;
}
