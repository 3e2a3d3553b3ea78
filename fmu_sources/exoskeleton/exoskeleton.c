/* The "3rd Arm" exoskeleton (Kuehn et al. 2018, eq. 1):
 *
 *   M_E q'' + c_E + g_E + h'_E + tau_s = tau_m + J_Ec^T F_Ec + J_Ee^T F_Ee
 *
 * MuJoCo integrates the multibody dynamics of resources/exoskeleton.xml (made by make_model.py from
 * the MDH table). The gravity spring tau_s is a MuJoCo tendon, the viscous friction in h'_E is
 * MuJoCo's joint damping (integrated implicitly), the elastic joint limits in h'_E and the motor
 * torques tau_m (control.c) and the two input wrenches go into qfrc_applied.
 *
 * Invariant: between calls, MuJoCo's position and velocity stage (mj_step1: kinematics, tendons,
 * inertia, passive forces, energy) matches the current qpos/qvel, so outputs are read directly
 * and each internal step costs one mj_step2 + mj_step1.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "exoskeleton.h"

#define MODEL_FILE "exoskeleton.xml"
#define UNIT_QUATERNION_TOLERANCE 1e-3
#define IK_POSITION_TOLERANCE 1e-4 /* m: the handle must start within 0.1 mm of the request */

static Exoskeleton *exo(const Instance *inst) { return inst->model; }

/* ---- parameters -> MuJoCo model -------------------------------------------------------------- */

/* A unit quaternion from a user value: normalized if within the tolerance, else an error. */
static bool unit_quaternion(const Instance *inst, const char *name, const double in[4],
                            double out[4]) {
    double norm = sqrt(in[0] * in[0] + in[1] * in[1] + in[2] * in[2] + in[3] * in[3]);
    if (!(fabs(norm - 1) <= UNIT_QUATERNION_TOLERANCE)) {
        log_error(inst, "%s: the quaternion (%g, %g, %g, %g) is not a unit quaternion (norm %g)",
                  name, in[0], in[1], in[2], in[3], norm);
        return false;
    }
    for (int i = 0; i < 4; i++) out[i] = in[i] / norm;
    return true;
}

static bool check_posture(const Instance *inst, const mjModel *m, const double q[EXO_DOF]) {
    for (int j = 0; j < EXO_DOF; j++) {
        const double *range = m->jnt_range + 2 * j;
        if (!(q[j] >= range[0] && q[j] <= range[1])) {
            log_error(inst, "q_E0[%d] = %g rad is outside the joint range [%g, %g] rad", j + 1,
                      q[j], range[0], range[1]);
            return false;
        }
    }
    return true;
}

/* Principal moments of a rigid body must satisfy the triangle inequality. */
static bool check_inertia(const Instance *inst, const double I[3]) {
    for (int i = 0; i < 3; i++)
        if (I[i] > I[(i + 1) % 3] + I[(i + 2) % 3] + 1e-12) {
            log_error(inst, "payload_inertia (%g, %g, %g) is not physical: each principal moment "
                      "must not exceed the sum of the two others", I[0], I[1], I[2]);
            return false;
        }
    return true;
}

/* The spring's anchor on link 2 and crank point on link 3 (docs/exoskeleton.md, "Gravity spring"):
 * the anchor lies `spring_anchor` from the q3 axis, `spring_angle` ahead of the upward direction
 * -x2 towards z2; the crank point `spring_crank` along the upper arm x3. Both lie in the plane of
 * frame 3's origin, which sits on the q3 axis at link 3's offset in link 2. */
static void place_spring(const ModelVariables *v, mjModel *m) {
    int anchor = mj_name2id(m, mjOBJ_SITE, "spring_anchor");
    int crank = mj_name2id(m, mjOBJ_SITE, "spring_crank");
    double *pa = m->site_pos + 3 * anchor, *pc = m->site_pos + 3 * crank;
    pa[0] = -v->spring_anchor * cos(v->spring_angle);
    pa[1] = m->body_pos[3 * m->site_bodyid[crank] + 1];
    pa[2] = v->spring_anchor * sin(v->spring_angle);
    pc[0] = v->spring_crank;
    pc[1] = pc[2] = 0;
}

