/* MuJoCo inside an FMU (see mujoco_model.h). */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "linear.h"
#include "mujoco_model.h"

#define STATE_SIGNATURE mjSTATE_INTEGRATION

/* MuJoCo's warnings of bad states are counted in mjData, and the divergence check
 * (mujoco_stable) reports them through the FMI logger; MuJoCo's default handler would also
 * print them to the importer's standard output and append them to MUJOCO_LOG.TXT in its working
 * folder. While an instance of this FMU holds a model, and no one else has set a handler, this
 * one takes them; it is removed before the FMU's library can be unloaded. */
static void reported_by_the_fmu(const char *message) { (void)message; }
static atomic_int models_loaded;

static void hold_warnings(void) {
    if (atomic_fetch_add(&models_loaded, 1) == 0 && !mju_user_warning)
        mju_user_warning = reported_by_the_fmu;
}

static void release_warnings(void) {
    if (atomic_fetch_sub(&models_loaded, 1) == 1 && mju_user_warning == reported_by_the_fmu)
        mju_user_warning = NULL;
}

bool mujoco_load(const Instance *inst, const char *file, MujocoModel *mj) {
    char path[4096], error[1000] = "";
    mj->m = NULL;
    mj->d = NULL;
    memset(mj->bad_states, 0, sizeof mj->bad_states);
    mj->max_speed = 0;
    if (!resource_path(inst, file, path, sizeof path)) {
        log_error(inst, "the resource path of %s is too long", file);
        return false;
    }
    mj->m = mj_loadXML(path, NULL, error, sizeof error);
    if (!mj->m) {
        log_error(inst, "cannot load the model %s: %s", path, error);
        return false;
    }
    hold_warnings();
    mj->d = mj_makeData(mj->m);
    if (!mj->d) {
        log_error(inst, "cannot allocate MuJoCo data for %s", path);
        mujoco_free(mj);
        return false;
    }
    return true;
}

void mujoco_free(MujocoModel *mj) {
    if (mj->d) mj_deleteData(mj->d);
    if (mj->m) {
        mj_deleteModel(mj->m);
        release_warnings();
    }
    mj->d = NULL;
    mj->m = NULL;
}

size_t mujoco_state_size(const MujocoModel *mj) {
    return sizeof(mjtNum) * (size_t)mj_stateSize(mj->m, STATE_SIGNATURE);
}

void mujoco_save_state(const MujocoModel *mj, void *buffer) {
    mj_getState(mj->m, mj->d, buffer, STATE_SIGNATURE);
}

void mujoco_load_state(MujocoModel *mj, const void *buffer) {
    mj_setState(mj->m, mj->d, buffer, STATE_SIGNATURE);
    /* The divergence check looks for new bad-state warnings since it last looked; a restored state
     * (a rollback from a divergence) starts from the warnings counted so far, so that the
     * divergence rolled back from is not reported again by the next step. */
    for (int w = 0; w < 3; w++) mj->bad_states[w] = mj->d->warning[mjWARN_BADQPOS + w].number;
    /* Derived quantities (site poses, tendon lengths) follow the restored positions. */
    mj_forward(mj->m, mj->d);
}

void mujoco_apply_wrench(MujocoModel *mj, const double wrench[6], const double point[3], int body) {
    mj_applyFT(mj->m, mj->d, wrench, wrench + 3, point, body, mj->d->qfrc_applied);
}

void mujoco_site_pose(const MujocoModel *mj, int site, double pose[7]) {
    memcpy(pose, mj->d->site_xpos + 3 * site, 3 * sizeof(double));
    mju_mat2Quat(pose + 3, mj->d->site_xmat + 9 * site);
}

/* The twist J qvel from a site's Jacobian (translation rows, then rotation rows). */
static void twist_of(const MujocoModel *mj, const double *jacp, const double *jacr, double twist[6]) {
    mju_mulMatVec(twist, jacp, mj->d->qvel, 3, mj->m->nv);
    mju_mulMatVec(twist + 3, jacr, mj->d->qvel, 3, mj->m->nv);
}

void mujoco_site_twist(const MujocoModel *mj, int site, double twist[6]) {
    double jacp[3 * mj->m->nv], jacr[3 * mj->m->nv];
    mj_jacSite(mj->m, mj->d, jacp, jacr, site);
    twist_of(mj, jacp, jacr, twist);
}

void mujoco_site_jacobian(const MujocoModel *mj, int site, double *J) {
    mj_jacSite(mj->m, mj->d, J, J + 3 * mj->m->nv, site);
}

/* The port site's Jacobian: the model's (port->jacobian), or computed into J (6 x nv). */
static const double *port_jacobian(const MujocoModel *mj, const MujocoPort *port, double *J) {
    if (port->jacobian) return port->jacobian;
    mujoco_site_jacobian(mj, port->site, J);
    return J;
}

