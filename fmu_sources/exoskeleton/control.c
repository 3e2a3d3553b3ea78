/* Motor torques of the exoskeleton (Kuehn et al. 2018, eq. 2) and its elastic joint limits.
 *
 * Gravity compensation: tau_m = S [tau_s_hat(q_E) + g_E_hat(q_E)], S = diag(0 1 1 1 1 0). The
 * controller's model is the plant with two estimates of its own: the payload mass (in g_E_hat)
 * and the spring stiffness (in tau_s_hat), so model mismatch can be studied.
 */
#include <string.h>

#include "exoskeleton.h"

/* Only q2..q5 have motors; q1 and q6 are back-drivable (eq. 2). */
static const double S[EXO_DOF] = {0, 1, 1, 1, 1, 0};

void spring_torque(const Exoskeleton *x, double k, double tau_s[EXO_DOF]) {
    const mjModel *m = x->mj.m;
    const mjData *d = x->mj.d;
    int t = x->spring;
    /* MuJoCo's tendon spring pulls with -k (L - L0) along the tendon; its generalized force is
     * ten_J^T times that, and tau_s, on the left of eq. 1, is its negative. */
    double stretch = d->ten_length[t] - m->tendon_lengthspring[2 * t];
    memset(tau_s, 0, EXO_DOF * sizeof(double));
    for (int i = m->ten_J_rowadr[t]; i < m->ten_J_rowadr[t] + m->ten_J_rownnz[t]; i++)
        tau_s[m->ten_J_colind[i]] = d->ten_J[i] * k * stretch;
}

/* g_E_hat: the plant's gravity torque with the payload mass replaced by its estimate,
 *   g_E = -sum_b m_b J_b^T g = -M J_com^T g   (J_com: Jacobian of the moving bodies' centre of mass),
 * plus (m_hat - m_payload) times the payload's own -J^T g. */
static void gravity_estimate(const Instance *inst, const Exoskeleton *x, double g_hat[EXO_DOF]) {
    const mjModel *m = x->mj.m;
    mjData *d = x->mj.d;
    double J_com[3 * EXO_DOF], J_payload[3 * EXO_DOF];
    mj_jacSubtreeCom(m, d, J_com, x->root_body);
    mj_jac(m, d, J_payload, NULL, d->xipos + 3 * x->tool_body, x->tool_body);
    double mass = m->body_subtreemass[x->root_body];
    double mass_error = inst->v.payload_mass_estimate - m->body_mass[x->tool_body];
    for (int i = 0; i < EXO_DOF; i++) {
        g_hat[i] = 0;
        for (int k = 0; k < 3; k++)
            g_hat[i] -= (mass * J_com[k * EXO_DOF + i] + mass_error * J_payload[k * EXO_DOF + i]) *
                        m->opt.gravity[k];
    }
}

void motor_torques(const Instance *inst, const Exoskeleton *x, double tau_m[EXO_DOF]) {
    double u[EXO_DOF] = {0};
    if (inst->v.mode == MODE_GRAVITY_COMPENSATION) {
        double g_hat[EXO_DOF], tau_s_hat[EXO_DOF];
        gravity_estimate(inst, x, g_hat);
        spring_torque(x, inst->v.spring_stiffness_estimate, tau_s_hat);
        for (int i = 0; i < EXO_DOF; i++) u[i] = tau_s_hat[i] + g_hat[i]; /* eq. 2 */
    } else if (inst->v.mode == MODE_EXTERNAL) {
        memcpy(u, inst->v.tau_ext, sizeof u);
    }
    for (int i = 0; i < EXO_DOF; i++) tau_m[i] = S[i] * u[i];
}

/* A stop beyond each end of the joint range: spring k and damper c in parallel, acting only while
 * the joint is beyond the range and only pushing it back (the damper cannot pull it in). */
double joint_limit_torque(const Instance *inst, const Exoskeleton *x, double tau[EXO_DOF]) {
    const mjModel *m = x->mj.m;
    const mjData *d = x->mj.d;
    double k = inst->v.limit_stiffness, c = inst->v.limit_damping, energy = 0;
    for (int j = 0; j < EXO_DOF; j++) {
        const double *range = m->jnt_range + 2 * j;
        double q = d->qpos[j];
        double depth = q < range[0] ? q - range[0] : (q > range[1] ? q - range[1] : 0);
        if (depth == 0 || k == 0) continue;
        double push = -k * depth - c * d->qvel[j];
        if (push * depth < 0) tau[j] += push;
        energy += 0.5 * k * depth * depth;
    }
    return energy;
}
