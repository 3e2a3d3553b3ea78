/* The run loop's operations, for both executors, and the C executor's loop over them.
 *
 * The Python executor (master/cosim/executor.py) calls the operations one by one through
 * master/kernels/: a port's get and set (master/fmu/instance.py's FMI 2.0 ports), a table input's
 * value, the joint step, the bonds' power, a step into the statistics, the time grid, a row's
 * master columns and recorded values. native_run, the C executor (master/cosim/native.py), runs a
 * fixed-step schedule (master/cosim/schedule.py) with the same operations without Python in every
 * step: it repeats the schedule, advances the time grid, accumulates the statistics and records
 * rows, so both give the same numbers. It returns to Python every few hundred steps (progress,
 * Ctrl-C) and on anything that needs Python's attention: a failed FMI call, a value that is no
 * longer finite, a full record.
 *
 * The monolithic algorithm's schedule has the joint step of two FMUs (OP_JOINT): one linearly
 * implicit Euler step of both as one system with the coupling spring between their ports taken at
 * the end of the step (the shared FMI layer's "Joint steps"). */
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "linear.h"
#include "native.h"

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* As master.cosim.tables.interpolate, with the same arithmetic. */
void native_apply_table(const Table *t, double time) {
    int lo = 0, hi = t->rows; /* the first row after time, by bisection (numpy's side="right") */
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (t->times[mid] <= time) lo = mid + 1; else hi = mid;
    }
    int i = lo;
    const double *before = t->values + (size_t)(i > 0 ? i - 1 : 0) * t->width;
    if (i == 0 || i == t->rows || t->hold) {
        for (int j = 0; j < t->width; j++) t->target[j] = i == 0 ? t->values[j] : before[j];
        return;
    }
    const double *after = before + t->width;
    double w = (time - t->times[i - 1]) / (t->times[i] - t->times[i - 1]);
    for (int j = 0; j < t->width; j++) t->target[j] = before[j] + w * (after[j] - before[j]);
}

static double dot(const double *a, const double *b, int n) {
    double sum = 0.0;
    for (int i = 0; i < n; i++) sum += a[i] * b[i];
    return sum;
}

static int all_finite(const double *values, long n) {
    for (long i = 0; i < n; i++)
        if (!isfinite(values[i])) return 0;
    return 1;
}

static int failed(Failure *f, int code, int index, fmi2Status status) {
    f->code = code;
    f->index = index;
    f->status = (int)status;
    return 0;
}

long joint_work_size(int n0, int n1) {
    long n = n0 + n1;
    return n0 * n0 + n1 * n1 + 2 * n + 6 * n + 12 + n * n + 6 * n; /* A_i, b, y, G, twists, A, J */
}

/* One call into a side, timed; 0 (with the failure noted) if it failed. */
static int side_call(double *fmu_seconds, Failure *f, const Side *side, fmi2Status status,
                     double begin) {
    fmu_seconds[side->fmu] += now() - begin;
    return status > fmi2Warning ? failed(f, OP_JOINT, side->fmu, status) : 1;
}

/* A = blocks [first, first + m) of diag(A_0, A_1) + G^T W G (m x m, row-major); G is 6 x n. */
static void joint_matrix(const double *block, int first, int m, int n, const double *G,
                         const double W[6], double *A) {
    for (int r = 0; r < m; r++)
        for (int c = 0; c < m; c++) {
            double a = block ? block[r * m + c] : 0.0;
            for (int k = 0; k < 6; k++) a += G[k * n + first + r] * W[k] * G[k * n + first + c];
            A[r * m + c] = a;
        }
}

/* y_1 given side 0's accelerations a_0: row block 1 of the joint system,
 *   (A_1 + G_1^T W G_1) y_1 = rhs_1 - G_1^T W G_0 a_0   (rhs: the joint right-hand side). */
