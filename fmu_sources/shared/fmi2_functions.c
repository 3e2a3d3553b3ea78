/* The FMI 2.0 Co-Simulation API, implemented once for every FMU of the project.
 *
 * The model supplies its variables (generated variables.h) and the model_* functions of fmu.h; this
 * file does the rest: life cycle and the states in which each call is allowed, get/set by value
 * reference with causality, variability, bound and finiteness checks, doStep with a fixed internal
 * step, FMU state copies and their serialization, and logging through the importer's callback.
 * For models declaring `joint_step: true` it also exports the joint step of joint_step.h.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmu.h"

/* ---- logging ------------------------------------------------------------------------------- */

static void log_message(const Instance *inst, fmi2Status status, const char *category,
                        const char *format, va_list args) {
    if (!inst || !inst->callbacks || !inst->callbacks->logger) return;
    if (status == fmi2OK && !inst->logging_on) return;
    char message[1024];
    vsnprintf(message, sizeof message, format, args);
    /* The logger treats '#' as the start of a value reference escape: pass the text as an argument. */
    inst->callbacks->logger(inst->callbacks->componentEnvironment, inst->name, status, category,
                            "%s", message);
}

#define DEFINE_LOG(function, status, category)                                                   \
    void function(const Instance *inst, const char *format, ...) {                                \
        va_list args;                                                                              \
        va_start(args, format);                                                                    \
        log_message(inst, status, category, format, args);                                         \
        va_end(args);                                                                              \
    }
DEFINE_LOG(log_error, fmi2Error, "logStatusError")
DEFINE_LOG(log_warning, fmi2Warning, "logStatusWarning")
DEFINE_LOG(log_info, fmi2OK, "logEvents")

bool resource_path(const Instance *inst, const char *file, char *buffer, size_t size) {
    int n = snprintf(buffer, size, "%s/%s", inst->resource_dir ? inst->resource_dir : ".", file);
    return n >= 0 && (size_t)n < size;
}

/* ---- life cycle ---------------------------------------------------------------------------- */

/* fmuResourceLocation is a file URI ("file:///path" or "file:/path"); keep the path, decoded. */
static char *resource_dir_from_uri(const char *uri) {
    if (!uri) return NULL;
    const char *path = uri;
    if (strncmp(path, "file://", 7) == 0) {
        path += 7;
        if (strncmp(path, "localhost/", 10) == 0) path += 9;
    } else if (strncmp(path, "file:", 5) == 0) {
        path += 5;
    }
    char *dir = malloc(strlen(path) + 1);
    if (!dir) return NULL;
    char *out = dir;
    for (const char *p = path; *p; p++) {
        unsigned int code;
        if (p[0] == '%' && p[1] && p[2] && sscanf(p + 1, "%2x", &code) == 1) {
            *out++ = (char)code;
            p += 2;
        } else {
            *out++ = *p;
        }
    }
    while (out > dir + 1 && out[-1] == '/') out--;
    *out = '\0';
    return dir;
}

static char *duplicate(const char *text) {
    char *copy = malloc(strlen(text) + 1);
    if (copy) strcpy(copy, text);
    return copy;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    if (!functions || !functions->logger) return NULL;
    Instance probe = {.name = (char *)(instanceName ? instanceName : "?"), .callbacks = functions};
    if (fmuType != fmi2CoSimulation) {
        log_error(&probe, "%s supports Co-Simulation only", MODEL_IDENTIFIER_STRING);
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        log_error(&probe, "GUID %s does not match this FMU (%s)", fmuGUID ? fmuGUID : "(null)",
                  MODEL_GUID);
        return NULL;
    }
    Instance *inst = calloc(1, sizeof *inst);
    if (!inst) return NULL;
    inst->name = duplicate(probe.name);
    inst->resource_dir = resource_dir_from_uri(fmuResourceLocation);
    inst->callbacks = functions;
    inst->logging_on = loggingOn;
    inst->state = STATE_INSTANTIATED;
    inst->outputs_stale = true;
    set_start_values(&inst->v);
    if (!inst->name || model_instantiate(inst) != fmi2OK) {
        model_free(inst);
        free(inst->resource_dir);
        free(inst->name);
        free(inst);
        return NULL;
    }
    return inst;
}

