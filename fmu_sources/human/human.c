/* The human FMU: the musculoskeletal plant of eq. (3)-(4) on MuJoCo with its motor controller.
 *
 * MuJoCo integrates the skeleton (12 hinges, soft joint limits and passive damping from the model
 * file). Everything else is computed here and applied as generalized forces through qfrc_applied,
 * once per internal step, between mj_step1 (positions, velocities, tendon lengths and moment arms)
 * and mj_step2 (accelerations, integration), linearly implicit (see "Linearly implicit
 * integration" below):
 *   - muscle forces F_M = f(u, l_M, l̇_M) (muscle.c) as joint torques J_M^T F_M, J_M = -∂l_M/∂q;
 *   - scapulothoracic contact of TS and AI and the conoid ligament (scapula.c), part of h_H;
 *   - the wrenches F_Hc and F_hand at the hand point H_c, J_Hc^T F.
 * The activations come from the input, are zero, or are integrated by the muscle-force controller
 * (controller.c) as a state of this FMU, together with the effort ξ = ∫ u dt (eq. 16).
 * The muscle paths are MuJoCo's wrapped tendons (paths = mujoco) or a fit of them (paths = fitted,
 * fitted_path.h), with which MuJoCo integrates the model without its tendons.
 *
 * The model file resources/human.xml provides: the hinge joints of JOINT_NAMES and the spatial
 * tendons (the muscle elements) of MUSCLE_NAMES, in order (both lists from model.yaml), each
 * tendon with 6 user numbers F_max [N], optimal fibre length [m], tendon slack length [m],
 * pennation at optimal length [rad], maximum contraction velocity [optimal lengths/s], passive
 * slack length [optimal lengths]; and the sites hand_grip (H_c), TS,
 * AI, conoid_clavicle, conoid_scapula and thorax_ellipsoid (size = radii). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "controller.h"
#include "fitted_path.h"
#include "gh_reaction.h"
#include "linear.h"
#include "mujoco_model.h"
#include "muscle.h"
#include "redistribution.h"
#include "scapula.h"

#define NQ HUMAN_DOF
#define NM HUMAN_MUSCLES

/* Scapulothoracic gliding of the DAS3 real-time model (Chadwick et al. 2014; model.yaml's
 * constants scapula_NAME), unless the model file overrides a number with a <custom><numeric>
 * NAME. DAS3 smooths its dimensionless ellipsoid function with eps; near the surface that function is
 * about -2 d / r, so in depth the smoothing is eps r / 2 with r the mean radius. */
static const struct {
    const char *name;
    double value;
} SCAPULA_NUMBERS[] = {
    {"thorax_contact_stiffness", SCAPULA_THORAX_CONTACT_STIFFNESS}, /* N/m */
    {"thorax_contact_eps", SCAPULA_THORAX_CONTACT_EPS},             /* dimensionless */
    {"conoid_stiffness", SCAPULA_CONOID_STIFFNESS},                 /* N/m */
    {"conoid_rest_length", SCAPULA_CONOID_REST_LENGTH},             /* m */
};
enum { CONTACT_STIFFNESS, CONTACT_EPS, CONOID_STIFFNESS, CONOID_REST_LENGTH };

/* Joints of an arm move below about 50 rad/s; faster means the integration went unstable. */
#define MAX_JOINT_SPEED 200.0 /* rad/s */

/* The force derivatives of a linearly implicit step (see "Linearly implicit integration"). */
typedef struct {
    double B[NQ][NQ]; /* ∂τ/∂q̇ + h ∂τ/∂q */
    double Kv[NQ];    /* ∂τ/∂q q̇_n */
} ImplicitTerms;

/* The coupling port's linearized law in a step (per world axis, translation then rotation): the
 * inputs K_Hc, D_Hc when the human steps alone; none in a joint step, whose caller integrates the
 * coupling itself (fmu.h, "Joint steps"). */
typedef struct {
    const double *K, *D;
} PortLaw;

typedef struct {
    MujocoModel mj;
    int hand_site, hand_body, ts_site, ai_site, conoid_clavicle_site, conoid_scapula_site;
    GhJoint gh;                  /* the glenohumeral joint: distal chain and glenoid frame */
    MujocoPort hand; /* the coupling acts at H_c, integrated implicitly (K_Hc, D_Hc) */
    double hand_jacobian[6][NQ]; /* H_c's at MuJoCo's current kinematics (the port's) */
    MuscleParameters muscle[NM]; /* as in the model file, before the strength scale */
    ThoraxContact thorax;
    Ligament conoid;
    LatentSpace latent;
    /* mjData's position and velocity quantities belong to the current qpos, qvel: the outputs
     * computed them, and the next step need not do it again. */
    bool kinematics_current;

    /* State beyond MuJoCo's: the activations, the effort integral, the joint limits' work. */
    double u[NM];
    double xi[NM];
    double limit_work;

    /* The plant evaluated at the current positions and velocities (evaluate_plant), and what it
     * was evaluated for: the outputs evaluate it at the end of a doStep and the next step at the
     * same state, so the step reuses it when nothing it depends on changed. */
    bool plant_current;
    double plant_u[NM], plant_strength[NM], plant_contact_damping;
    double J_M[NM][NQ];
    double length[NM], speed[NM]; /* l_M, l̇_M */
    double q_L[NQ], qd_L[NQ];     /* the latent coordinates of q_H, q̇_H (eq. 5) */
    MuscleState muscle_state[NM];
    double site_jac[4][3][NQ]; /* translational Jacobians of TS, AI, conoid scapula and clavicle */
    PointContact contact[2];   /* TS, AI */
    LigamentForce ligament;
    DesiredForces desired;
    double demand_multiplier[NQ]; /* the redistributed demand's λ, its next start */
    ActivationStep activation; /* eq. (9) over the current step (controller modes) */

    /* With paths = fitted: the fit, and MuJoCo's model is the skeleton without tendons. */
    FittedPaths *fitted;

    /* The step under way: activations at its start and its implicit terms. */
    double step_u[NM];
    ImplicitTerms implicit;
} Human;