static bool follow(int n0, int n1, const double *A1, const double *G, const double W[6],
                   const double *rhs1, const double *a0, double *A, double *y1) {
    const int n = n0 + n1;
    joint_matrix(A1, n0, n1, n, G, W, A);
    for (int r = 0; r < n1; r++) y1[r] = rhs1[r];
    for (int k = 0; k < 6; k++) {
        double pull = W[k] * dot(G + k * n, a0, n0);
        for (int r = 0; r < n1; r++) y1[r] -= G[k * n + n0 + r] * pull;
    }
    return solve_linear(n1, A, y1);
}

/* The joint step from t over h. Each side states A_i y_i = b_i with its port explicit; with
 * G = [J_0, -J_1] (the ports' relative motion) and W = h^2 K + h D, the spring's change over the
 * step, dF = -h K G v - W G y (implicit Euler: taken at the end of the step), joins them:
 *   (diag(A_0, A_1) + G^T W G) y = (b_0, b_1) - h G^T K G v.
 * Side 0 finishes its step with y_0 and its part of G^T dF and reports the accelerations it took:
 * its own constraints (joint limits) may have changed them. Side 1 then follows those
 * (its row block solved again for them, so that the spring between the two is the one side 0
 * moved against) and finishes. Returns 1, 0 (a side failed) or -1 (a system is singular). */
int joint_step(const Joint *j, double t, double h, double *fmu_seconds, Failure *f) {
    const Side *side = j->side;
    const int n0 = side[0].n, n1 = side[1].n, n = n0 + n1;
    double *A0 = j->work, *A1 = A0 + n0 * n0, *b = A1 + n1 * n1, *y = b + n, *G = y + n;
    /* force reuses J's memory: J is no longer needed once it is in G */
    double *twist = G + 6 * n, *A = twist + 12, *J = A + n * n, *force = J;
    double *J1 = J + 6 * n0;
    double begin = now();
    if (!side_call(fmu_seconds, f, &side[0], side[0].system(side[0].component, t, h, A0, b, J, twist),
                   begin))
        return 0;
    begin = now();
    if (!side_call(fmu_seconds, f, &side[1],
                   side[1].system(side[1].component, t, h, A1, b + n0, J1, twist + 6), begin))
        return 0;
    double W[6], Kv[6];
    for (int k = 0; k < 6; k++) {
        W[k] = h * h * j->K[k] + h * j->D[k];
        Kv[k] = h * j->K[k] * (twist[k] - twist[6 + k]);
        for (int c = 0; c < n; c++) G[k * n + c] = c < n0 ? J[k * n0 + c] : -J1[k * n1 + c - n0];
    }
    for (int k = 0; k < 6; k++)
        for (int r = 0; r < n; r++) b[r] -= G[k * n + r] * Kv[k];
    joint_matrix(NULL, 0, n, n, G, W, A);
    for (int r = 0; r < n0; r++)
        for (int c = 0; c < n0; c++) A[r * n + c] += A0[r * n0 + c];
    for (int r = 0; r < n1; r++)
        for (int c = 0; c < n1; c++) A[(n0 + r) * n + n0 + c] += A1[r * n1 + c];
    for (int r = 0; r < n; r++) y[r] = b[r];
    if (!solve_linear(n, A, y)) return -1;
    double dF[6];
    for (int pass = 0; pass < 2; pass++) {
        const int first = pass == 0 ? 0 : n0, m = pass == 0 ? n0 : n1;
        if (pass == 1 && !follow(n0, n1, A1, G, W, b + n0, y, A, y + n0)) return -1;
        for (int k = 0; k < 6; k++) dF[k] = -Kv[k] - W[k] * dot(G + k * n, y, n);
        for (int c = 0; c < m; c++) {
            force[c] = 0.0;
            for (int k = 0; k < 6; k++) force[c] += G[k * n + first + c] * dF[k];
        }
        begin = now();
        if (!side_call(fmu_seconds, f, &side[pass],
                       side[pass].finish(side[pass].component, t, h, y + first, force), begin))
            return 0;
    }
    return 1;
}

int strings_store(Strings *s, size_t i, const char *text) {
    size_t size = strlen(text) + 1;
    if (size > s->capacity[i]) {
        size_t capacity = size > 2 * s->capacity[i] ? size : 2 * s->capacity[i];
        char *grown = realloc(s->copies[i], capacity);
        if (!grown) return 0;
        s->copies[i] = grown;
        s->capacity[i] = capacity;
    }
    memcpy(s->copies[i], text, size);
    return 1;
}