void mujoco_port_twist(const MujocoModel *mj, const MujocoPort *port, double twist[6]) {
    const int nv = mj->m->nv;
    double own[6 * nv];
    const double *J = port_jacobian(mj, port, own);
    twist_of(mj, J, J + 3 * nv, twist);
}

void mujoco_use_implicit_ports(MujocoModel *mj) {
    mj->m->opt.integrator = mjINT_EULER;
    mj->m->opt.disableflags |= mjDSBL_EULERDAMP; /* mj_Euler then integrates d->qacc as given */
}

void mujoco_port_begin(const MujocoModel *mj, MujocoPort *port) {
    port->t0 = mj->d->time;
    memcpy(port->pos0, mj->d->site_xpos + 3 * port->site, sizeof port->pos0);
    memcpy(port->mat0, mj->d->site_xmat + 9 * port->site, sizeof port->mat0);
    mujoco_port_twist(mj, port, port->twist0);
    if (port->wave) memset(port->twist0, 0, sizeof port->twist0);
    memset(port->applied, 0, sizeof port->applied);
    port->applied_time = 0;
}

/* Displacement of the site since the port began: translation and rotation vector (world). */
static void port_displacement(const MujocoModel *mj, const MujocoPort *port, double dx[6]) {
    const double *pos = mj->d->site_xpos + 3 * port->site, *mat = mj->d->site_xmat + 9 * port->site;
    double turn[9], quat[4];
    for (int i = 0; i < 3; i++) dx[i] = pos[i] - port->pos0[i];
    mju_mulMatMatT(turn, mat, port->mat0, 3, 3, 3); /* R R0^T */
    mju_mat2Quat(quat, turn);
    mju_quat2Vel(dx + 3, quat, 1.0);
}

void mujoco_port_wrench(const MujocoModel *mj, MujocoPort *port, const double F_in[6],
                        const double K[6], const double D[6], const double partner_twist[6],
                        double h, double F[6]) {
    double dx[6], ahead = mj->d->time + h - port->t0;
    port_displacement(mj, port, dx);
    if (partner_twist)
        for (int i = 0; i < 6; i++) dx[i] -= partner_twist[i] * ahead;
    mujoco_port_twist(mj, port, port->step_twist);
    for (int i = 0; i < 6; i++)
        F[i] = F_in[i] - K[i] * dx[i] - D[i] * (port->step_twist[i] - port->twist0[i]);
    memcpy(port->step_wrench, F, sizeof port->step_wrench);
}

void mujoco_port_step_done(const MujocoModel *mj, MujocoPort *port, const double K[6],
                           const double D[6], const double dF[6], double h) {
    double v[6];
    mujoco_port_twist(mj, port, v);
    for (int i = 0; i < 6; i++) {
        double F = port->step_wrench[i] - K[i] * h * v[i] - D[i] * (v[i] - port->step_twist[i]);
        port->applied[i] += h * (F + (dF ? dF[i] : 0));
    }
    port->applied_time += h;
}

void mujoco_port_applied(const MujocoPort *port, const double F_in[6], double F[6]) {
    for (int i = 0; i < 6; i++)
        F[i] = port->applied_time > 0 ? port->applied[i] / port->applied_time : F_in[i];
}

bool mujoco_port_joint_change(const MujocoModel *mj, const MujocoPort *port, const double *force,
                              double dF[6]) {
    const int nv = mj->m->nv;
    double own[6 * nv], JJt[36];
    const double *J = port_jacobian(mj, port, own);
    mju_mulMatMatT(JJt, J, J, 6, nv, 6);
    mju_mulMatVec(dF, J, force, 6, nv);
    return solve_linear(6, JJt, dF);
}

const double MUJOCO_NO_PORT_LAW[6] = {0};

void mujoco_port_motion(const MujocoModel *mj, const MujocoPort *port, double *J,
                        double twist[6]) {
    const int nv = mj->m->nv;
    const double *kept = port_jacobian(mj, port, J);
    if (kept != J) memcpy(J, kept, sizeof(double) * 6 * nv);
    mju_mulMatVec(twist, J, mj->d->qvel, 6, nv);
}

/* B += J^T diag(weight) J and Kv += J^T force, translation, then rotation: each a block of three
 * rows of J, summed in that order. J, B and Kv are distinct arrays (restrict), so that the
 * compiler vectorizes the rows' updates (each element still rounded as alone). */
static void add_port_terms(int n, const double *restrict J, const double weight[6],
                           const double force[6], double *restrict B, double *restrict Kv) {
    for (int p = 0; p < 6; p += 3) {
        const double *J0 = J + p * n, *J1 = J0 + n, *J2 = J1 + n;
        for (int a = 0; a < n; a++) {
            for (int b = 0; b < n; b++)
                B[a * n + b] += J0[a] * (weight[p] * J0[b]) + J1[a] * (weight[p + 1] * J1[b]) +
                                J2[a] * (weight[p + 2] * J2[b]);
            Kv[a] += J0[a] * force[p] + J1[a] * force[p + 1] + J2[a] * force[p + 2];
        }
    }
}

