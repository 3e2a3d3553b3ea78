/* MuJoCo inside an FMU: load the model file from the FMU's resources, keep the state for
 * fmi2GetFMUstate. Used by the FMUs that declare `mujoco: true` in their model.yaml. */
#ifndef EXOCOSIM_MUJOCO_MODEL_H
#define EXOCOSIM_MUJOCO_MODEL_H

#include <mujoco/mujoco.h>

#include "fmu.h"

typedef struct {
    mjModel *m;
    mjData *d;
    int bad_states[3];  /* MuJoCo's counts of bad qpos, qvel, qacc warnings, as last checked */
    double max_speed;   /* a joint faster than this has diverged (0: no limit; rad/s or m/s) */
} MujocoModel;

/* Load resources/<file> (MJCF); logs the parser's message and returns false on failure. */
bool mujoco_load(const Instance *inst, const char *file, MujocoModel *mj);

/* Free the model and data (safe on a partly loaded or zeroed MujocoModel). */
void mujoco_free(MujocoModel *mj);

/* The full integration state (time, qpos, qvel, act, warmstart, applied forces, ...): restoring
 * it makes the following steps bit-identical to those after saving. */
size_t mujoco_state_size(const MujocoModel *mj);
void mujoco_save_state(const MujocoModel *mj, void *buffer);
void mujoco_load_state(MujocoModel *mj, const void *buffer);

/* Apply a world-frame wrench (force, moment about point) to a body by adding to qfrc_applied. */
void mujoco_apply_wrench(MujocoModel *mj, const double wrench[6], const double point[3], int body);

/* Pose (position, quaternion w x y z) and twist (linear, angular velocity; world frame) of a site.
 * Needs mj_kinematics (or a step) to have run on the current qpos/qvel. */
void mujoco_site_pose(const MujocoModel *mj, int site, double pose[7]);
void mujoco_site_twist(const MujocoModel *mj, int site, double twist[6]);

/* A site's Jacobian J (6 x nv, linear rows then angular, world): what mujoco_site_twist multiplies
 * with qvel. Needs mj_kinematics and mj_comPos (or a step) to have run on the current qpos. */
void mujoco_site_jacobian(const MujocoModel *mj, int site, double *J);

/* ---- A stiff coupling port, integrated implicitly ----------------------------------------------
 * The coupling spring-damper (coupling.fmu) is far stiffer than what an explicit force allows at
 * the internal steps of the human and exoskeleton: the paper's rotational stiffness against the
 * hand's inertia oscillates far faster than 1 / internal_step. A port linearizes the spring seen at a site over one
 * communication step: the wrench input F_in, sampled at the communication point, is applied as
 *   F(t) = F_in - K (dx(t) - v_p (t - t0)) - D dv(t)     (dx, dv: site motion since that point)
 * with K, D the coupling's stiffness and damping per world axis (coupling.fmu's port_stiffness and
 * port_damping) and v_p the partner's twist at the communication point t0, so the partner is
 * predicted to move on at that twist (without it the step's lag of the partner alone gives a
 * moment error k_r omega h). The change of F within each
 * internal step is integrated with implicit Euler, so F is taken at the end of the internal step:
 * its own motion through the implicit solve, the partner's predicted motion explicitly, both at
 * t + h (a partner taken at t instead lags by h in every internal step, an error of k_r v_p h that
 * made the drilling results depend on the internal step to first order).
 * The wrench at each communication point is still exactly the coupling FMU's; with K = D = 0 the
 * port is the plain explicit input. */
typedef struct {
    int site;            /* where the wrench acts */
    /* The site's Jacobian (mujoco_site_jacobian) at MuJoCo's current kinematics, kept by a model
     * that knows when they change, or NULL: each use computes it. MuJoCo's own step (mj_step2)
     * moves qpos without recomputing the kinematics, so the Jacobian stays that of the step's
     * start until the model runs the position stage again (mj_step1, mj_fwdPosition, ...). */
    const double *jacobian;
    double t0;           /* MuJoCo time at the start of the communication step */
    double pos0[3];      /* site pose and twist at the start of the communication step */
    double mat0[9];
    double twist0[6];
    double step_wrench[6]; /* the wrench at the start of the current internal step, */
    double step_twist[6];  /* and the site's twist then */
    double applied[6];     /* the integral of the wrench applied since the port began, */
    double applied_time;   /* over this time */
    bool wave; /* F_in is a transmission-line wave: the wrench at rest, D acts on the whole twist */
} MujocoPort;

/* Remember the site's pose and twist (call at the first internal step of a communication step;
 * needs positions and velocities computed). */
void mujoco_port_begin(const MujocoModel *mj, MujocoPort *port);

/* The port site's twist, as mujoco_site_twist, through the port's Jacobian. */
void mujoco_port_twist(const MujocoModel *mj, const MujocoPort *port, double twist[6]);

/* The wrench to apply in the internal step of length h starting now, with the partner predicted
 * to its pose at the step's end: F_in - K (dx - v_p (t + h - t0)) - D dv (partner_twist v_p may be
 * NULL: the partner is then held at its pose of the communication point). */