enum { SITE_TS, SITE_AI, SITE_CONOID_SCAPULA, SITE_CONOID_CLAVICLE };

static fmi2Status deferred_outputs(Instance *inst);

/* ---- reading the model file ------------------------------------------------------------------ */

static bool check_joints(const Instance *inst, const mjModel *m) {
    if (m->nq != NQ || m->nv != NQ || m->ntendon != NM || m->nuser_tendon < 7) {
        log_error(inst, "human.xml must have %d hinge joints and %d tendons with 7 user numbers "
                        "(has nq = %d, ntendon = %d, nuser_tendon = %d)",
                  NQ, NM, m->nq, m->ntendon, (int)m->nuser_tendon);
        return false;
    }
    for (int j = 0; j < NQ; j++) {
        int id = mj_name2id(m, mjOBJ_JOINT, JOINT_NAMES[j]);
        if (id != j || m->jnt_type[j] != mjJNT_HINGE) {
            log_error(inst, "human.xml: joint %d must be the hinge %s", j + 1, JOINT_NAMES[j]);
            return false;
        }
    }
    for (int i = 0; i < NM; i++)
        if (mj_name2id(m, mjOBJ_TENDON, MUSCLE_NAMES[i]) != i) {
            log_error(inst, "human.xml: tendon %d must be the muscle %s", i + 1, MUSCLE_NAMES[i]);
            return false;
        }
    return true;
}

static bool read_muscles(const Instance *inst, Human *h) {
    const mjModel *m = h->mj.m;
    for (int i = 0; i < NM; i++) {
        const mjtNum *user = m->tendon_user + i * m->nuser_tendon;
        h->muscle[i] = (MuscleParameters){.f_max = user[0], .l_opt = user[1], .l_slack = user[2],
                                          .pennation = user[3], .v_max = user[4],
                                          .passive_slack = user[5],
                                          .fibre_damping = MUSCLE_FIBRE_DAMPING, .curves = (int)user[6]};
        const char *problem = muscle_parameters_problem(&h->muscle[i]);
        if (problem) {
            log_error(inst, "human.xml: tendon %s: %s", mj_id2name(m, mjOBJ_TENDON, i), problem);
            return false;
        }
    }
    return true;
}

/* A scapula number: the model file's <numeric> of that name if there is one, else DAS3's. */
static double scapula_number(const mjModel *m, int which) {
    int id = mj_name2id(m, mjOBJ_NUMERIC, SCAPULA_NUMBERS[which].name);
    return id >= 0 && m->numeric_size[id] >= 1 ? m->numeric_data[m->numeric_adr[id]]
                                                : SCAPULA_NUMBERS[which].value;
}

static bool find_sites(const Instance *inst, Human *h) {
    const MujocoModel *mj = &h->mj;
    h->hand_site = mujoco_id(inst, mj, mjOBJ_SITE, "hand_grip");
    h->ts_site = mujoco_id(inst, mj, mjOBJ_SITE, "TS");
    h->ai_site = mujoco_id(inst, mj, mjOBJ_SITE, "AI");
    h->conoid_clavicle_site = mujoco_id(inst, mj, mjOBJ_SITE, "conoid_clavicle");
    h->conoid_scapula_site = mujoco_id(inst, mj, mjOBJ_SITE, "conoid_scapula");
    int thorax = mujoco_id(inst, mj, mjOBJ_SITE, "thorax_ellipsoid");
    if (h->hand_site < 0 || h->ts_site < 0 || h->ai_site < 0 || h->conoid_clavicle_site < 0 ||
        h->conoid_scapula_site < 0 || thorax < 0)
        return false;
    const mjModel *m = mj->m;
    if (m->site_bodyid[thorax] != 0) {
        log_error(inst, "human.xml: the site thorax_ellipsoid must belong to the world body");
        return false;
    }
    if (!gh_joint_init(&h->gh, m, h->ts_site, h->ai_site)) {
        log_error(inst, "human.xml: needs a body humerus whose parent carries TS and AI");
        return false;
    }
    h->hand_body = m->site_bodyid[h->hand_site];
    h->hand.site = h->hand_site;
    ThoraxContact *c = &h->thorax;
    memcpy(c->centre, m->site_pos + 3 * thorax, sizeof c->centre);
    memcpy(c->radii, m->site_size + 3 * thorax, sizeof c->radii);
    mju_quat2Mat(c->rotation, m->site_quat + 4 * thorax);
    double mean_radius = cbrt(c->radii[0] * c->radii[1] * c->radii[2]);
    c->stiffness = scapula_number(m, CONTACT_STIFFNESS);
    c->smoothing = scapula_number(m, CONTACT_EPS) * mean_radius / 2;
    h->conoid = (Ligament){.stiffness = scapula_number(m, CONOID_STIFFNESS),
                           .rest_length = scapula_number(m, CONOID_REST_LENGTH)};
    if (!(c->stiffness >= 0 && c->smoothing > 0 && h->conoid.stiffness >= 0 &&
          h->conoid.rest_length >= 0)) {
        log_error(inst, "human.xml: scapula numbers must be >= 0 (eps > 0)");
        return false;
    }
    return true;
}

/* Geom collisions play no part (the scapulothoracic contact is the penalty law here), and a
 * numerical failure must surface as an error, not as a silent reset of the state. The implicit
 * force terms assume MuJoCo's implicitfast step (M + h D_joint). */
static void configure(mjModel *m) {
    m->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_AUTORESET;
    m->opt.integrator = mjINT_IMPLICITFAST;
}

/* paths = fitted: fit the loaded model's tendons (or read the fit from the cache), then replace
 * the model by its skeleton, so that MuJoCo computes no tendon (fitted_path.h). */