void fmi2FreeInstance(fmi2Component c) {
    Instance *inst = c;
    if (!inst) return;
    model_free(inst);
    free(inst->resource_dir);
    free(inst->name);
    free(inst);
}

/* Every call checks that it is allowed in the instance's current state. */
#define MASK(s) (1u << (s))
#define ANY_STATE (MASK(STATE_INSTANTIATED) | MASK(STATE_INITIALIZATION) |                       \
                   MASK(STATE_STEP_COMPLETE) | MASK(STATE_TERMINATED) | MASK(STATE_ERROR))

static bool allowed(Instance *inst, const char *call, unsigned int states) {
    if (!inst) return false;
    if (states & MASK(inst->state)) return true;
    static const char *names[] = {"instantiated", "initialization mode", "step complete",
                                  "terminated", "error"};
    log_error(inst, "%s is not allowed when the FMU is %s", call, names[inst->state]);
    if (inst->state != STATE_ERROR) inst->state = STATE_ERROR;
    return false;
}

/* A failed model call puts the instance into the error state, where only get, free, reset and
 * FMU-state restore are allowed: the importer may roll back to a saved state. */
static fmi2Status checked(Instance *inst, fmi2Status status) {
    if (status == fmi2Error || status == fmi2Fatal) inst->state = STATE_ERROR;
    return status;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Instance *inst = c;
    if (!allowed(inst, "fmi2SetDebugLogging", ANY_STATE)) return fmi2Error;
    inst->logging_on = loggingOn;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined,
                               fmi2Real stopTime) {
    Instance *inst = c;
    if (!allowed(inst, "fmi2SetupExperiment", MASK(STATE_INSTANTIATED))) return fmi2Error;
    inst->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Instance *inst = c;
    if (!allowed(inst, "fmi2EnterInitializationMode", MASK(STATE_INSTANTIATED))) return fmi2Error;
    inst->state = STATE_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *inst = c;
    if (!allowed(inst, "fmi2ExitInitializationMode", MASK(STATE_INITIALIZATION))) return fmi2Error;
    fmi2Status status = checked(inst, model_initialize(inst));
    if (status > fmi2Warning) return status;
    inst->outputs_stale = true;
    inst->state = STATE_STEP_COMPLETE;
    return status;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Instance *inst = c;
    /* FMI 2.0 (4.2.4, the co-simulation state machine): after Error only free or reset. */
    if (!allowed(inst, "fmi2Terminate", MASK(STATE_STEP_COMPLETE))) return fmi2Error;
    inst->state = STATE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    Instance *inst = c;
    if (!allowed(inst, "fmi2Reset", ANY_STATE)) return fmi2Error;
    model_free(inst);
    inst->model = NULL;
    set_start_values(&inst->v);
    inst->time = 0;
    inst->outputs_stale = true;
    inst->deferred = (DeferredOutputs){0};
    inst->state = STATE_INSTANTIATED;
    return checked(inst, model_instantiate(inst));
}

/* ---- get and set --------------------------------------------------------------------------- */

static void *element(Instance *inst, const VariableInfo *info) {
    return (char *)&inst->v + info->offset;
}

/* The variable of a value reference, if it exists and has the requested type. */
static const VariableInfo *lookup(Instance *inst, fmi2ValueReference vr, VariableType type,
                                  const char *call) {
    if (vr < 1 || vr > VARIABLE_COUNT) {
        log_error(inst, "%s: unknown value reference %u", call, vr);
        return NULL;
    }
    const VariableInfo *info = &VARIABLES[vr - 1];
    if (info->type != type) {
        log_error(inst, "%s: %s (value reference %u) has another type", call, info->name, vr);
        return NULL;
    }
    return info;
}

static fmi2Status update_outputs(Instance *inst) {
    if (!inst->outputs_stale || inst->state == STATE_INSTANTIATED) return fmi2OK;
    fmi2Status status = checked(inst, model_outputs(inst));
    if (status <= fmi2Warning) {
        inst->outputs_stale = false;
        inst->deferred.stale = inst->deferred.compute != NULL;
    }
    return status;
}

