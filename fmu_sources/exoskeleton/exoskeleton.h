/* The exoskeleton FMU's private data, shared by its model files:
 *   exoskeleton.c  the FMU model functions: parameters -> MuJoCo model, stepping eq. 1, outputs
 *   control.c      the motor torques of eq. 2 and the elastic joint limits (h'_E)
 *   ik.c           the inverse kinematics that places the handle at initialization
 */
#ifndef EXOCOSIM_EXOSKELETON_H
#define EXOCOSIM_EXOSKELETON_H

#include "mujoco_model.h"

#define EXO_DOF Q_E_SIZE /* joints (variables.h, from model.yaml) */

typedef struct {
    MujocoModel mj;
    int handle_site;   /* E_c */
    MujocoPort handle; /* the coupling acts at E_c, integrated implicitly */
    int tool_site;     /* E_e */
    int tool_body;     /* the tool frame, carrying the payload */
    int root_body;     /* link1: the subtree of every moving body */
    int spring;        /* the gravity spring tendon */
    bool configured;   /* the parameters have been applied to mj.m */
} Exoskeleton;

/* Motor torques tau_m of the current state (eq. 2 or the input tau_ext, always through S). */
void motor_torques(const Instance *inst, const Exoskeleton *x, double tau_m[EXO_DOF]);

/* Joint torque of the gravity spring with stiffness k (tau_s on the left of eq. 1). */
void spring_torque(const Exoskeleton *x, double k, double tau_s[EXO_DOF]);

/* Elastic joint limits (part of h'_E): the torque on the right of eq. 1 (pushing back into the
 * range) added to tau, and the potential energy stored beyond the limits as the return value. */
double joint_limit_torque(const Instance *inst, const Exoskeleton *x, double tau[EXO_DOF]);

/* Result of the initial inverse kinematics. */
typedef struct {
    double position_error;     /* m */
    double orientation_error;  /* rad */
} IkResult;

/* Joint angles q (within the joint ranges) that put site at pose (position, unit quaternion):
 * position first, orientation weighted by orientation_weight in the remaining freedom, seeded at
 * and regularized towards q_ref. Leaves mj.d at the solution (kinematics computed). */
IkResult ik_solve(Exoskeleton *x, int site, const double pose[7], double orientation_weight,
                  const double q_ref[EXO_DOF], double q[EXO_DOF]);

#endif