static bool use_fitted_paths(const Instance *inst, Human *h) {
    char error[1000] = "", path[4096];
    int cached = 0;
    h->fitted = fitted_paths_of_model(h->mj.m, &cached, error, sizeof error);
    if (!h->fitted) {
        log_error(inst, "cannot fit the muscle paths: %s", error);
        return false;
    }
    log_info(inst, "muscle paths: %s", cached ? "fit read from the cache" : "fitted and cached");
    log_warning(inst, "with fitted muscle paths F_GH, GH_angle and GH_rim are not computed (they "
                      "stay 0): the glenohumeral reaction needs the wrapped paths' segments");
    mjModel *skeleton = NULL;
    if (resource_path(inst, "human.xml", path, sizeof path))
        skeleton = fitted_paths_skeleton(path, error, sizeof error);
    mjData *d = skeleton ? mj_makeData(skeleton) : NULL;
    if (!d) {
        if (skeleton) mj_deleteModel(skeleton);
        log_error(inst, "cannot build the skeleton model: %s", error);
        return false;
    }
    mj_deleteData(h->mj.d);
    mj_deleteModel(h->mj.m);
    h->mj.m = skeleton;
    h->mj.d = d;
    configure(skeleton);
    return find_sites(inst, h);
}

fmi2Status model_instantiate(Instance *inst) {
    Human *h = calloc(1, sizeof *h);
    if (!h) {
        log_error(inst, "out of memory");
        return fmi2Error;
    }
    inst->model = h;
    h->hand.jacobian = &h->hand_jacobian[0][0];
    if (!mujoco_load(inst, "human.xml", &h->mj) || !check_joints(inst, h->mj.m) ||
        !read_muscles(inst, h) || !find_sites(inst, h))
        return fmi2Error;
    configure(h->mj.m);
    h->mj.max_speed = MAX_JOINT_SPEED;
    inst->deferred = (DeferredOutputs){
        .ranges = {{offsetof(ModelVariables, tau_M), offsetof(ModelVariables, GH_rim) + sizeof(double)},
                   {offsetof(ModelVariables, F_Md), offsetof(ModelVariables, F_Md) + sizeof inst->v.F_Md}},
        .compute = deferred_outputs};
    return fmi2OK;
}

void model_free(Instance *inst) {
    Human *h = inst->model;
    if (!h) return;
    mujoco_free(&h->mj);
    fitted_paths_free(h->fitted);
    free(h);
    inst->model = NULL;
}

/* ---- initialization -------------------------------------------------------------------------- */

/* Add the payload to the hand body: mass, centre of mass and inertia combined by the parallel-axis
 * theorem, so gravity, inertia and Coriolis forces of the held object all follow from MuJoCo. */
static void add_payload(const Instance *inst, Human *h) {
    mjModel *m = h->mj.m;
    double m_p = inst->v.payload_mass;
    if (m_p <= 0) return;
    int b = h->hand_body, s = h->hand_site;
    double R_site[9], R_hand[9], c_p[3], c_h[3], c[3];
    mju_quat2Mat(R_site, m->site_quat + 4 * s);
    mju_quat2Mat(R_hand, m->body_iquat + 4 * b);
    mju_mulMatVec(c_p, R_site, inst->v.payload_offset, 3, 3);
    mju_addTo(c_p, m->site_pos + 3 * s, 3);
    mju_copy(c_h, m->body_ipos + 3 * b, 3);
    double m_h = m->body_mass[b], total = m_h + m_p;
    for (int i = 0; i < 3; i++) c[i] = (m_h * c_h[i] + m_p * c_p[i]) / total;

    /* I = R_h diag(I_h) R_h^T + R_s diag(I_p) R_s^T + point-mass terms about the new centre. */
    double I[9] = {0};
    const double *parts[2][3] = {{R_hand, m->body_inertia + 3 * b, c_h},
                                 {R_site, inst->v.payload_inertia, c_p}};
    const double masses[2] = {m_h, m_p};
    for (int k = 0; k < 2; k++) {
        const double *R = parts[k][0], *diag = parts[k][1], *x = parts[k][2];
        double r[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]}, r2 = mju_dot(r, r, 3);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double rot = 0;
                for (int a = 0; a < 3; a++) rot += R[3 * i + a] * diag[a] * R[3 * j + a];
                I[3 * i + j] += rot + masses[k] * ((i == j) * r2 - r[i] * r[j]);
            }
    }
    double eigval[3], eigvec[9], quat[4];
    mju_eig3(eigval, eigvec, quat, I);
    m->body_mass[b] = total;
    mju_copy(m->body_ipos + 3 * b, c, 3);
    mju_copy(m->body_iquat + 4 * b, quat, 4);
    mju_copy(m->body_inertia + 3 * b, eigval, 3);
    mj_setConst(m, h->mj.d);
}

/* After MuJoCo's position stage: the hand's Jacobian for the port, its outputs and its joint
 * step, computed once for the kinematics instead of at each use. */
static void kinematics_computed(Human *h) {
    mujoco_site_jacobian(&h->mj, h->hand_site, &h->hand_jacobian[0][0]);
}

/* At rest in q_H0: also what the outputs show during initialization mode, so an importer can
 * place the exoskeleton's handle at the hand before the simulation starts. */
static void set_initial_posture(const Instance *inst, Human *h) {
    mj_resetData(h->mj.m, h->mj.d);
    mju_copy(h->mj.d->qpos, inst->v.q_H0, NQ);
    mj_forward(h->mj.m, h->mj.d);
    kinematics_computed(h);
    h->kinematics_current = true;
    h->plant_current = false;
}

/* The activations at the start: the clipped input in activation mode, u_0 (the start of eq. 9's
 * integrator, e.g. a static optimum that holds q_H0) under a controller, zero when passive. */
static void initial_activation(const Instance *inst, double u[NM]) {
    for (int i = 0; i < NM; i++) {
        double given = inst->v.mode == MODE_ACTIVATION ? inst->v.u_in[i]
                       : inst->v.mode == MODE_PASSIVE  ? 0
                                                       : inst->v.u_0[i];
        u[i] = fmin(1.0, fmax(0.0, given));
    }
}