void strings_release(Strings *s, size_t n) {
    for (size_t i = 0; i < n; i++) {
        free(s->copies[i]);
        s->copies[i] = NULL;
        s->capacity[i] = 0;
    }
}

#define NO_MEMORY (-1) /* port_call's answer when a String could not be copied (native.h) */

/* A String port's call: a get copies what the FMU returned (NULL read as "", as FMPy reads it). */
static int string_call(const Port *p, int code) {
    Strings *s = p->buffer;
    if (code == OP_SET)
        return ((fmi2SetStringTYPE *)p->set)(p->component, p->vrs, p->n,
                                             (const fmi2String *)s->copies);
    fmi2Status status = ((fmi2GetStringTYPE *)p->get)(p->component, p->vrs, p->n, s->fetched);
    if (status > fmi2Warning) return status;
    for (size_t i = 0; i < p->n; i++)
        if (!strings_store(s, i, s->fetched[i] ? s->fetched[i] : "")) return NO_MEMORY;
    return status;
}

/* port_call; the loop calls this one, which the compiler may inline into step (an exported
 * function of a shared library is called through its PLT). */
static int port_exchange(const Port *p, int code) {
    if (p->kind == PORT_STRING) return string_call(p, code);
    if (p->kind == PORT_INTEGER) {
        fmi2Integer *values = p->buffer;
        return code == OP_GET ? ((fmi2GetIntegerTYPE *)p->get)(p->component, p->vrs, p->n, values)
                              : ((fmi2SetIntegerTYPE *)p->set)(p->component, p->vrs, p->n, values);
    }
    double *values = p->buffer;
    if (code == OP_SET) return p->set(p->component, p->vrs, p->n, values);
    fmi2Status status = p->get(p->component, p->vrs, p->n, values);
    if (p->factor != 1.0 || p->offset != 0.0)
        for (size_t i = 0; i < p->n; i++) values[i] = p->factor * values[i] + p->offset;
    return status;
}

int port_call(const Port *p, int code) { return port_exchange(p, code); }

void bonds_power(const Bond *bonds, int count, double *residual, double *exchanged) {
    for (int b = 0; b < count; b++) {
        const Bond *bond = &bonds[b];
        exchanged[b] = dot(bond->force_out, bond->velocity_held, bond->n);
        residual[b] = exchanged[b] - dot(bond->force_held, bond->velocity_out, bond->n);
    }
}

/* Both sides of every bond, then their power. */
static int measure_bonds(const Loop *loop, State *s) {
    for (int r = 0; r < loop->bond_read_count; r++) {
        const int port = loop->bond_reads[r];
        int status = port_exchange(&loop->ports[port], OP_GET); /* Real: never NO_MEMORY */
        if (status > fmi2Warning) return failed(&s->failure, OP_GET, port, status);
    }
    bonds_power(loop->bonds, loop->bond_count, loop->bond_residual, loop->bond_exchanged);
    return 1;
}

/* One step from t over h: the schedule's operations in order. Returns 0, or the RUN_ code of what
 * stopped it. */
static int step(const Loop *loop, State *s, double t, double h) {
    for (int i = 0; i < loop->schedule_length; i++) {
        const Operation op = loop->schedule[i];
        int status = fmi2OK;
        switch (op.code) {
        case OP_GET:
        case OP_SET:
            status = port_exchange(&loop->ports[op.index], op.code);
            break;
        case OP_STEP: {
            const Fmu *f = &loop->fmus[op.index];
            double begin = now();
            status = f->do_step(f->component, t, h, fmi2True);
            loop->fmu_seconds[op.index] += now() - begin;
            break;
        }
        case OP_JOINT: {
            int done = joint_step(&loop->joints[op.index], t, h, loop->fmu_seconds,
                                  &s->failure);
            if (done != 1) return done == 0 ? RUN_FMI_FAILED : RUN_JOINT_SINGULAR;
            continue;
        }
        case OP_TABLES:
            for (int k = 0; k < loop->table_count; k++)
                native_apply_table(&loop->tables[k], op.index ? t + h : t);
            continue;
        case OP_BONDS:
            if (!measure_bonds(loop, s)) return RUN_FMI_FAILED;
            continue;
        }
        if (status == NO_MEMORY) {
            failed(&s->failure, op.code, op.index, fmi2OK);
            return RUN_NO_MEMORY;
        }
        if (status > fmi2Warning) {
            failed(&s->failure, op.code, op.index, status);
            return RUN_FMI_FAILED;
        }
    }
    return 0;
}