/* Write the fixed parameters into the MuJoCo model (idempotent). */
static bool configure(Instance *inst) {
    Exoskeleton *x = exo(inst);
    const ModelVariables *v = &inst->v;
    mjModel *m = x->mj.m;
    double base_quat[4];
    if (!unit_quaternion(inst, "base_pose", v->base_pose + 3, base_quat) ||
        !check_inertia(inst, v->payload_inertia))
        return false;
    int base = mj_name2id(m, mjOBJ_BODY, "base");
    mju_copy3(m->body_pos + 3 * base, v->base_pose);
    mju_copy4(m->body_quat + 4 * base, base_quat);

    int tool = x->tool_body;
    m->body_mass[tool] = v->payload_mass;
    mju_copy3(m->body_inertia + 3 * tool, v->payload_inertia);
    mju_copy3(m->body_ipos + 3 * tool, v->payload_offset);
    mju_copy3(m->site_pos + 3 * x->tool_site, v->tool_tip_offset);

    m->tendon_stiffness[x->spring] = v->spring_stiffness;
    m->tendon_lengthspring[2 * x->spring] = v->spring_rest_length;
    m->tendon_lengthspring[2 * x->spring + 1] = v->spring_rest_length;
    place_spring(v, m);

    for (int j = 0; j < EXO_DOF; j++) m->dof_damping[j] = v->friction[j];
    m->opt.timestep = v->internal_step;
    /* subtree masses follow the payload; the frame shortcuts (sameframe) follow the moved frames */
    mj_setConst(m, x->mj.d);
    x->configured = true;
    return true;
}

/* Turn the handle frame E_c on the tool frame (quat: E_c in the tool frame). */
static void set_handle_frame(Exoskeleton *x, const double quat[4]) {
    mjModel *m = x->mj.m;
    mju_copy4(m->site_quat + 4 * x->handle_site, quat);
    /* mj_setConst marked the handle as coinciding with its body; it no longer does */
    m->site_sameframe[x->handle_site] = mjSAMEFRAME_NONE;
}

/* ---- state ----------------------------------------------------------------------------------- */

/* Start at rest at q and bring the position/velocity stage up to date (the invariant). */
static void set_posture(Exoskeleton *x, const double q[EXO_DOF]) {
    mjData *d = x->mj.d;
    mj_resetData(x->mj.m, d);
    mju_copy(d->qpos, q, EXO_DOF);
    mj_forward(x->mj.m, d);
}

/* Solve the initial inverse kinematics; optionally turn the handle frame onto the target. */
static fmi2Status place_handle(Instance *inst) {
    Exoskeleton *x = exo(inst);
    ModelVariables *v = &inst->v;
    double target[7], q[EXO_DOF];
    mju_copy3(target, v->handle_pose_init);
    if (!unit_quaternion(inst, "handle_pose_init", v->handle_pose_init + 3, target + 3))
        return fmi2Error;
    IkResult r = ik_solve(x, x->handle_site, target, v->ik_orientation_weight, v->q_E0, q);
    v->ik_residual[0] = 1e3 * r.position_error;
    v->ik_residual[1] = r.orientation_error * 180 / M_PI;
    if (!(r.position_error <= IK_POSITION_TOLERANCE)) {
        log_error(inst, "handle_pose_init: the position (%g, %g, %g) m is out of the exoskeleton's "
                  "reach; the handle gets no closer than %.1f mm (check base_pose)", target[0],
                  target[1], target[2], v->ik_residual[0]);
        return fmi2Error;
    }
    if (v->align_handle_frame) {
        /* E_c in the tool frame = (tool frame in the world)^-1 * target */
        double inverse[4], grip[4];
        mju_negQuat(inverse, x->mj.d->xquat + 4 * x->tool_body);
        mju_mulQuat(grip, inverse, target + 3);
        set_handle_frame(x, grip);
    }
    set_posture(x, q);
    log_info(inst, "initial handle pose reached within %.4f mm and %.3f deg", v->ik_residual[0],
             v->ik_residual[1]);
    return fmi2OK;
}

/* ---- the FMU model functions ----------------------------------------------------------------- */

