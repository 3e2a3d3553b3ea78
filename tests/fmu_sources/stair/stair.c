/* A small FMI 2.0 Co-Simulation FMU written the way many tools export them, for the master's tests:
 * its modelDescription.xml declares no output dependencies, it takes String and Enumeration
 * parameters, moves its output on leaving initialization and may end the simulation itself.
 *
 *   x' = rate (mode up) or -rate (mode down), integrated exactly; y = u + x (direct feedthrough)
 *   fmi2ExitInitializationMode adds jump to x; a step past stop_time (>= 0) ends at stop_time with
 *   fmi2Discard and fmi2Terminated true; a step longer than max_step (> 0) is refused with
 *   fmi2Discard (the state unchanged); label_length is the length of the String label.
 * Signals of every other FMI type: outputs n (steps taken, Integer), rising (mode up, Boolean), text
 * (the label and one '+' per step taken, at most 64 of them: String), direction (the mode,
 * Enumeration); inputs n_in, rising_in, text_in and direction_in, which the Real output
 * echo = n_in + 10 rising_in + 100 length(text_in) + 1000 direction_in shows; step_end is the end of
 * its last step as it adds them, currentCommunicationPoint + communicationStepSize.
 * The string fmi2GetString returns for text is overwritten by the FMU's next call (FMI 2.0 allows
 * it: the pointers it returns are valid only until then), so a master that keeps the pointer
 * instead of the string sends junk.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

enum { VR_U, VR_Y, VR_X, VR_RATE, VR_X0, VR_MODE, VR_LABEL, VR_STOP, VR_JUMP, VR_LENGTH,
       VR_MAX_STEP, VR_N_IN, VR_RISING_IN, VR_TEXT_IN, VR_DIRECTION_IN, VR_N, VR_RISING, VR_TEXT,
       VR_DIRECTION, VR_ECHO, VR_STEP_END };
enum { MODE_UP = 1, MODE_DOWN = 2 };

typedef struct {
    double u, x, rate, x0, stop_time, jump, max_step, time;
    int mode, terminated, steps, n_in, rising_in, direction_in;
    char label[64], text_in[64];
} State;

enum { MAX_PLUSES = 64 };

typedef struct {
    State state;
    fmi2CallbackFunctions callbacks;
    char name[64];
    char text[64 + MAX_PLUSES]; /* the last answer of fmi2GetString for text */
} Stair;

/* The instance's state, the string fmi2GetString last returned overwritten (every call but
 * fmi2GetString's own begins here). */
static State *enter(fmi2Component c) {
    Stair *m = c;
    memset(m->text, '?', sizeof m->text - 1);
    m->text[sizeof m->text - 1] = '\0';
    return &m->state;
}

static double output_y(const State *s) { return s->u + s->x; }

static double output_echo(const State *s) {
    return s->n_in + 10.0 * s->rising_in + 100.0 * (double)strlen(s->text_in) + 1000.0 * s->direction_in;
}

static fmi2Status set_text(char *target, size_t size, const char *value) {
    if (!value || strlen(value) >= size) return fmi2Error;
    strcpy(target, value);
    return fmi2OK;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }
fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *callbacks, fmi2Boolean visible,
                              fmi2Boolean logging) {
    if (type != fmi2CoSimulation) return NULL;
    Stair *m = calloc(1, sizeof(Stair));
    if (!m) return NULL;
    m->callbacks = *callbacks;
    strncpy(m->name, name ? name : "stair", sizeof m->name - 1);
    m->state.rate = 1.0;
    m->state.mode = MODE_UP;
    m->state.stop_time = -1.0;
    strcpy(m->state.label, "stair");
    m->state.direction_in = MODE_UP;
    return m;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol,
                               fmi2Real start, fmi2Boolean stop_defined, fmi2Real stop) {
    ((Stair *)c)->state.time = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    State *s = enter(c);
    s->x = s->x0;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    State *s = enter(c);
    s->x += s->jump;  /* the state settles when initialization ends, as some exports do */
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) { return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { return fmi2Error; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[]) {
    State *s = enter(c);
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_U: v[i] = s->u; break;
        case VR_Y: v[i] = output_y(s); break;
        case VR_X: v[i] = s->x; break;
        case VR_RATE: v[i] = s->rate; break;
        case VR_X0: v[i] = s->x0; break;
        case VR_STOP: v[i] = s->stop_time; break;
        case VR_JUMP: v[i] = s->jump; break;
        case VR_MAX_STEP: v[i] = s->max_step; break;
        case VR_ECHO: v[i] = output_echo(s); break;
        case VR_STEP_END: v[i] = s->time; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real v[]) {
    State *s = enter(c);
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_U: s->u = v[i]; break;
        case VR_RATE: s->rate = v[i]; break;
        case VR_X0: s->x0 = v[i]; break;
        case VR_STOP: s->stop_time = v[i]; break;
        case VR_JUMP: s->jump = v[i]; break;
        case VR_MAX_STEP: s->max_step = v[i]; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    State *s = enter(c);
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_MODE: case VR_DIRECTION: v[i] = s->mode; break;
        case VR_LENGTH: v[i] = (fmi2Integer)strlen(s->label); break;
        case VR_N: v[i] = s->steps; break;
        case VR_N_IN: v[i] = s->n_in; break;
        case VR_DIRECTION_IN: v[i] = s->direction_in; break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer v[]) {
    State *s = enter(c);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_N_IN) {
            s->n_in = v[i];
            continue;
        }
        if ((vr[i] != VR_MODE && vr[i] != VR_DIRECTION_IN) || (v[i] != MODE_UP && v[i] != MODE_DOWN))
            return fmi2Error;
        if (vr[i] == VR_MODE) s->mode = v[i];
        else s->direction_in = v[i];
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    State *s = enter(c);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_RISING) v[i] = s->mode == MODE_UP;
        else if (vr[i] == VR_RISING_IN) v[i] = s->rising_in;
        else return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                          const fmi2Boolean v[]) {
    State *s = enter(c);
    for (size_t i = 0; i < n; i++) {
        if (vr[i] != VR_RISING_IN) return fmi2Error;
        s->rising_in = v[i] != fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    Stair *m = c;
    State *s = &m->state;
    int pluses = s->steps < MAX_PLUSES ? s->steps : MAX_PLUSES;
    snprintf(m->text, sizeof m->text, "%s%.*s", s->label, pluses,
             "++++++++++++++++++++++++++++++++++++++++++++++++++++++++++++++++");
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_LABEL) v[i] = s->label;
        else if (vr[i] == VR_TEXT) v[i] = m->text;
        else if (vr[i] == VR_TEXT_IN) v[i] = s->text_in;
        else return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                         const fmi2String v[]) {
    State *s = enter(c);
    for (size_t i = 0; i < n; i++) {
        fmi2Status status = vr[i] == VR_LABEL ? set_text(s->label, sizeof s->label, v[i])
                          : vr[i] == VR_TEXT_IN ? set_text(s->text_in, sizeof s->text_in, v[i])
                          : fmi2Error;
        if (status != fmi2OK) return status;
    }
    return fmi2OK;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    if (!*state) *state = malloc(sizeof(State));
    if (!*state) return fmi2Error;
    memcpy(*state, &((Stair *)c)->state, sizeof(State));
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    memcpy(&((Stair *)c)->state, state, sizeof(State));
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    free(*state);
    *state = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    return fmi2Error;
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t n) {
    return fmi2Error;
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t n,
                                   fmi2FMUstate *state) {
    return fmi2Error;
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real du[], fmi2Real dz[]) {
    return fmi2Error;
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer order[], const fmi2Real v[]) {
    return fmi2Error;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer order[], fmi2Real v[]) {
    return fmi2Error;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    State *s = enter(c);
    double end = t + h, rate = s->mode == MODE_UP ? s->rate : -s->rate;
    if (s->terminated) return fmi2Error;
    if (s->max_step > 0.0 && h > s->max_step * (1 + 1e-12)) return fmi2Discard;
    if (s->stop_time >= 0.0 && end > s->stop_time) {
        s->x += rate * (s->stop_time - t);
        s->time = s->stop_time;
        s->terminated = 1;
        return fmi2Discard;
    }
    s->x += rate * h;
    s->time = end;
    s->steps++;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component c) { return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) { return fmi2Discard; }

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    if (k != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = ((Stair *)c)->state.time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    if (k != fmi2Terminated) return fmi2Discard;
    *v = ((Stair *)c)->state.terminated ? fmi2True : fmi2False;
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    return fmi2Discard;
}