long row_read(const Port *ports, const int *which, int count, double *out, Failure *f) {
    double *begin = out;
    for (int r = 0; r < count; r++) {
        const Port *p = &ports[which[r]];
        fmi2Status status;
        if (p->kind == PORT_INTEGER) { /* read as a connection reads it, then widened */
            status = port_exchange(p, OP_GET);
            const int *values = p->buffer;
            for (size_t i = 0; i < p->n; i++) out[i] = values[i];
        } else { /* recorded as read: a connection's transformation is not the variable's value */
            status = p->get(p->component, p->vrs, p->n, out);
        }
        if (status > fmi2Warning) {
            failed(f, OP_GET, which[r], status);
            return -1;
        }
        out += p->n;
    }
    return out - begin;
}

/* One row, as master.cosim.recording.Recorder.record writes it: RUN_FMI_FAILED,
 * RUN_RECORD_NOT_FINITE or 0. */
static int record(const Loop *loop, State *s, double t, double h) {
    double *row = loop->rows + (size_t)s->rows * loop->row_width;
    /* iterations: a schedule takes one pass */
    double *values = row_write(row, t, h, 1, loop->stats->energy_residual, loop->bond_residual,
                               loop->bond_count);
    long n = row_read(loop->ports, loop->record_ports, loop->record_count, values, &s->failure);
    if (n < 0) return RUN_FMI_FAILED;
    s->rows++;
    return all_finite(values, n) ? 0 : RUN_RECORD_NOT_FINITE;
}

double *row_write(double *row, double t, double h, long iterations, double energy_residual,
                  const double *residual, int bonds) {
    *row++ = t;
    *row++ = h;
    *row++ = (double)iterations;
    *row++ = energy_residual;
    for (int b = 0; b < bonds; b++) *row++ = residual[b];
    return row;
}

void stats_account(Stats *s, double h, long iterations, const double *residual, int bonds,
                   int rolls_back) {
    s->steps++;
    s->simulated_time += h;
    s->iterations_total += iterations;
    if (iterations > s->iterations_max) s->iterations_max = iterations;
    if (rolls_back) s->rollbacks += iterations - 1;
    if (h < s->step_min) s->step_min = h;
    if (h > s->step_max) s->step_max = h;
    for (int b = 0; b < bonds; b++) {
        double r = residual[b];
        s->energy_residual += r * h;
        s->energy_residual_abs += fabs(r) * h;
        if (fabs(r) > s->power_residual_max) s->power_residual_max = fabs(r);
    }
}

/* Points within a billionth of a step of each other are the same point. */
static double grid_tiny(const Grid *g) { return 1e-9 * g->step; }

Grid grid_make(double start, double stop, double step, double interval) {
    Grid g = {start, stop, step, interval, (long)ceil((stop - start) / step - 1e-9)};
    return g;
}

static double grid_clamp(const Grid *g, double t) {
    return t > g->stop - grid_tiny(g) ? g->stop : t;
}

static double grid_time(const Grid *g, long k) {
    return grid_clamp(g, g->start + (double)k * g->step);
}

double grid_step(const Grid *g, long k) {
    return grid_time(g, k + 1) - grid_time(g, k);
}

static int grid_records(const Grid *g, double t, double *next_record) {
    if (!(t >= *next_record - grid_tiny(g) || t == g->stop)) return 0;
    if (g->interval > 0.0)
        *next_record = g->start + g->interval *
                       (floor((t - g->start) / g->interval + 1e-9) + 1.0);
    return 1;
}