/* The deferred outputs (fmu.h) brought up to date, if they are not. */
static fmi2Status update_deferred(Instance *inst) {
    if (!inst->deferred.stale) return fmi2OK;
    inst->deferred.stale = false;
    inst->deferred.checked = false;
    return checked(inst, inst->deferred.compute(inst));
}

static bool deferred(const Instance *inst, const VariableInfo *info) {
    for (int r = 0; r < DEFERRED_RANGES; r++)
        if (info->offset >= inst->deferred.ranges[r].begin &&
            info->offset < inst->deferred.ranges[r].end)
            return true;
    return false;
}

#define GET_STATES (MASK(STATE_INSTANTIATED) | MASK(STATE_INITIALIZATION) |                       \
                    MASK(STATE_STEP_COMPLETE) | MASK(STATE_TERMINATED) | MASK(STATE_ERROR))

/* Outputs are brought up to date before they are read (they may depend on the inputs just set). */
static fmi2Status begin_get(Instance *inst, const char *call) {
    if (!allowed(inst, call, GET_STATES)) return fmi2Error;
    if (inst->state == STATE_ERROR || inst->state == STATE_TERMINATED) return fmi2OK;
    return update_outputs(inst);
}

/* Every getter: outputs up to date, each value reference checked for existence and type. */
#define GET_BODY(call, TYPE, read)                                                                 \
    Instance *inst = c;                                                                            \
    fmi2Status status = begin_get(inst, call);                                                     \
    if (status > fmi2Warning) return status;                                                       \
    for (size_t i = 0; i < nvr; i++) {                                                             \
        const VariableInfo *info = lookup(inst, vr[i], TYPE, call);                                \
        if (!info) return fmi2Error;                                                               \
        if (inst->deferred.stale && deferred(inst, info)) {                                        \
            fmi2Status s = update_deferred(inst);                                                  \
            if (s > status) status = s;                                                            \
            if (status > fmi2Warning) return status;                                               \
        }                                                                                          \
        value[i] = read(element(inst, info));                                                      \
    }                                                                                              \
    return status;

#define READ_REAL(p) (*(double *)(p))
#define READ_INT(p) (*(int *)(p))
#define READ_BOOL(p) (*(int *)(p) ? fmi2True : fmi2False)
#define READ_STRING(p) ((const char *)(p))

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[]) {
    GET_BODY("fmi2GetReal", TYPE_REAL, READ_REAL)
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[]) {
    GET_BODY("fmi2GetInteger", TYPE_INTEGER, READ_INT)
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[]) {
    GET_BODY("fmi2GetBoolean", TYPE_BOOLEAN, READ_BOOL)
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    GET_BODY("fmi2GetString", TYPE_STRING, READ_STRING)
}

/* FMI 2.0's rules for which variables may be set in which state. */
static bool settable(Instance *inst, const VariableInfo *info, const char *call) {
    bool ok;
    switch (info->causality) {
    case CAUSALITY_INPUT:
        ok = inst->state != STATE_TERMINATED;
        break;
    case CAUSALITY_PARAMETER:
        ok = inst->state == STATE_INSTANTIATED || inst->state == STATE_INITIALIZATION ||
             (inst->state == STATE_STEP_COMPLETE && info->variability == VARIABILITY_TUNABLE);
        break;
    case CAUSALITY_LOCAL:
        ok = inst->state == STATE_INSTANTIATED || inst->state == STATE_INITIALIZATION;
        break;
    default:
        ok = false;
    }
    if (!ok) log_error(inst, "%s: %s cannot be set now (it is a %s)", call, info->name,
                       info->causality == CAUSALITY_OUTPUT ? "output"
                       : info->causality == CAUSALITY_CALCULATED_PARAMETER ? "calculated parameter"
                       : info->variability == VARIABILITY_FIXED ? "fixed parameter"
                                                                : "variable of another state");
    return ok;
}

static bool within_bounds(Instance *inst, const VariableInfo *info, double x, const char *call) {
    if (!isfinite(x)) {
        log_error(inst, "%s: %s = %g is not a finite number", call, info->name, x);
        return false;
    }
    if (x < info->min || x > info->max) {
        log_error(inst, "%s: %s = %g is outside [%g, %g]", call, info->name, x, info->min,
                  info->max);
        return false;
    }
    return true;
}

