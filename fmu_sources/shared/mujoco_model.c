/* MuJoCo inside an FMU (see mujoco_model.h). */
#include <math.h>
#include <string.h>

#include "mujoco_model.h"

#define STATE_SIGNATURE mjSTATE_INTEGRATION

bool mujoco_load(const Instance *inst, const char *file, MujocoModel *mj) {
    char path[4096], error[1000] = "";
    mj->m = NULL;
    mj->d = NULL;
    mj->bad_state_warnings = 0;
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

int mujoco_id(const Instance *inst, const MujocoModel *mj, mjtObj type, const char *name) {
    int id = mj_name2id(mj->m, type, name);
    if (id < 0) log_error(inst, "the model has no %s named '%s'", mju_type2Str(type), name);
    return id;
}

static int bad_state_warnings(const mjData *d) {
    return d->warning[mjWARN_BADQPOS].number + d->warning[mjWARN_BADQVEL].number +
           d->warning[mjWARN_BADQACC].number;
}

bool mujoco_finite(const Instance *inst, MujocoModel *mj) {
    int warnings = bad_state_warnings(mj->d);
    if (warnings != mj->bad_state_warnings) {
        mj->bad_state_warnings = warnings;
        log_error(inst, "the simulation diverged at t = %g s (MuJoCo found a non-finite or huge "
                  "state and reset it; check the parameters and the input wrenches)", inst->time);
        return false;
    }
    for (int i = 0; i < mj->m->nq; i++)
        if (!isfinite(mj->d->qpos[i])) {
            log_error(inst, "the simulation diverged at t = %g s: qpos[%d] = %g", mj->d->time, i,
                      mj->d->qpos[i]);
            return false;
        }
    for (int i = 0; i < mj->m->nv; i++)
        if (!isfinite(mj->d->qvel[i])) {
            log_error(inst, "the simulation diverged at t = %g s: qvel[%d] = %g", mj->d->time, i,
                      mj->d->qvel[i]);
            return false;
        }
    return true;
}