fmi2Status model_initialize(Instance *inst) {
    Human *h = inst->model;
    const char *problem = latent_space_init(&h->latent, inst->v.W, inst->v.s, inst->v.q_bar);
    if (problem) {
        log_error(inst, "parameter W: %s", problem);
        return fmi2Error;
    }
    if (inst->v.paths == PATHS_FITTED && !h->fitted && !use_fitted_paths(inst, h))
        return fmi2Error;
    mjModel *m = h->mj.m; /* with fitted paths: the skeleton */
    add_payload(inst, h);
    for (int j = 0; j < NQ; j++) m->dof_damping[j] *= inst->v.damping_scale;
    set_initial_posture(inst, h);
    h->hand.wave = inst->v.port_wave;
    memset(h->xi, 0, sizeof h->xi);
    memset(h->demand_multiplier, 0, sizeof h->demand_multiplier);
    h->limit_work = 0;
    initial_activation(inst, h->u);
    for (int j = 0; j < NQ; j++) {
        if (m->jnt_limited[j] && (inst->v.q_H0[j] < m->jnt_range[2 * j] ||
                                  inst->v.q_H0[j] > m->jnt_range[2 * j + 1]))
            log_warning(inst, "q_H0[%d] = %g rad (%s) is outside the joint range [%g, %g]", j + 1,
                        inst->v.q_H0[j], JOINT_NAMES[j], m->jnt_range[2 * j],
                        m->jnt_range[2 * j + 1]);
    }
    return fmi2OK;
}

/* ---- the plant ------------------------------------------------------------------------------- */

/* J_M = -ten_J (MuJoCo's tendon Jacobian ∂l/∂q, stored sparse by row). */
static void muscle_jacobian(const mjModel *m, const mjData *d, double J_M[NM][NQ]) {
    memset(J_M, 0, sizeof(double) * NM * NQ);
    for (int i = 0; i < NM; i++) {
        int adr = m->ten_J_rowadr[i];
        for (int k = 0; k < m->ten_J_rownnz[i]; k++)
            J_M[i][m->ten_J_colind[adr + k]] = -d->ten_J[adr + k];
    }
}

/* l_M, l̇_M and J_M: MuJoCo's wrapped tendons, or the fitted paths (∂l/∂q from the fit). */
static void muscle_paths(Human *h) {
    const mjModel *m = h->mj.m;
    const mjData *d = h->mj.d;
    if (!h->fitted) {
        muscle_jacobian(m, d, h->J_M);
        memcpy(h->length, d->ten_length, sizeof h->length);
        memcpy(h->speed, d->ten_velocity, sizeof h->speed);
        return;
    }
    fitted_paths_evaluate(h->fitted, d->qpos, h->length, &h->J_M[0][0]);
    for (int i = 0; i < NM; i++) {
        h->speed[i] = 0;
        for (int j = 0; j < NQ; j++) {
            h->speed[i] += h->J_M[i][j] * d->qvel[j];
            h->J_M[i][j] = -h->J_M[i][j];
        }
    }
}

static double site_velocity(const double jac[3][NQ], const double *qvel, int axis) {
    double v = 0;
    for (int j = 0; j < NQ; j++) v += jac[axis][j] * qvel[j];
    return v;
}

/* Muscle, contact and ligament forces at the current positions and velocities, for activations u,
 * and the latent coordinates there (for the outputs and the controller). Needs mj_fwdPosition and
 * mj_fwdVelocity (or mj_step1) to have run. */
static void evaluate_plant(const Instance *inst, Human *h, const double u[NM]) {
    const mjModel *m = h->mj.m;
    const mjData *d = h->mj.d;
    if (h->plant_current && memcmp(h->plant_u, u, sizeof h->plant_u) == 0 &&
        memcmp(h->plant_strength, inst->v.strength, sizeof h->plant_strength) == 0 &&
        h->plant_contact_damping == inst->v.contact_damping)
        return;
    h->plant_current = true;
    memcpy(h->plant_u, u, sizeof h->plant_u);
    memcpy(h->plant_strength, inst->v.strength, sizeof h->plant_strength);
    h->plant_contact_damping = inst->v.contact_damping;
    muscle_paths(h);
    for (int i = 0; i < NM; i++) {
        MuscleParameters p = h->muscle[i];
        p.f_max *= inst->v.strength[i];
        p.fibre_damping *= inst->v.damping_scale;
        muscle_evaluate(&p, u[i], h->length[i], h->speed[i], &h->muscle_state[i]);
    }
    const int sites[4] = {h->ts_site, h->ai_site, h->conoid_scapula_site, h->conoid_clavicle_site};
    for (int k = 0; k < 4; k++)
        mj_jacSite(m, d, &h->site_jac[k][0][0], NULL, sites[k]);
    h->thorax.damping = inst->v.contact_damping;
    for (int k = 0; k < 2; k++) {
        double v[3];
        for (int a = 0; a < 3; a++) v[a] = site_velocity(h->site_jac[k], d->qvel, a);
        thorax_contact(&h->thorax, d->site_xpos + 3 * sites[k], v, &h->contact[k]);
    }
    ligament_evaluate(&h->conoid, d->site_xpos + 3 * h->conoid_clavicle_site,
                      d->site_xpos + 3 * h->conoid_scapula_site, &h->ligament);
    latent_coordinates(&h->latent, d->qpos, d->qvel, h->q_L, h->qd_L);
}