static bool find_ids(const Instance *inst, Exoskeleton *x) {
    const MujocoModel *mj = &x->mj;
    x->handle_site = mujoco_id(inst, mj, mjOBJ_SITE, "handle");
    x->tool_site = mujoco_id(inst, mj, mjOBJ_SITE, "tool_tip");
    x->tool_body = mujoco_id(inst, mj, mjOBJ_BODY, "tool");
    x->root_body = mujoco_id(inst, mj, mjOBJ_BODY, "link1");
    x->spring = mujoco_id(inst, mj, mjOBJ_TENDON, "spring");
    bool ok = x->handle_site >= 0 && x->tool_site >= 0 && x->tool_body >= 0 &&
              x->root_body >= 0 && x->spring >= 0 && mujoco_id(inst, mj, mjOBJ_BODY, "base") >= 0;
    ok = ok && mujoco_id(inst, mj, mjOBJ_SITE, "spring_anchor") >= 0 &&
         mujoco_id(inst, mj, mjOBJ_SITE, "spring_crank") >= 0;
    if (ok && (mj->m->nq != EXO_DOF || mj->m->nv != EXO_DOF || mj->m->njnt != EXO_DOF)) {
        log_error(inst, "%s must have %d hinge joints, it has nq = %d", MODEL_FILE, EXO_DOF,
                  mj->m->nq);
        ok = false;
    }
    return ok;
}

fmi2Status model_instantiate(Instance *inst) {
    Exoskeleton *x = calloc(1, sizeof *x);
    inst->model = x;
    if (!x) {
        log_error(inst, "out of memory");
        return fmi2Error;
    }
    if (!mujoco_load(inst, MODEL_FILE, &x->mj) || !find_ids(inst, x)) return fmi2Error;
    mujoco_use_implicit_ports(&x->mj);
    x->handle.site = x->handle_site;
    set_posture(x, inst->v.q_E0);
    return fmi2OK;
}

void model_free(Instance *inst) {
    Exoskeleton *x = exo(inst);
    if (!x) return;
    mujoco_free(&x->mj);
    free(x);
    inst->model = NULL;
}

fmi2Status model_initialize(Instance *inst) {
    Exoskeleton *x = exo(inst);
    ModelVariables *v = &inst->v;
    if (!configure(inst) || !check_posture(inst, x->mj.m, v->q_E0)) return fmi2Error;
    set_posture(x, v->q_E0);
    x->handle.wave = v->port_wave;
    v->ik_residual[0] = v->ik_residual[1] = 0;
    if (v->init_from_handle_pose) return place_handle(inst);
    return fmi2OK;
}

/* Generalized forces of eq. 1 that MuJoCo does not model itself: tau_m, h'_E's limits and the
 * wrenches at E_c and E_e, from the current (up-to-date) kinematics. The coupling port's law (K,
 * D, the partner's predicted twist) is the inputs' in a step alone and none in a joint step. */
static void applied_forces(const Instance *inst, Exoskeleton *x, double h, const double K[6],
                           const double D[6], const double partner_twist[6]) {
    mjData *d = x->mj.d;
    double tau[EXO_DOF];
    motor_torques(inst, x, tau);
    joint_limit_torque(inst, x, tau);
    mju_copy(d->qfrc_applied, tau, EXO_DOF);
    double F_Ec[6];
    mujoco_port_wrench(&x->mj, &x->handle, inst->v.F_Ec, K, D, partner_twist, h, F_Ec);
    mujoco_apply_wrench(&x->mj, F_Ec, d->site_xpos + 3 * x->handle_site, x->tool_body);
    mujoco_apply_wrench(&x->mj, inst->v.F_Ee, d->site_xpos + 3 * x->tool_site, x->tool_body);
}

fmi2Status model_step(Instance *inst, double h) {
    Exoskeleton *x = exo(inst);
    if (inst->step_begins) mujoco_port_begin(&x->mj, &x->handle);
    applied_forces(inst, x, h, inst->v.K_Ec, inst->v.D_Ec, inst->v.v_Hc);
    if (!mujoco_step_implicit(inst, &x->mj, h, &x->handle, inst->v.K_Ec, inst->v.D_Ec))
        return fmi2Error;
    mujoco_port_step_done(&x->mj, &x->handle, inst->v.K_Ec, inst->v.D_Ec, NULL, h);
    return fmi2OK;
}