#define SET_STATES (MASK(STATE_INSTANTIATED) | MASK(STATE_INITIALIZATION) |                       \
                    MASK(STATE_STEP_COMPLETE))

/* A rejected value leaves the instance usable: the importer learns of its mistake and may go on. */
#define SET_BODY(call, TYPE, ctype, convert)                                                       \
    Instance *inst = c;                                                                            \
    if (!allowed(inst, call, SET_STATES)) return fmi2Error;                                        \
    for (size_t i = 0; i < nvr; i++) {                                                             \
        const VariableInfo *info = lookup(inst, vr[i], TYPE, call);                                \
        if (!info || !settable(inst, info, call)) return fmi2Error;                                \
        if (!within_bounds(inst, info, (double)value[i], call)) return fmi2Error;                  \
    }                                                                                              \
    for (size_t i = 0; i < nvr; i++)                                                               \
        *(ctype *)element(inst, &VARIABLES[vr[i] - 1]) = convert(value[i]);                        \
    inst->outputs_stale = true;                                                                    \
    return fmi2OK;

#define AS_IS(x) (x)
#define AS_BOOL(x) ((x) ? 1 : 0)

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    SET_BODY("fmi2SetReal", TYPE_REAL, double, AS_IS)
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    SET_BODY("fmi2SetInteger", TYPE_INTEGER, int, AS_IS)
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    SET_BODY("fmi2SetBoolean", TYPE_BOOLEAN, int, AS_BOOL)
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    Instance *inst = c;
    if (!allowed(inst, "fmi2SetString", SET_STATES)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {
        const VariableInfo *info = lookup(inst, vr[i], TYPE_STRING, "fmi2SetString");
        if (!info || !settable(inst, info, "fmi2SetString")) return fmi2Error;
        if (!value[i] || strlen(value[i]) >= STRING_CAPACITY) {
            log_error(inst, "fmi2SetString: %s must be a string of fewer than %d bytes",
                      info->name, STRING_CAPACITY);
            return fmi2Error;
        }
    }
    for (size_t i = 0; i < nvr; i++) strcpy((char *)element(inst, &VARIABLES[vr[i] - 1]), value[i]);
    inst->outputs_stale = true;
    return fmi2OK;
}

/* ---- stepping ------------------------------------------------------------------------------ */

/* A non-finite output means the model diverged: report the first such variable by name. */
static fmi2Status check_finite_outputs(Instance *inst) {
    /* x * 0 is 0 for every finite x and NaN otherwise: one cheap pass over the outputs (run after
     * every step) tells whether any is not finite; only then are they searched by name. Deferred
     * outputs that no read computed since the last pass hold the values it found finite. */
    double probe = 0;
    bool skip_deferred = inst->deferred.checked;
    for (int r = 0; r < REAL_OUTPUT_RANGES; r++) {
        const VariableInfo *info = &VARIABLES[REAL_OUTPUTS[r].first];
        if (skip_deferred && deferred(inst, info)) continue;
        const double *x = element(inst, info);
        for (int i = 0; i < REAL_OUTPUTS[r].count; i++) probe += x[i] * 0.0;
    }
    inst->deferred.checked = true;
    if (probe == 0) return fmi2OK;
    for (int k = 0; k < VARIABLE_COUNT; k++) {
        const VariableInfo *info = &VARIABLES[k];
        if (info->type != TYPE_REAL || info->causality != CAUSALITY_OUTPUT) continue;
        double x = *(double *)element(inst, info);
        if (!isfinite(x)) {
            log_error(inst, "the simulation diverged at t = %g s: %s = %g", inst->time,
                      info->name, x);
            inst->state = STATE_ERROR;
            return fmi2Error;
        }
    }
    return fmi2OK;
}

static double internal_step(const Instance *inst) {
#if HAS_INTERNAL_STEP
    return inst->v.internal_step;
#else
    (void)inst;
    return 0.0;
#endif
}

/* A step of the importer from its communication point t over h: allowed now, h positive, t the
 * FMU's own time (to rounding). */