/* qfrc_applied = J_M^T F + point forces of contact and ligament + wrenches at H_c. */
static void apply_forces(const Instance *inst, Human *h, const double F[NM], PortLaw port) {
    mjData *d = h->mj.d;
    double *qfrc = d->qfrc_applied;
    for (int j = 0; j < NQ; j++) {
        qfrc[j] = 0;
        for (int i = 0; i < NM; i++) qfrc[j] += h->J_M[i][j] * F[i];
    }
    const double *point_force[4] = {h->contact[0].force, h->contact[1].force, h->ligament.force,
                                    h->ligament.force};
    const double sign[4] = {1, 1, 1, -1}; /* the clavicle point gets the ligament's reaction */
    for (int k = 0; k < 4; k++)
        for (int j = 0; j < NQ; j++)
            for (int a = 0; a < 3; a++)
                qfrc[j] += sign[k] * h->site_jac[k][a][j] * point_force[k][a];
    double wrench[6];
    /* The handle is held at its pose of the communication point (no partner twist, so the step
     * length does not enter): the human steps first, and predicting the handle from the human's
     * side too makes the two predictions feed each other and diverge. */
    mujoco_port_wrench(&h->mj, &h->hand, inst->v.F_Hc, port.K, port.D, NULL, 0.0, wrench);
    for (int a = 0; a < 6; a++) wrench[a] += inst->v.F_hand[a];
    mujoco_apply_wrench(&h->mj, wrench, d->site_xpos + 3 * h->hand_site, h->hand_body);
}

/* ---- the controller -------------------------------------------------------------------------- */

static bool controlled(const Instance *inst) {
    return inst->v.mode == MODE_LATENT || inst->v.mode == MODE_JOINT;
}

static bool redistributed(const Instance *inst) {
    return controlled(inst) && inst->v.demand == DEMAND_REDISTRIBUTED;
}

/* The paper's F_Md shared by the muscles' current strength (redistribution.h). */
static void redistribute(const Instance *inst, Human *h, bool derivatives, DesiredForces *out) {
    double psi[NM], passive[NM];
    for (int i = 0; i < NM; i++) {
        psi[i] = h->muscle_state[i].psi;
        passive[i] = h->muscle_state[i].force - h->plant_u[i] * psi[i];
    }
    if (!redistribute_demand(h->J_M, psi, passive, derivatives, h->demand_multiplier,
                             out))
        log_warning(inst, "t = %g s: the redistributed demand did not converge", h->mj.d->time);
}

/* A law's gains as the controller applies them: as given, or scaled by each muscle's share of
 * the mean F_max (gain_scaling = fmax), into the caller's K and D. */
typedef struct {
    double K[NM], D[NM];
} ScaledGains;

static MuscleImpedance applied_gains(const Instance *inst, const Human *h, const double *K,
                                     const double *D, ScaledGains *scaled) {
    if (inst->v.gain_scaling != GAIN_SCALING_FMAX) return (MuscleImpedance){.K = K, .D = D};
    double f_max[NM], mean = 0;
    for (int i = 0; i < NM; i++) {
        f_max[i] = h->muscle[i].f_max * inst->v.strength[i];
        mean += f_max[i] / NM;
    }
    for (int i = 0; i < NM; i++) {
        double share = mean > 0 ? f_max[i] / mean : 0;
        scaled->K[i] = K[i] * share;
        scaled->D[i] = D[i] * share;
    }
    return (MuscleImpedance){.K = scaled->K, .D = scaled->D};
}

/* F_Md of the active control law at the current state and inputs (zero without a controller),
 * with its derivatives for a step, into out. */
static void desired_forces(const Instance *inst, Human *h, bool derivatives, DesiredForces *out) {
    const mjData *d = h->mj.d;
    const ModelVariables *v = &inst->v;
    ScaledGains first, second;
    if (v->mode == MODE_LATENT)
        desired_forces_latent(&h->latent, h->J_M, d->qpos, d->qvel, h->q_L, h->qd_L, v->q_Ld,
                              v->qd_Ld,
                              applied_gains(inst, h, v->K_ML, v->D_ML, &first),
                              applied_gains(inst, h, v->K_MP, v->D_MP, &second), derivatives,
                              out);
    else if (v->mode == MODE_JOINT)
        desired_forces_joint(h->J_M, d->qpos, d->qvel, v->q_Hd, v->qd_Hd,
                             applied_gains(inst, h, v->K_MJ, v->D_MJ, &first), derivatives,
                             out);
    else
        memset(out, 0, sizeof *out);
    if (redistributed(inst)) redistribute(inst, h, derivatives, out);
}

/* The rows of F_Md's derivatives that a step of the laws alone uses: those of the muscles whose
 * activation moves freely (gain > 0: add_muscle_terms, correct_activation), known only once the
 * activations are predicted from F_Md. */
static void desired_force_rows(const Instance *inst, Human *h) {
    const ModelVariables *v = &inst->v;
    bool which[NM];
    for (int i = 0; i < NM; i++) which[i] = h->activation.gain[i] > 0;
    ScaledGains first, second;
    if (v->mode == MODE_LATENT)
        desired_force_rows_latent(&h->latent, h->J_M,
                                  applied_gains(inst, h, v->K_ML, v->D_ML, &first),
                                  applied_gains(inst, h, v->K_MP, v->D_MP, &second), which,
                                  &h->desired);
    else
        desired_force_rows_joint(h->J_M, applied_gains(inst, h, v->K_MJ, v->D_MJ, &first), which,
                                 &h->desired);
}

/* The activations that act now: the state of the muscle-force controller, or the clipped input. */
static void current_activation(const Instance *inst, const Human *h, double u[NM]) {
    for (int i = 0; i < NM; i++) {
        switch (inst->v.mode) {
        case MODE_ACTIVATION: u[i] = fmin(1.0, fmax(0.0, inst->v.u_in[i])); break;
        case MODE_PASSIVE: u[i] = 0; break;
        default: u[i] = h->u[i];
        }
    }
}

/* Eq. (9) with F_Md at the start of the step: the predicted activations and forces. */
static void predict_activation(const Instance *inst, Human *h, double dt) {
    double F_M[NM], psi[NM], psi_min[NM];
    for (int i = 0; i < NM; i++) {
        F_M[i] = h->muscle_state[i].force;
        psi[i] = h->muscle_state[i].psi;
        psi_min[i] = inst->v.psi_min * h->muscle[i].f_max * inst->v.strength[i];
    }
    activation_predict(&h->desired, F_M, psi, psi_min, inst->v.T_inv, dt, h->u, &h->activation);
}