void mujoco_port_terms(const MujocoModel *mj, const MujocoPort *port, const double K[6],
                       const double D[6], double h, double *B, double *Kv) {
    const int n = mj->m->nv;
    const double *v = mj->d->qvel;
    double own[6 * n], weight[6], force[6];
    const double *J = port_jacobian(mj, port, own);
    for (int i = 0; i < 6; i++) {
        const double *row = J + i * n;
        double Jv = 0;
        for (int b = 0; b < n; b++) Jv += row[b] * v[b];
        weight[i] = -(h * K[i] + D[i]); /* dF/dv + h dF/dx */
        force[i] = -K[i] * Jv;          /* dF/dx J v */
    }
    add_port_terms(n, J, weight, force, B, Kv);
}

void mujoco_implicit_system(MujocoModel *mj, double h, const double *B, const double *Kv, double *A,
                            double *b) {
    const mjModel *m = mj->m;
    mjData *d = mj->d;
    const int n = m->nv;
    mj->m->opt.timestep = h; /* the step mj_step2 or mujoco_implicit_finish takes */
    mj_fullM(m, d, A);
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) A[i * n + j] -= h * B[i * n + j];
        A[i * n + i] += h * m->dof_damping[i];
        d->qfrc_applied[i] += h * Kv[i];
        b[i] = d->qfrc_passive[i] - d->qfrc_bias[i] + d->qfrc_applied[i];
    }
}

bool mujoco_implicit_finish(const Instance *inst, MujocoModel *mj, const double *qacc) {
    mju_copy(mj->d->qacc, qacc, mj->m->nv);
    mj_Euler(mj->m, mj->d);
    mj_step1(mj->m, mj->d);
    return mujoco_stable(inst, mj);
}

bool mujoco_step_implicit(const Instance *inst, MujocoModel *mj, double h, const MujocoPort *port,
                          const double K[6], const double D[6]) {
    const int n = mj->m->nv;
    double B[n * n], Kv[n], A[n * n], y[n];
    memset(B, 0, sizeof B);
    memset(Kv, 0, sizeof Kv);
    mujoco_port_terms(mj, port, K, D, h, B, Kv);
    mujoco_implicit_system(mj, h, B, Kv, A, y);
    if (!solve_linear(n, A, y)) {
        log_error(inst, "t = %g s: the implicit step is singular (a negative stiffness or damping "
                  "at a port?)", inst->time);
        return false;
    }
    return mujoco_implicit_finish(inst, mj, y);
}

int mujoco_id(const Instance *inst, const MujocoModel *mj, mjtObj type, const char *name) {
    int id = mj_name2id(mj->m, type, name);
    if (id < 0) log_error(inst, "the model has no %s named '%s'", mju_type2Str(type), name);
    return id;
}

bool mujoco_stable(const Instance *inst, MujocoModel *mj) {
    static const char *const what[3] = {"positions", "velocities", "accelerations"};
    const mjModel *m = mj->m;
    const mjData *d = mj->d;
    for (int w = 0; w < 3; w++) {
        int count = d->warning[mjWARN_BADQPOS + w].number, seen = mj->bad_states[w];
        mj->bad_states[w] = count; /* (a reset of the data clears the counts) */
        if (count > seen) {
            log_error(inst, "the simulation diverged at t = %g s: MuJoCo reports bad %s (reduce "
                      "the communication step or internal_step; check the parameters, gains and "
                      "input wrenches)", d->time, what[w]);
            return false;
        }
    }
    for (int i = 0; i < m->nq; i++)
        if (!isfinite(d->qpos[i])) {
            log_error(inst, "the simulation diverged at t = %g s: qpos[%d] = %g", d->time, i,
                      d->qpos[i]);
            return false;
        }
    for (int i = 0; i < m->nv; i++) {
        if (!isfinite(d->qvel[i])) {
            log_error(inst, "the simulation diverged at t = %g s: qvel[%d] = %g", d->time, i,
                      d->qvel[i]);
            return false;
        }
        if (mj->max_speed > 0 && fabs(d->qvel[i]) > mj->max_speed) {
            log_error(inst, "the simulation became unstable at t = %g s: joint %s moves at %g, "
                      "faster than %g (reduce the communication step, internal_step or the "
                      "controller gains)", d->time, mj_id2name(m, mjOBJ_JOINT, m->dof_jntid[i]),
                      fabs(d->qvel[i]), mj->max_speed);
            return false;
        }
    }
    return true;
}