static bool step_allowed(Instance *inst, const char *call, double t, double h) {
    if (!allowed(inst, call, MASK(STATE_STEP_COMPLETE))) return false;
    if (!(h > 0) || !isfinite(h)) {
        log_error(inst, "%s: the communication step must be positive, got %g", call, h);
        return false;
    }
    if (fabs(t - inst->time) > 1e-9 * (1 + fabs(inst->time))) {
        log_error(inst, "%s: communication point %.17g is not the FMU's time %.17g", call, t,
                  inst->time);
        return false;
    }
    return true;
}

/* The end of a step at time `end`: outputs recomputed and checked. */
static fmi2Status step_done(Instance *inst, double end, fmi2Status status) {
    inst->time = end;
    inst->outputs_stale = true;
    fmi2Status s = update_outputs(inst);
    if (s > status) status = s;
    if (status > fmi2Warning) return status;
    return check_finite_outputs(inst) > status ? fmi2Error : status;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *inst = c;
    if (!step_allowed(inst, "fmi2DoStep", currentCommunicationPoint, communicationStepSize))
        return fmi2Error;
    const double h_max = internal_step(inst);
    fmi2Status status = fmi2OK;
    /* Fixed internal steps; the last one is shortened to land exactly on the communication point. */
    long n = h_max > 0 ? (long)ceil(communicationStepSize / h_max - 1e-9) : 1;
    if (n < 1) n = 1;
    double h = communicationStepSize / (double)n;
    /* The importer's communication point is the time (they agree to rounding, checked above). */
    inst->time = currentCommunicationPoint;
    for (long k = 0; k < n; k++) {
        inst->step_begins = k == 0;
        fmi2Status s = checked(inst, model_step(inst, h));
        if (s > status) status = s;
        if (status > fmi2Warning) return status;
        inst->time = currentCommunicationPoint + (double)(k + 1) * h;
    }
    return step_done(inst, currentCommunicationPoint + communicationStepSize, status);
}

#if HAS_JOINT_STEP
/* The joint step of joint_step.h: one internal step of length h from t, in two calls. */
#define JOINT_EXPORT __attribute__((visibility("default")))

JOINT_EXPORT exocosimJointSizeTYPE exocosimJointSize;
JOINT_EXPORT exocosimJointSystemTYPE exocosimJointSystem;
JOINT_EXPORT exocosimJointFinishTYPE exocosimJointFinish;

JOINT_EXPORT int exocosimJointSize(fmi2Component c) {
    return c ? model_joint_size(c) : 0;
}

JOINT_EXPORT fmi2Status exocosimJointSystem(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Real A[],
                                            fmi2Real b[], fmi2Real J[], fmi2Real twist[]) {
    Instance *inst = c;
    if (!step_allowed(inst, "exocosimJointSystem", t, h)) return fmi2Error;
    inst->time = t;
    inst->step_begins = true;
    return checked(inst, model_joint_system(inst, h, A, b, J, twist));
}

JOINT_EXPORT fmi2Status exocosimJointFinish(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Real y[],
                                            const fmi2Real force[]) {
    Instance *inst = c;
    if (!step_allowed(inst, "exocosimJointFinish", t, h)) return fmi2Error;
    fmi2Status status = checked(inst, model_joint_finish(inst, h, y, force));
    if (status > fmi2Warning) return status;
    return step_done(inst, t + h, status);
}
#endif

fmi2Status fmi2CancelStep(fmi2Component c) {
    Instance *inst = c;
    if (inst) log_error(inst, "fmi2CancelStep: doStep is synchronous, there is nothing to cancel");
    return fmi2Error;
}