/* ---- stepping -------------------------------------------------------------------------------- */

/* Linearly implicit integration.
 *
 * The forces computed here change within a step more than an explicit step can follow: the
 * muscles' force-velocity damping at high activation, the passive fibres, the stiff contact and
 * ligament, and above all the controller, whose damping term D J_M q̇ reaches the muscles through
 * eq. (9) within T and over a step acts like a stiffness h T^-1 D J_M^T J_M (the paper's gains
 * would need a far smaller step explicitly). So each force is taken at the end of the step, to first
 * order: τ(q_n+1, q̇_n+1) ≈ τ_n + K h q̇_n+1 + C Δq̇ with K = ∂τ/∂q and C = ∂τ/∂q̇ (for the
 * controller: through the change of F_Md, see controller.h; the change of J_M itself is left
 * out). MuJoCo's step solves (M + h D_joint) Δq̇ = h f; with these forces in f it becomes
 *   (M + h D_joint - h B) y = f_n + h K q̇_n,   B = C + h K,   y = Δq̇ / h,
 * and adding h K q̇_n + h B y to qfrc_applied makes MuJoCo's own step take it. */

/* A point force F(p, v) with p = A q (A the 3 x NQ Jacobian of the point):
 * B += A^T (∂F/∂v + h ∂F/∂p) A, Kv += A^T (∂F/∂p) A q̇. */
static void add_point_terms(ImplicitTerms *t, const double A[3][NQ], const double stiffness[9],
                            const double *damping, double dt, const double *qvel) {
    double S[9], SA[3][NQ], Av[3], SAv[3];
    for (int k = 0; k < 9; k++) S[k] = dt * stiffness[k] + (damping ? damping[k] : 0);
    for (int i = 0; i < 3; i++) {
        Av[i] = 0;
        for (int b = 0; b < NQ; b++) {
            SA[i][b] = S[3 * i] * A[0][b] + S[3 * i + 1] * A[1][b] + S[3 * i + 2] * A[2][b];
            Av[i] += A[i][b] * qvel[b];
        }
    }
    for (int i = 0; i < 3; i++)
        SAv[i] = stiffness[3 * i] * Av[0] + stiffness[3 * i + 1] * Av[1] +
                 stiffness[3 * i + 2] * Av[2];
    for (int a = 0; a < NQ; a++) {
        for (int b = 0; b < NQ; b++)
            t->B[a][b] += A[0][a] * SA[0][b] + A[1][a] * SA[1][b] + A[2][a] * SA[2][b];
        t->Kv[a] += A[0][a] * SAv[0] + A[1][a] * SAv[1] + A[2][a] * SAv[2];
    }
}

/* τ = J_M^T F with F changing by k dl + c dl̇ + g dF_Md, dl = -J_M dq:
 * B += -J_M^T diag(c + h k) J_M + J_M^T diag(g) (∂F_Md/∂q̇ + h ∂F_Md/∂q), and
 * Kv += -J_M^T (k J_M q̇) + J_M^T (g ∂F_Md/∂q q̇). Zero weights and zero moment arms are skipped
 * (u = 0 with slack fibres gives a muscle no term; a muscle crosses only some joints). */
static void add_muscle_terms(const Instance *inst, const Human *h, ImplicitTerms *t, double dt,
                             const double *qvel) {
    bool control = controlled(inst);
    for (int i = 0; i < NM; i++) {
        const double *J = h->J_M[i];
        double k = h->muscle_state[i].stiffness, c = h->muscle_state[i].damping;
        double g = control ? h->activation.gain[i] : 0, w = -(c + dt * k);
        /* row = ∂F/∂q̇ + h ∂F/∂q, so that the muscle adds J_M^T row to B */
        double Jv = 0, dqv = 0, row[NQ];
        for (int j = 0; j < NQ; j++) {
            Jv += J[j] * qvel[j];
            row[j] = w * J[j];
        }
        if (g > 0)
            for (int j = 0; j < NQ; j++) {
                dqv += h->desired.dq[i][j] * qvel[j];
                row[j] += g * (h->desired.dqd[i][j] + dt * h->desired.dq[i][j]);
            }
        double f = -k * Jv + g * dqv; /* ∂F/∂q q̇ */
        for (int a = 0; a < NQ; a++) {
            if (J[a] == 0) continue;
            t->Kv[a] += J[a] * f;
            add_scaled(NQ, t->B[a], J[a], row);
        }
    }
}

static void implicit_terms(const Instance *inst, const Human *h, double dt, PortLaw port,
                           ImplicitTerms *t) {
    const double *qvel = h->mj.d->qvel;
    memset(t, 0, sizeof *t);
    add_muscle_terms(inst, h, t, dt, qvel);
    for (int k = 0; k < 2; k++)
        add_point_terms(t, h->site_jac[k], h->contact[k].stiffness, h->contact[k].damping, dt,
                        qvel);
    /* The ligament acts on the difference of its scapula and clavicle points. */
    double relative[3][NQ];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < NQ; j++)
            relative[i][j] = h->site_jac[SITE_CONOID_SCAPULA][i][j] -
                             h->site_jac[SITE_CONOID_CLAVICLE][i][j];
    add_point_terms(t, relative, h->ligament.stiffness, NULL, dt, qvel);
    /* The coupling port: F = F_Hc - K dx - D dv at H_c. */
    mujoco_port_terms(&h->mj, &h->hand, port.K, port.D, dt, &t->B[0][0], t->Kv);
}

/* The step's linear system A y = b (row-major), y = Δq̇ / h (mujoco_model.h). */
static void implicit_system(const Instance *inst, Human *h, double dt, PortLaw port, double *A,
                            double *b) {
    implicit_terms(inst, h, dt, port, &h->implicit);
    mujoco_implicit_system(&h->mj, dt, &h->implicit.B[0][0], h->implicit.Kv, A, b);
}