void mujoco_port_wrench(const MujocoModel *mj, MujocoPort *port, const double F_in[6],
                        const double K[6], const double D[6], const double partner_twist[6],
                        double h, double F[6]);

/* After an internal step of length h: add the wrench the port applied in it to its mean over the
 * communication step. Implicit Euler takes the port's law at the step's end,
 *   F = F_start - K h v - D (v - v_start) + dF,
 * v the site's twist after the step (through the Jacobian of the step's start while MuJoCo has not
 * recomputed the kinematics, of its end otherwise: the same to first order), K, D the law the step
 * used, dF the change a joint step's caller solved for (mujoco_port_joint_change; NULL: none). */
void mujoco_port_step_done(const MujocoModel *mj, MujocoPort *port, const double K[6],
                           const double D[6], const double dF[6], double h);

/* The mean wrench the port applied since it began, or F_in if no step has ended since. */
void mujoco_port_applied(const MujocoPort *port, const double F_in[6], double F[6]);

/* The wrench change dF of a joint step from the generalized force J^T dF its caller hands over
 * (least squares, J the site's Jacobian at the current kinematics); false if J is singular. */
bool mujoco_port_joint_change(const MujocoModel *mj, const MujocoPort *port, const double *force,
                              double dF[6]);

/* The law of a port in a joint step (joint_step.h), whose caller integrates the coupling itself:
 * no K, no D, so the port's wrench is its input. */
extern const double MUJOCO_NO_PORT_LAW[6];

/* A joint step's port (joint_step.h): the site's Jacobian J (6 x nv, linear rows then angular,
 * world) and its twist J qvel. Needs positions and velocities computed. */
void mujoco_port_motion(const MujocoModel *mj, const MujocoPort *port, double *J,
                        double twist[6]);

/* ---- Linearly implicit Euler steps -------------------------------------------------------------
 * Forces that change within a step faster than an explicit step follows (a stiff port, the human's
 * muscles and controller) are taken at the end of the step, to first order:
 *   tau(q_n+1, v_n+1) = tau_n + K h v_n+1 + C (v_n+1 - v_n),   K = d tau/dq, C = d tau/dv.
 * A model collects them as B = C + h K (nv x nv, row-major) and Kv = K v_n; the step then solves
 *   (M + h D_joint - h B) y = f_n + h Kv,   y = (v_n+1 - v_n) / h,
 * with D_joint MuJoCo's joint damping (integrated implicitly, as MuJoCo's implicitfast step does)
 * and f_n = qfrc_passive - qfrc_bias + qfrc_applied the generalized forces at the start. */

/* Add a port's law F = F_in - K dx - D dv at its site (per world axis) to B and Kv:
 * B += -J^T (D + h K) J, Kv += -J^T K J v, J the site's 6 x nv Jacobian. Needs positions and
 * velocities computed. */
void mujoco_port_terms(const MujocoModel *mj, const MujocoPort *port, const double K[6],
                       const double D[6], double h, double *B, double *Kv);

/* The step's linear system A y = b from B and Kv (above); h Kv is also added to qfrc_applied, as
 * MuJoCo's own step (mj_step2) must see it. Needs positions and velocities computed and
 * qfrc_applied set. */
void mujoco_implicit_system(MujocoModel *mj, double h, const double *B, const double *Kv, double *A,
                            double *b);

/* Complete the step with the accelerations qacc = y solved for (Euler, with
 * mujoco_use_implicit_ports() set), then mj_step1 on the new state. False (logged) if the state
 * diverged. */
bool mujoco_implicit_finish(const Instance *inst, MujocoModel *mj, const double *qacc);

/* One step of length h with a single port (K, D its law): mujoco_port_terms,
 * mujoco_implicit_system, the solve (linear.h) and mujoco_implicit_finish. Before: positions and
 * velocities computed (mj_step1) and qfrc_applied set, the port's wrench included. False (logged)
 * if the system is singular or the state diverged. */
bool mujoco_step_implicit(const Instance *inst, MujocoModel *mj, double h, const MujocoPort *port,
                          const double K[6], const double D[6]);

/* Switch the model to the integrator mujoco_implicit_finish() completes (Euler, its damping off). */
void mujoco_use_implicit_ports(MujocoModel *mj);

/* Id of a named object, logging an error that names it when it is missing (returns -1). */
int mujoco_id(const Instance *inst, const MujocoModel *mj, mjtObj type, const char *name);

/* The one divergence check of the FMUs, after each step: true if MuJoCo has reported no new bad
 * position, velocity or acceleration since the last call (it resets such a state, or keeps it with
 * mjDSBL_AUTORESET, and only counts a warning), every qpos/qvel is finite and no joint moves
 * faster than mj->max_speed. Otherwise logs why, naming the joint. */
bool mujoco_stable(const Instance *inst, MujocoModel *mj);

/* Note: mj_setConst recomputes the flags MuJoCo uses to skip frame arithmetic of sites and bodies;
 * a site rotated after it runs needs its flag cleared, or MuJoCo ignores the rotation. */

#endif
