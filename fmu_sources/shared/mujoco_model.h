/* MuJoCo inside an FMU: load the model file from the FMU's resources, keep the state for
 * fmi2GetFMUstate. Used by the FMUs that declare `mujoco: true` in their model.yaml. */
#ifndef EXOCOSIM_MUJOCO_MODEL_H
#define EXOCOSIM_MUJOCO_MODEL_H

#include <mujoco/mujoco.h>

#include "fmu.h"

typedef struct {
    mjModel *m;
    mjData *d;
    int bad_state_warnings; /* MuJoCo's count of reset diverged states, as last checked */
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

/* Id of a named object, logging an error that names it when it is missing (returns -1). */
int mujoco_id(const Instance *inst, const MujocoModel *mj, mjtObj type, const char *name);

/* True if the simulation has not diverged since the last call: every qpos/qvel is finite and MuJoCo
 * has not reset a bad state (it does so silently, only counting a warning). Otherwise logs why. */
bool mujoco_finite(const Instance *inst, MujocoModel *mj);

/* Note: mj_setConst recomputes the flags MuJoCo uses to skip frame arithmetic of sites and bodies;
 * a site rotated after it runs needs its flag cleared, or MuJoCo ignores the rotation. */

#endif