/* u at the end of the step from the change of F_Md the step produced. Only a muscle whose u moves
 * freely (gain > 0) takes its change: the others' are not summed. */
static void correct_activation(Human *h, double dt, const double qvel_old[NQ]) {
    const double *qvel = h->mj.d->qvel;
    double dF_Md[NM], psi[NM];
    for (int i = 0; i < NM; i++) {
        dF_Md[i] = 0;
        psi[i] = h->muscle_state[i].psi;
        if (!(h->activation.gain[i] > 0)) continue;
        for (int j = 0; j < NQ; j++)
            dF_Md[i] += h->desired.dq[i][j] * dt * qvel[j] +
                        h->desired.dqd[i][j] * (qvel[j] - qvel_old[j]);
    }
    activation_correct(&h->activation, psi, dF_Md, h->u);
}

/* The first half of a step: forces at the start of the step and the step's linear system. */
static void begin_step(Instance *inst, Human *h, double dt, PortLaw port, double *A, double *b) {
    mjModel *m = h->mj.m;
    mjData *d = h->mj.d;
    m->opt.timestep = dt;
    /* mj_step1 is mj_fwdPosition and mj_fwdVelocity (the model has no sensors or controls). */
    if (!h->kinematics_current) {
        mj_step1(m, d);
        kinematics_computed(h);
    }
    if (inst->step_begins) mujoco_port_begin(&h->mj, &h->hand);
    double *u = h->step_u, F[NM];
    current_activation(inst, h, u);
    evaluate_plant(inst, h, u);
    if (controlled(inst)) {
        /* The redistributed demand needs every row of the law's derivatives. */
        bool every_row = redistributed(inst);
        desired_forces(inst, h, every_row, &h->desired);
        predict_activation(inst, h, dt);
        if (!every_row) desired_force_rows(inst, h);
    }
    for (int i = 0; i < NM; i++)
        F[i] = controlled(inst) ? h->activation.force[i] : h->muscle_state[i].force;
    apply_forces(inst, h, F, port);
    implicit_system(inst, h, dt, port, A, b);
}

/* The second half: with the solution y, qfrc_applied += h B y (plus an extra generalized force,
 * or NULL) makes MuJoCo's own step take the implicit terms; then the controller's state. The
 * joint limits act in MuJoCo's step, so the accelerations it takes differ from y where a limit
 * engages: they are returned in taken (or NULL). */
static fmi2Status finish_step(Instance *inst, Human *h, double dt, PortLaw port,
                              const double y[NQ], const double *force, double *taken) {
    mjModel *m = h->mj.m;
    mjData *d = h->mj.d;
    double dF[6];
    if (force && !mujoco_port_joint_change(&h->mj, &h->hand, force, dF)) {
        log_error(inst, "t = %g s: the hand's Jacobian is singular", d->time);
        return fmi2Error;
    }
    for (int i = 0; i < NQ; i++) {
        for (int j = 0; j < NQ; j++) d->qfrc_applied[i] += dt * h->implicit.B[i][j] * y[j];
        if (force) d->qfrc_applied[i] += force[i];
    }
    double qvel_old[NQ];
    mju_copy(qvel_old, d->qvel, NQ);
    mj_step2(m, d);
    mujoco_port_step_done(&h->mj, &h->hand, port.K, port.D, force ? dF : NULL, dt);
    h->kinematics_current = h->plant_current = false;
    /* The limits' force acts with the step's mean velocity (as the kinetic energy sees it). */
    for (int j = 0; j < NQ; j++)
        h->limit_work += dt * d->qfrc_constraint[j] * 0.5 * (qvel_old[j] + d->qvel[j]);
    if (taken)
        for (int j = 0; j < NQ; j++) taken[j] = (d->qvel[j] - qvel_old[j]) / dt;
    if (controlled(inst)) correct_activation(h, dt, qvel_old);
    else memcpy(h->u, h->step_u, sizeof h->u);
    /* ξ integrates u linearly interpolated over the step (trapezoid). */
    for (int i = 0; i < NM; i++) h->xi[i] += 0.5 * dt * (h->step_u[i] + h->u[i]);
    return mujoco_stable(inst, &h->mj) ? fmi2OK : fmi2Error;
}

fmi2Status model_step(Instance *inst, double dt) {
    Human *h = inst->model;
    double A[NQ * NQ], y[NQ];
    PortLaw port = {inst->v.K_Hc, inst->v.D_Hc};
    begin_step(inst, h, dt, port, A, y);
    if (!solve_linear(NQ, A, y)) {
        log_error(inst, "the implicit step is singular at t = %g s (reduce internal_step)",
                  h->mj.d->time);
        return fmi2Error;
    }
    return finish_step(inst, h, dt, port, y, NULL, NULL);
}

/* ---- joint steps (fmu.h): the coupling port at H_c is the caller's ----------------------------- */

int model_joint_size(const Instance *inst) { return NQ; }

fmi2Status model_joint_system(Instance *inst, double dt, double *A, double *b, double *J,
                              double twist[EXOCOSIM_JOINT_PORT]) {
    Human *h = inst->model;
    begin_step(inst, h, dt, (PortLaw){MUJOCO_NO_PORT_LAW, MUJOCO_NO_PORT_LAW}, A, b);
    mujoco_port_motion(&h->mj, &h->hand, J, twist);
    return fmi2OK;
}

fmi2Status model_joint_finish(Instance *inst, double dt, double *y, const double *force) {
    return finish_step(inst, inst->model, dt,
                       (PortLaw){MUJOCO_NO_PORT_LAW, MUJOCO_NO_PORT_LAW}, y, force, y);
}

/* ---- outputs --------------------------------------------------------------------------------- */

static double energy(const Human *h, const double strength[NM]) {
    const mjModel *m = h->mj.m;
    mjData *d = h->mj.d;
    mj_energyPos(m, d);
    mj_energyVel(m, d);
    double e = d->energy[0] + d->energy[1];
    for (int i = 0; i < NM; i++) {
        MuscleParameters p = h->muscle[i];
        p.f_max *= strength[i];
        e += muscle_passive_energy(&p, h->length[i]);
    }
    return e + h->contact[0].energy + h->contact[1].energy + h->ligament.energy;
}