static fmi2Status status_not_available(fmi2Component c, const char *what) {
    Instance *inst = c;
    if (inst) log_error(inst, "%s: no asynchronous step is pending", what);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    return status_not_available(c, "fmi2GetStatus");
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    Instance *inst = c;
    if (inst && s == fmi2LastSuccessfulTime) {
        *value = inst->time;
        return fmi2OK;
    }
    return status_not_available(c, "fmi2GetRealStatus");
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    return status_not_available(c, "fmi2GetIntegerStatus");
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    return status_not_available(c, "fmi2GetBooleanStatus");
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    return status_not_available(c, "fmi2GetStringStatus");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[]) {
    Instance *inst = c;
    if (inst) log_error(inst, "fmi2SetRealInputDerivatives: not supported");
    return fmi2Error;
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[], fmi2Real value[]) {
    Instance *inst = c;
    if (inst) log_error(inst, "fmi2GetRealOutputDerivatives: not supported");
    return fmi2Error;
}

/* ---- FMU state ----------------------------------------------------------------------------- */

/* A saved state: everything that decides the future of the instance, headed by the FMU's
 * identity, so that a state of another FMU (or not a state at all) is refused, not used. */
typedef struct {
    char magic[8];                  /* STATE_MAGIC */
    char guid[sizeof MODEL_GUID];   /* this FMU's GUID */
    ModelVariables v;
    double time;
    InstanceState state;
    unsigned char outputs_stale;    /* 0 or 1 */
    size_t model_size;
    unsigned char model[]; /* model_save_state(): doubles only, all finite */
} SavedState;

static const char STATE_MAGIC[8] = "EXOCOSM";

static SavedState *new_saved_state(const Instance *inst) {
    size_t model_size = model_state_size(inst);
    SavedState *saved = calloc(1, sizeof *saved + model_size);
    if (!saved) return NULL;
    memcpy(saved->magic, STATE_MAGIC, sizeof STATE_MAGIC);
    memcpy(saved->guid, MODEL_GUID, sizeof MODEL_GUID);
    saved->model_size = model_size;
    return saved;
}

/* Whether a state pointer given back to this instance is one of this FMU's states. */
static bool own_state(const Instance *inst, const SavedState *saved) {
    return saved && memcmp(saved->magic, STATE_MAGIC, sizeof STATE_MAGIC) == 0 &&
           memcmp(saved->guid, MODEL_GUID, sizeof MODEL_GUID) == 0 &&
           saved->model_size == model_state_size(inst);
}

static void save(const Instance *inst, SavedState *saved) {
    saved->v = inst->v;
    saved->time = inst->time;
    saved->state = inst->state;
    saved->outputs_stale = inst->outputs_stale;
    if (saved->model_size) model_save_state(inst, saved->model);
}

#define STATE_CALLS (MASK(STATE_INITIALIZATION) | MASK(STATE_STEP_COMPLETE) |                     \
                     MASK(STATE_TERMINATED) | MASK(STATE_ERROR) | MASK(STATE_INSTANTIATED))

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    Instance *inst = c;
    if (!allowed(inst, "fmi2GetFMUstate", STATE_CALLS)) return fmi2Error;
    /* A restored state then holds its deferred outputs. */
    fmi2Status status = inst->outputs_stale ? fmi2OK : update_deferred(inst);
    if (status > fmi2Warning) return status;
    SavedState *saved = *FMUstate;
    if (!own_state(inst, saved)) {
        /* A state of this FMU is reused; anything else is the importer's, not ours to free. */
        saved = new_saved_state(inst);
        if (!saved) {
            log_error(inst, "fmi2GetFMUstate: out of memory");
            return fmi2Error;
        }
    }
    save(inst, saved);
    *FMUstate = saved;
    return status;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    Instance *inst = c;
    if (!allowed(inst, "fmi2SetFMUstate", STATE_CALLS)) return fmi2Error;
    const SavedState *saved = FMUstate;
    if (!own_state(inst, saved)) {
        log_error(inst, "fmi2SetFMUstate: not a state of this FMU (GUID %s)", MODEL_GUID);
        return fmi2Error;
    }
    inst->v = saved->v;
    inst->time = saved->time;
    inst->state = saved->state;
    inst->outputs_stale = saved->outputs_stale;
    inst->deferred.stale = false; /* computed before the state was saved (or outputs stale) */
    inst->deferred.checked = false;
    if (saved->model_size) model_load_state(inst, saved->model);
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    if (FMUstate) {
        free(*FMUstate);
        *FMUstate = NULL;
    }
    return fmi2OK;
}

