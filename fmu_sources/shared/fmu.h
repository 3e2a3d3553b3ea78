/* The shared FMI 2.0 Co-Simulation layer: what a model file sees.
 *
 * Every FMU in fmu_sources/ is a folder with
 *   model.yaml  the FMU's variables, declared once (master/fmu/declaration.py turns it into
 *               modelDescription.xml and the generated header "variables.h"),
 *   NAME.c      the model: the functions declared at the end of this header,
 *   resources/  optional files the model reads at run time (found with resource_path()).
 * The layer (fmi2_functions.c) implements the whole FMI 2.0 CS API once: life cycle and state
 * checks, get/set with causality/variability and range checks, doStep with a fixed internal step,
 * FMU state get/set/serialization and logging.
 */
#ifndef EXOCOSIM_FMU_H
#define EXOCOSIM_FMU_H

#include <stddef.h>
#include <stdbool.h>
#include "fmi2Functions.h"
#include "joint_step.h"
#include "variables.h" /* generated: ModelVariables, variable table, start values */

typedef enum {
    STATE_INSTANTIATED,
    STATE_INITIALIZATION,
    STATE_STEP_COMPLETE,
    STATE_TERMINATED,
    STATE_ERROR
} InstanceState;

/* Outputs a model computes only when one of them is read: costly ones that neither the step nor
 * any other output needs, which an importer reads less often than it steps (e.g. only those it
 * records). They are the bytes [begin, end) of ModelVariables of each range (unused ranges empty);
 * model_outputs leaves them, and the layer calls compute once before the first read of one of them
 * after each model_outputs (and before it saves an FMU state), with the state model_outputs saw.
 * compute NULL: none deferred. */
#define DEFERRED_RANGES 2
struct Instance;
typedef struct {
    struct {
        size_t begin, end;
    } ranges[DEFERRED_RANGES];
    fmi2Status (*compute)(struct Instance *inst);
    bool stale; /* model_outputs ran since compute did */
    bool checked; /* the finite check after a step has seen their values, unchanged since */
} DeferredOutputs;

typedef struct Instance {
    ModelVariables v;        /* every declared variable, by name: inst->v.k_t[0] */
    double time;             /* time reached so far (advanced by each internal step) */
    bool step_begins;        /* model_step is taking the first internal step of a doStep */
    InstanceState state;
    bool outputs_stale;      /* an input or parameter changed since outputs were computed */
    char *name;
    char *resource_dir;      /* file system path of the FMU's resources/ folder, no trailing '/' */
    const fmi2CallbackFunctions *callbacks;
    bool logging_on;
    void *model;             /* the model's private data (MuJoCo model/data, caches) */
    DeferredOutputs deferred; /* set by model_instantiate, if the model defers outputs */
} Instance;

/* Logging through the importer's logger callback (categories as in modelDescription.xml). */
void log_error(const Instance *inst, const char *format, ...);
void log_warning(const Instance *inst, const char *format, ...);
void log_info(const Instance *inst, const char *format, ...);

/* Absolute path of a file in resources/ written into buffer (returns false if it does not fit). */
bool resource_path(const Instance *inst, const char *file, char *buffer, size_t size);

/* ---- Supplied by each model ------------------------------------------------------------------
 * Every function returning fmi2Status logs its reason before returning fmi2Error/fmi2Discard. */

/* After fmi2Instantiate: start values are set, resources are known. Allocate inst->model. */
fmi2Status model_instantiate(Instance *inst);

/* fmi2FreeInstance: release inst->model (may be called on a partly instantiated model). */
void model_free(Instance *inst);

/* fmi2ExitInitializationMode: parameters and initial inputs are final; set up the state. */
fmi2Status model_initialize(Instance *inst);

/* Advance the state from inst->time by h (one internal step: h <= internal_step, or the whole
 * communication step where the model declares no `internal_step` parameter). */
fmi2Status model_step(Instance *inst, double h);

/* Compute every output from the current state, inputs and parameters. */
fmi2Status model_outputs(Instance *inst);

/* The model's private state that is not in inst->v (e.g. MuJoCo's qpos/qvel/warmstart), for
 * fmi2GetFMUstate and serialization. Size in bytes; may be 0 (then save/load are not called). */
size_t model_state_size(const Instance *inst);
void model_save_state(const Instance *inst, void *buffer);
void model_load_state(Instance *inst, const void *buffer);

/* A model whose whole state is in inst->v says so once, instead of defining the three above. */
#define EXOCOSIM_NO_PRIVATE_STATE                                                                  \
    size_t model_state_size(const Instance *inst) { return 0; }                                    \
    void model_save_state(const Instance *inst, void *buffer) {}                                   \
    void model_load_state(Instance *inst, const void *buffer) {}

/* An algebraic model (outputs from inputs and parameters alone: a spring law, a controller without
 * memory) defines only model_outputs and says EXOCOSIM_ALGEBRAIC_MODEL once. */
#define EXOCOSIM_ALGEBRAIC_MODEL                                                                   \
    fmi2Status model_instantiate(Instance *inst) { return fmi2OK; }                                \
    void model_free(Instance *inst) {}                                                             \
    fmi2Status model_initialize(Instance *inst) { return fmi2OK; }                                 \
    fmi2Status model_step(Instance *inst, double h) { return fmi2OK; }                             \
    EXOCOSIM_NO_PRIVATE_STATE

/* ---- Joint steps (models declaring `joint_step: true`) -----------------------------------------
 * The model's part of the joint step of joint_step.h, which the layer exports as exocosimJointSize,
 * exocosimJointSystem and exocosimJointFinish (with the same contract; the layer checks t and h,
 * sets the time and completes the step). */
int model_joint_size(const Instance *inst);
fmi2Status model_joint_system(Instance *inst, double h, double *A, double *b, double *J,
                              double twist[EXOCOSIM_JOINT_PORT]);
fmi2Status model_joint_finish(Instance *inst, double h, double *y, const double *force);

#endif