fmi2Status model_outputs(Instance *inst) {
    Human *h = inst->model;
    const mjModel *m = h->mj.m;
    mjData *d = h->mj.d;
    ModelVariables *v = &inst->v;
    if (inst->state == STATE_INITIALIZATION) set_initial_posture(inst, h);
    if (!h->kinematics_current) {
        mj_fwdPosition(m, d);
        mj_fwdVelocity(m, d);
        kinematics_computed(h);
        h->kinematics_current = true;
    }
    current_activation(inst, h, v->u);
    evaluate_plant(inst, h, v->u);
    /* F_Md when read (deferred_outputs); the redistributed demand is solved here, since its
     * solution starts the next step's (h->demand_multiplier), and read from h->desired. */
    if (redistributed(inst)) desired_forces(inst, h, false, &h->desired);
    mju_copy(v->q_H, d->qpos, NQ);
    mju_copy(v->qd_H, d->qvel, NQ);
    mujoco_site_pose(&h->mj, h->hand_site, v->hand_pose);
    mujoco_port_twist(&h->mj, &h->hand, v->hand_twist);
    mujoco_port_applied(&h->hand, v->F_Hc, v->F_Hc_applied);
    for (int i = 0; i < NM; i++) {
        v->l_M[i] = h->length[i];
        v->ld_M[i] = h->speed[i];
        v->F_M[i] = h->muscle_state[i].force;
        v->Psi[i] = h->muscle_state[i].psi;
        v->xi[i] = h->xi[i];
    }
    mju_copy(v->q_L, h->q_L, NQ);
    v->limit_work = h->limit_work;
    return fmi2OK;
}

/* The muscles' joint torques and Jacobian, the scapula's forces, the energy, the glenohumeral
 * reaction and F_Md, deferred until read (fmu.h): nothing feeds them back, and an importer
 * records them at most every few steps. They read the mjData of model_outputs (the next step has
 * not begun), the plant it evaluated and the outputs it set; F_Md goes through a copy, leaving
 * the step's own, but for the redistributed demand, which model_outputs solved. */
static fmi2Status deferred_outputs(Instance *inst) {
    Human *h = inst->model;
    ModelVariables *v = &inst->v;
    if (redistributed(inst)) {
        memcpy(v->F_Md, h->desired.F_Md, sizeof v->F_Md);
    } else {
        DesiredForces desired;
        desired_forces(inst, h, false, &desired);
        memcpy(v->F_Md, desired.F_Md, sizeof v->F_Md);
    }
    memcpy(v->J_M, h->J_M, sizeof v->J_M);
    for (int j = 0; j < NQ; j++) {
        v->tau_M[j] = 0;
        for (int i = 0; i < NM; i++) v->tau_M[j] += h->J_M[i][j] * h->muscle_state[i].force;
    }
    for (int a = 0; a < 3; a++) {
        v->F_scapula[0][a] = h->contact[0].force[a];
        v->F_scapula[1][a] = h->contact[1].force[a];
        v->F_scapula[2][a] = h->ligament.force[a];
    }
    v->scapula_depth[0] = h->contact[0].depth;
    v->scapula_depth[1] = h->contact[1].depth;
    v->energy = energy(h, v->strength);
    double f_hand[3];
    for (int a = 0; a < 3; a++) f_hand[a] = v->F_Hc_applied[a] + v->F_hand[a];
    /* The reaction sums the muscles' pull along their path segments, which only MuJoCo's wrapped
     * paths have: with fitted paths it is not computed (zero; said once at initialization). */
    GhReaction gh = {0};
    if (!h->fitted) gh_reaction(&h->gh, h->mj.m, h->mj.d, v->F_M, f_hand, &gh);
    mju_copy3(v->F_GH, gh.force);
    v->GH_angle = gh.angle;
    v->GH_rim = gh.rim;
    return fmi2OK;
}

/* The first range of deferred outputs: these, one after the other in ModelVariables (model.yaml). */
_Static_assert(offsetof(ModelVariables, GH_rim) + sizeof(double) - offsetof(ModelVariables, tau_M) ==
                   sizeof(double[NQ]) + sizeof(double[NM][NQ]) + sizeof(double[3][3]) +
                       sizeof(double[2]) + sizeof(double[1 + 3 + 1 + 1]),
               "model.yaml must declare tau_M, J_M, F_scapula, scapula_depth, energy, F_GH, "
               "GH_angle and GH_rim one after the other");

/* ---- FMU state: MuJoCo's integration state, then u, ξ and the limits' work ------------------- */

size_t model_state_size(const Instance *inst) {
    const Human *h = inst->model;
    return mujoco_state_size(&h->mj) + sizeof h->u + sizeof h->xi + sizeof h->limit_work;
}

void model_save_state(const Instance *inst, void *buffer) {
    const Human *h = inst->model;
    char *p = buffer;
    mujoco_save_state(&h->mj, p);
    p += mujoco_state_size(&h->mj);
    memcpy(p, h->u, sizeof h->u);
    memcpy(p + sizeof h->u, h->xi, sizeof h->xi);
    memcpy(p + sizeof h->u + sizeof h->xi, &h->limit_work, sizeof h->limit_work);
}

void model_load_state(Instance *inst, const void *buffer) {
    Human *h = inst->model;
    const char *p = buffer;
    mujoco_load_state(&h->mj, p); /* (runs MuJoCo's position stage) */
    kinematics_computed(h);
    h->kinematics_current = h->plant_current = false;
    p += mujoco_state_size(&h->mj);
    memcpy(h->u, p, sizeof h->u);
    memcpy(h->xi, p + sizeof h->u, sizeof h->xi);
    memcpy(&h->limit_work, p + sizeof h->u + sizeof h->xi, sizeof h->limit_work);
}
