/* The joint step: an extension of FMI 2.0 Co-Simulation that the human and the exoskeleton FMUs
 * export beside the FMI functions (models declaring `joint_step: true`), and that the master's
 * monolithic algorithm calls. Other FMI importers ignore it.
 *
 * The monolithic algorithm integrates two such FMUs as one system: each of its steps is one
 * linearly implicit Euler step of both FMUs' coordinates together, with the coupling spring
 * between their ports taken at the end of the step. Each FMU states its part of the step with its
 * coupling port's wrench input explicit (the port's stiffness and damping are left to the caller,
 * who holds both sides):
 *   A y = b       (n x n row-major, y = change of the generalized velocities over the step / h),
 *   J, twist      the port site's Jacobian (6 x n row-major, linear rows then angular, world
 *                 frame) and its twist at the start of the step.
 * The caller solves the joint system and finishes each FMU's step with its y and the generalized
 * force J^T dF of the coupling's change over the step; the FMU's step then ends with velocities
 * v + h y as far as its own constraints allow, and it returns in y the accelerations it took
 * ((v_new - v) / h), for the caller to move its partner along.
 *
 * Both calls take the FMU's communication point t (its current time) and the step h, as
 * fmi2DoStep does; exocosimJointFinish completes the step like fmi2DoStep (time t + h, outputs
 * updated). This header uses only the FMI 2.0 types. */
#ifndef EXOCOSIM_JOINT_STEP_H
#define EXOCOSIM_JOINT_STEP_H

#include "fmi2FunctionTypes.h"

#define EXOCOSIM_JOINT_PORT 6 /* rows of a port's Jacobian and twist */

/* n, the number of coordinates of the FMU's step (0 for a NULL component). */
typedef int exocosimJointSizeTYPE(fmi2Component c);

/* The first half of the step from t over h: A (n x n), b (n), J (6 x n), twist (6). */
typedef fmi2Status exocosimJointSystemTYPE(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Real A[],
                                           fmi2Real b[], fmi2Real J[], fmi2Real twist[]);

/* The second half: y (n) the solution, replaced by the accelerations taken; force (n) J^T dF. */
typedef fmi2Status exocosimJointFinishTYPE(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Real y[],
                                           const fmi2Real force[]);

#endif