/* ---- joint steps (fmu.h): the coupling port at E_c is the caller's ----------------------------- */

int model_joint_size(const Instance *inst) { return EXO_DOF; }

fmi2Status model_joint_system(Instance *inst, double h, double *A, double *b, double *J,
                              double twist[EXOCOSIM_JOINT_PORT]) {
    Exoskeleton *x = exo(inst);
    if (inst->step_begins) mujoco_port_begin(&x->mj, &x->handle);
    applied_forces(inst, x, h, MUJOCO_NO_PORT_LAW, MUJOCO_NO_PORT_LAW, NULL);
    double B[EXO_DOF * EXO_DOF] = {0}, Kv[EXO_DOF] = {0}; /* no forces of its own in B */
    mujoco_implicit_system(&x->mj, h, B, Kv, A, b);
    mujoco_port_motion(&x->mj, &x->handle, J, twist);
    return fmi2OK;
}

/* The exoskeleton has no constraints of MuJoCo's: its accelerations are y (so y is also what it
 * took), the force is in them. */
fmi2Status model_joint_finish(Instance *inst, double h, double *y, const double *force) {
    Exoskeleton *x = exo(inst);
    double dF[6];
    if (!mujoco_port_joint_change(&x->mj, &x->handle, force, dF)) {
        log_error(inst, "t = %g s: the handle's Jacobian is singular", inst->time);
        return fmi2Error;
    }
    if (!mujoco_implicit_finish(inst, &x->mj, y)) return fmi2Error;
    mujoco_port_step_done(&x->mj, &x->handle, MUJOCO_NO_PORT_LAW, MUJOCO_NO_PORT_LAW, dF, h);
    return fmi2OK;
}

fmi2Status model_outputs(Instance *inst) {
    Exoskeleton *x = exo(inst);
    ModelVariables *v = &inst->v;
    const mjData *d = x->mj.d;
    if (inst->state == STATE_INITIALIZATION) {
        /* Until initialization ends the outputs follow the parameters set so far, in the posture
         * fmi2ExitInitializationMode will take: with the handle placed at handle_pose_init where
         * asked (so that a master exchanging only before the exit, as libcosim does, sees the
         * outputs the FMU starts from), else, or while that pose is out of reach, at q_E0. */
        if (!configure(inst)) return fmi2Error;
        set_posture(x, v->q_E0);
        if (v->init_from_handle_pose && place_handle(inst) != fmi2OK) set_posture(x, v->q_E0);
    }
    mju_copy(v->q_E, d->qpos, EXO_DOF);
    mju_copy(v->qd_E, d->qvel, EXO_DOF);
    motor_torques(inst, x, v->tau_m);
    spring_torque(x, x->mj.m->tendon_stiffness[x->spring], v->tau_s);
    mujoco_site_pose(&x->mj, x->handle_site, v->handle_pose);
    mujoco_site_twist(&x->mj, x->handle_site, v->handle_twist);
    mujoco_port_applied(&x->handle, v->F_Ec, v->F_Ec_applied);
    mujoco_site_pose(&x->mj, x->tool_site, v->tool_pose);
    mujoco_site_twist(&x->mj, x->tool_site, v->tool_twist);
    double limits[EXO_DOF] = {0};
    v->energy = d->energy[0] + d->energy[1] + joint_limit_torque(inst, x, limits);
    return fmi2OK;
}

/* The private state: the handle frame (turned at initialization) and MuJoCo's integration state. */
size_t model_state_size(const Instance *inst) {
    return 4 * sizeof(double) + mujoco_state_size(&exo(inst)->mj);
}

void model_save_state(const Instance *inst, void *buffer) {
    const Exoskeleton *x = exo(inst);
    memcpy(buffer, x->mj.m->site_quat + 4 * x->handle_site, 4 * sizeof(double));
    mujoco_save_state(&x->mj, (char *)buffer + 4 * sizeof(double));
}

void model_load_state(Instance *inst, const void *buffer) {
    Exoskeleton *x = exo(inst);
    /* A state may be loaded into an instance that was never initialized. */
    if (!x->configured) configure(inst);
    set_handle_frame(x, buffer);
    mujoco_load_state(&x->mj, (const char *)buffer + 4 * sizeof(double));
}
