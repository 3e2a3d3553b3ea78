/* MuJoCo inside an FMU (see mujoco_model.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "linear.h"
#include "mujoco_model.h"

#define STATE_SIGNATURE mjSTATE_INTEGRATION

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
    if (mj->m) mj_deleteModel(mj->m);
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

void mujoco_site_twist(const MujocoModel *mj, int site, double twist[6]) {
    double jacp[3 * mj->m->nv], jacr[3 * mj->m->nv];
    mj_jacSite(mj->m, mj->d, jacp, jacr, site);
    mju_mulMatVec(twist, jacp, mj->d->qvel, 3, mj->m->nv);
    mju_mulMatVec(twist + 3, jacr, mj->d->qvel, 3, mj->m->nv);
}

void mujoco_use_implicit_ports(MujocoModel *mj) {
    mj->m->opt.integrator = mjINT_EULER;
    mj->m->opt.disableflags |= mjDSBL_EULERDAMP; /* mj_Euler then integrates d->qacc as given */
}

void mujoco_port_begin(const MujocoModel *mj, MujocoPort *port) {
    port->t0 = mj->d->time;
    memcpy(port->pos0, mj->d->site_xpos + 3 * port->site, sizeof port->pos0);
    memcpy(port->mat0, mj->d->site_xmat + 9 * port->site, sizeof port->mat0);
    mujoco_site_twist(mj, port->site, port->twist0);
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
    mujoco_site_twist(mj, port->site, port->step_twist);
    for (int i = 0; i < 6; i++)
        F[i] = F_in[i] - K[i] * dx[i] - D[i] * (port->step_twist[i] - port->twist0[i]);
    memcpy(port->step_wrench, F, sizeof port->step_wrench);
}

void mujoco_port_step_done(const MujocoModel *mj, MujocoPort *port, const double K[6],
                           const double D[6], const double dF[6], double h) {
    double v[6];
    mujoco_site_twist(mj, port->site, v);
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
    double J[6 * nv], JJt[36];
    mj_jacSite(mj->m, mj->d, J, J + 3 * nv, port->site);
    mju_mulMatMatT(JJt, J, J, 6, nv, 6);
    mju_mulMatVec(dF, J, force, 6, nv);
    return solve_linear(6, JJt, dF);
}

const double MUJOCO_NO_PORT_LAW[6] = {0};

void mujoco_port_motion(const MujocoModel *mj, int site, double *J, double twist[6]) {
    const int nv = mj->m->nv;
    mj_jacSite(mj->m, mj->d, J, J + 3 * nv, site);
    mju_mulMatVec(twist, J, mj->d->qvel, 6, nv);
}

/* Implicit Euler on the ports and joint damping: with a0 the explicit acceleration,
 *   (M + h B + sum J^T (h^2 K + h D) J) a = M a0 - h sum J^T K J v,
 * B the joint damping, J the 6 x nv site Jacobian (linear; angular) of each port. */
void mujoco_implicit_system(MujocoModel *mj, double h, const MujocoPort *ports,
                            const double *const K[], const double *const D[], int nports,
                            double *A, double *rhs) {
    const mjModel *m = mj->m;
    mjData *d = mj->d;
    const int nv = m->nv;
    mj->m->opt.timestep = h;
    mj_forwardSkip(m, d, mjSTAGE_VEL, 0);
    mj_markStack(d);
    mjtNum *J = mj_stackAllocNum(d, 6 * nv), *weight = mj_stackAllocNum(d, 6);
    mjtNum *JtWJ = mj_stackAllocNum(d, nv * nv), *Jv = mj_stackAllocNum(d, 6);
    mjtNum *force = mj_stackAllocNum(d, nv);
    mj_fullM(m, d, A);
    mj_mulM(m, d, rhs, d->qacc);
    for (int i = 0; i < nv; i++) A[i * (nv + 1)] += h * m->dof_damping[i];
    for (int k = 0; k < nports; k++) {
        mj_jacSite(m, d, J, J + 3 * nv, ports[k].site);
        for (int i = 0; i < 6; i++) weight[i] = h * h * K[k][i] + h * D[k][i];
        mju_sqrMatTD(JtWJ, J, weight, 6, nv);
        mju_addTo(A, JtWJ, nv * nv);
        mju_mulMatVec(Jv, J, d->qvel, 6, nv);
        for (int i = 0; i < 6; i++) Jv[i] *= h * K[k][i];
        mju_mulMatTVec(force, J, Jv, 6, nv);
        mju_subFrom(rhs, force, nv);
    }
    mj_freeStack(d);
}

bool mujoco_implicit_finish(const Instance *inst, MujocoModel *mj, const double *qacc) {
    mju_copy(mj->d->qacc, qacc, mj->m->nv);
    mj_Euler(mj->m, mj->d);
    mj_step1(mj->m, mj->d);
    return mujoco_stable(inst, mj);
}

bool mujoco_step_implicit(const Instance *inst, MujocoModel *mj, double h, const MujocoPort *ports,
                          const double *const K[], const double *const D[], int nports) {
    mjData *d = mj->d;
    const int nv = mj->m->nv;
    mj_markStack(d);
    mjtNum *A = mj_stackAllocNum(d, nv * nv), *a = mj_stackAllocNum(d, nv);
    mujoco_implicit_system(mj, h, ports, K, D, nports, A, a);
    int rank = mju_cholFactor(A, nv, 0);
    if (rank == nv) mju_cholSolve(a, A, a, nv);
    bool ok = rank == nv && mujoco_implicit_finish(inst, mj, a);
    mj_freeStack(d);
    if (rank != nv)
        log_error(inst, "t = %g s: the mass matrix with the coupling terms is not positive "
                  "definite (a negative stiffness or damping at a port?)", inst->time);
    return ok;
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