int clock_advance(const Grid *g, Clock *c, double h, int adapts, Stats *s, long iterations,
                  const double *residual, int bonds, int rolls_back) {
    c->k++;
    c->t = adapts ? grid_clamp(g, c->t + h) : grid_time(g, c->k);
    stats_account(s, h, iterations, residual, bonds, rolls_back);
    return grid_records(g, c->t, &c->next_record);
}

int native_run(const Loop *loop, State *s, long until) {
    const Grid *g = &loop->grid;
    if (until > g->steps) until = g->steps;
    Clock *c = &s->clock;
    while (c->k < until) {
        if (s->rows == loop->row_capacity) return RUN_RECORD_FULL;
        double h = grid_step(g, c->k);
        int problem = step(loop, s, c->t, h);
        if (problem) return problem;
        /* a schedule takes one pass */
        int records = clock_advance(g, c, h, 0, loop->stats, 1, loop->bond_residual,
                                    loop->bond_count, 0);
        if (!all_finite(loop->inputs, loop->input_count)) return RUN_INPUT_NOT_FINITE;
        if (records) {
            int problem = record(loop, s, c->t, h);
            if (problem) return problem;
        }
    }
    return c->k == g->steps ? RUN_DONE : RUN_PAUSED;
}

#define SIZE(S) out[n++] = sizeof(S)
#define AT(S, f) out[n++] = offsetof(S, f)

size_t native_layout(size_t *all, size_t capacity) {
    size_t out[128], n = 0;
    SIZE(Port); AT(Port, component); AT(Port, get); AT(Port, set); AT(Port, vrs); AT(Port, n);
    AT(Port, buffer); AT(Port, kind); AT(Port, factor); AT(Port, offset);
    SIZE(Strings); AT(Strings, copies); AT(Strings, capacity); AT(Strings, fetched);
    SIZE(Fmu); AT(Fmu, component); AT(Fmu, do_step);
    SIZE(Side); AT(Side, component); AT(Side, system); AT(Side, finish); AT(Side, n); AT(Side, fmu);
    SIZE(Joint); AT(Joint, side); AT(Joint, K); AT(Joint, D); AT(Joint, work);
    SIZE(Operation); AT(Operation, code); AT(Operation, index);
    SIZE(Table); AT(Table, times); AT(Table, values); AT(Table, rows); AT(Table, width);
    AT(Table, hold); AT(Table, target);
    SIZE(Bond); AT(Bond, force_out); AT(Bond, velocity_out); AT(Bond, force_held);
    AT(Bond, velocity_held); AT(Bond, n);
    SIZE(Grid); AT(Grid, start); AT(Grid, stop); AT(Grid, step); AT(Grid, interval);
    AT(Grid, steps);
    SIZE(Stats); AT(Stats, steps); AT(Stats, iterations_total); AT(Stats, iterations_max);
    AT(Stats, rollbacks); AT(Stats, simulated_time); AT(Stats, step_min); AT(Stats, step_max);
    AT(Stats, energy_residual); AT(Stats, energy_residual_abs); AT(Stats, power_residual_max);
    SIZE(Failure); AT(Failure, code); AT(Failure, index); AT(Failure, status);
    SIZE(Loop); AT(Loop, fmus); AT(Loop, ports); AT(Loop, schedule); AT(Loop, schedule_length);
    AT(Loop, joints); AT(Loop, tables); AT(Loop, table_count); AT(Loop, bonds);
    AT(Loop, bond_count); AT(Loop, bond_reads); AT(Loop, bond_read_count);
    AT(Loop, bond_residual); AT(Loop, bond_exchanged); AT(Loop, inputs); AT(Loop, input_count);
    AT(Loop, record_ports); AT(Loop, record_count); AT(Loop, rows); AT(Loop, row_width);
    AT(Loop, row_capacity); AT(Loop, fmu_seconds); AT(Loop, stats); AT(Loop, grid);
    SIZE(Clock); AT(Clock, k); AT(Clock, t); AT(Clock, next_record);
    SIZE(State); AT(State, clock); AT(State, rows); AT(State, failure);
    for (size_t i = 0; i < n && i < capacity; i++) all[i] = out[i];
    return n;
}
