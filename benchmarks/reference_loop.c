/* The reference loop: Gauss-Seidel co-simulation at the FMUs' internal step, in C, no Python.
 *
 * The Python side (reference.py) loads, parameterizes and initializes the FMUs with the master's
 * own code and hands over a flat schedule: for one step, which FMI calls to make in which order
 * (read a connection into the input buffer, send an FMU its inputs, step an FMU), as the master's
 * Gauss-Seidel algorithm makes them. This loop repeats that schedule at the FMUs' internal step, so
 * the coupling is evaluated at every internal step, and it interpolates the input tables and
 * records the requested outputs itself. It is what the master would cost without any Python: the
 * limit of a co-simulation of these FMUs, and its result, the same scheme at the finest step. */
#include <stddef.h>
#include <time.h>

#include "fmi2Functions.h"

/* Real values of one FMU bound to a buffer: fmi2GetReal/fmi2SetReal with their value references. */
typedef struct {
    fmi2Component component;
    fmi2GetRealTYPE *get;
    fmi2SetRealTYPE *set;
    const fmi2ValueReference *vrs;
    size_t n;
    double *buffer;
} Port;

typedef struct {
    fmi2Component component;
    fmi2DoStepTYPE *do_step;
} Fmu;

enum { OP_GET = 0, OP_SET = 1, OP_STEP = 2 };

typedef struct {
    int code;  /* OP_GET, OP_SET (index into ports) or OP_STEP (index into fmus) */
    int index;
} Operation;

/* A table input: rows of (time, values), linear or held between rows, end rows held outside. */
typedef struct {
    const double *times;
    const double *values; /* rows x width, row-major */
    int rows, width, hold;
    double *target;       /* where the values go in the input buffer */
    int cursor;           /* rows up to here have times <= the last time asked for */
} Table;

typedef struct {
    const Fmu *fmus;
    const Port *ports;
    const Operation *schedule;
    int schedule_length;
    Table *tables;
    int table_count;
    const int *record_ports; /* ports read into each recorded row, in order */
    int record_count;
    double *rows;            /* recorded rows: time, then the record ports' values */
    int row_width;
    double *fmu_seconds;     /* wall seconds in doStep, per FMU (added to) */
} Loop;

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* As master.simulation.interpolate; time only moves forward, so the search resumes at a cursor. */
static void apply_table(Table *t, double time) {
    int i = t->cursor;
    while (i < t->rows && t->times[i] <= time) i++; /* first row after time */
    t->cursor = i;
    const double *before = t->values + (size_t)(i > 0 ? i - 1 : 0) * t->width;
    if (i == 0 || i == t->rows || t->hold) {
        for (int j = 0; j < t->width; j++) t->target[j] = i == 0 ? t->values[j] : before[j];
        return;
    }
    const double *after = before + t->width;
    double w = (time - t->times[i - 1]) / (t->times[i] - t->times[i - 1]);
    for (int j = 0; j < t->width; j++) t->target[j] = before[j] + w * (after[j] - before[j]);
}

static void record(const Loop *loop, int row, double time) {
    double *out = loop->rows + (size_t)row * loop->row_width;
    *out++ = time;
    for (int r = 0; r < loop->record_count; r++) {
        const Port *p = &loop->ports[loop->record_ports[r]];
        p->get(p->component, p->vrs, p->n, out);
        out += p->n;
    }
}

/* Runs `steps` steps of length h from `start`, recording every `record_every` steps (and the
 * first state). Returns the number of steps done: fewer than `steps` when an FMI call failed. */
int reference_run(const Loop *loop, double start, double h, int steps, int record_every) {
    record(loop, 0, start);
    for (int k = 0; k < steps; k++) {
        double t = start + k * h;
        for (int i = 0; i < loop->table_count; i++) apply_table(&loop->tables[i], t);
        for (int s = 0; s < loop->schedule_length; s++) {
            const Operation op = loop->schedule[s];
            fmi2Status status;
            if (op.code == OP_STEP) {
                const Fmu *f = &loop->fmus[op.index];
                double begin = now();
                status = f->do_step(f->component, t, h, fmi2True);
                loop->fmu_seconds[op.index] += now() - begin;
            } else {
                const Port *p = &loop->ports[op.index];
                status = op.code == OP_GET ? p->get(p->component, p->vrs, p->n, p->buffer)
                                           : p->set(p->component, p->vrs, p->n, p->buffer);
            }
            if (status > fmi2Warning) return k;
        }
        if ((k + 1) % record_every == 0) record(loop, (k + 1) / record_every, start + (k + 1) * h);
    }
    return steps;
}