/* Serialized: the SavedState's bytes (identity first). */
static size_t serialized_size(const SavedState *saved) {
    return sizeof *saved + saved->model_size;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    Instance *inst = c;
    if (!allowed(inst, "fmi2SerializedFMUstateSize", STATE_CALLS)) return fmi2Error;
    if (!own_state(inst, FMUstate)) {
        log_error(inst, "fmi2SerializedFMUstateSize: not a state of this FMU");
        return fmi2Error;
    }
    *size = serialized_size(FMUstate);
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[],
                                 size_t size) {
    Instance *inst = c;
    if (!allowed(inst, "fmi2SerializeFMUstate", STATE_CALLS)) return fmi2Error;
    const SavedState *saved = FMUstate;
    if (!own_state(inst, saved)) {
        log_error(inst, "fmi2SerializeFMUstate: not a state of this FMU");
        return fmi2Error;
    }
    if (!serializedState || size < serialized_size(saved)) {
        log_error(inst, "fmi2SerializeFMUstate: buffer of %zu bytes is too small", size);
        return fmi2Error;
    }
    memcpy(serializedState, saved, serialized_size(saved));
    return fmi2OK;
}

/* The first field of a deserialized state that a state of this FMU cannot hold, or NULL. */
static const char *invalid_field(const SavedState *saved) {
    if (saved->state < STATE_INSTANTIATED || saved->state > STATE_ERROR) return "instance state";
    if (saved->outputs_stale > 1) return "outputs_stale";
    if (!isfinite(saved->time)) return "time";
    for (int i = 0; i < VARIABLE_COUNT; i++) {
        const VariableInfo *info = &VARIABLES[i];
        const char *field = (const char *)&saved->v + info->offset;
        double value;
        if (info->type == TYPE_STRING) {
            if (!memchr(field, '\0', STRING_CAPACITY)) return info->name;
            continue;
        }
        if (info->type == TYPE_REAL) {
            memcpy(&value, field, sizeof value);
        } else {
            int integer;
            memcpy(&integer, field, sizeof integer);
            value = integer;
            if (info->type == TYPE_BOOLEAN && integer != 0 && integer != 1) return info->name;
        }
        /* Within the declared bounds (which also excludes NaN and, for the default +-DBL_MAX,
         * infinities). */
        if (!(value >= info->min && value <= info->max)) return info->name;
    }
    const double *model = (const double *)saved->model;
    for (size_t i = 0; i < saved->model_size / sizeof(double); i++)
        if (!isfinite(model[i])) return "the model's state (a non-finite number)";
    return NULL;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    Instance *inst = c;
    if (!allowed(inst, "fmi2DeSerializeFMUstate", STATE_CALLS)) return fmi2Error;
    if (!FMUstate) {
        log_error(inst, "fmi2DeSerializeFMUstate: no place for the state given");
        return fmi2Error;
    }
    size_t model_size = model_state_size(inst);
    if (!serializedState || size != sizeof(SavedState) + model_size) {
        log_error(inst, "fmi2DeSerializeFMUstate: %zu bytes are not a serialized state of this "
                  "FMU (%zu bytes)", size, sizeof(SavedState) + model_size);
        return fmi2Error;
    }
    SavedState *saved = malloc(size);
    if (!saved) {
        log_error(inst, "fmi2DeSerializeFMUstate: out of memory");
        return fmi2Error;
    }
    memcpy(saved, serializedState, size);
    if (!own_state(inst, saved)) {
        log_error(inst, "fmi2DeSerializeFMUstate: the bytes are not a serialized state of this FMU "
                  "(magic, GUID or size differ)");
        free(saved);
        return fmi2Error;
    }
    const char *field = invalid_field(saved);
    if (field) {
        log_error(inst, "fmi2DeSerializeFMUstate: corrupt state: %s out of range", field);
        free(saved);
        return fmi2Error;
    }
    fmi2FreeFMUstate(c, FMUstate);
    *FMUstate = saved;
    return fmi2OK;
}

/* ---- not part of Co-Simulation ------------------------------------------------------------- */

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    Instance *inst = c;
    if (inst) log_error(inst, "fmi2GetDirectionalDerivative: not supported");
    return fmi2Error;
}
