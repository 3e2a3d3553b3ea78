/* The structures and operations of native.c, shared with their ctypes mirror in compiled.py, which
 * checks its layout against native_layout() when it loads the library.
 *
 * master/cosim/native.py hands over one communication step as a schedule of operations
 * (master/cosim/schedule.py: the same operations, in the same order, that the Python executor
 * makes) and the buffers they read and write. */
#ifndef EXOCOSIM_NATIVE_H
#define EXOCOSIM_NATIVE_H

#include <stddef.h>

#include "fmi2Functions.h"
#include "joint_step.h"

/* What a port's buffer holds, and so which FMI calls its get and set are. */
enum { PORT_REAL = 0, PORT_INTEGER = 1, PORT_STRING = 2 };

/* Values of one FMU bound to a buffer: fmi2GetReal/fmi2SetReal with their value references on a
 * double buffer (PORT_REAL). A get leaves factor * value + offset in the buffer (a connection's
 * linear transformation; 1 and 0 for any other port). An Integer, Enumeration or Boolean variable
 * (a connection's source or target, or a recorded variable) is a PORT_INTEGER: its get and set are
 * fmi2GetInteger and fmi2SetInteger or fmi2GetBoolean and fmi2SetBoolean (FMI 2.0 passes both as
 * int) on an int buffer. A String connection's source and target are PORT_STRING: fmi2GetString
 * and fmi2SetString on a Strings buffer. get and set are cast to their kind's type. */
typedef struct {
    fmi2Component component;
    fmi2GetRealTYPE *get;
    fmi2SetRealTYPE *set;
    const fmi2ValueReference *vrs;
    size_t n;
    void *buffer;
    int kind;
    double factor, offset;
} Port;

/* A String connection's n values between its get and its set. The pointers fmi2GetString returns
 * belong to the FMU and stay valid only until its next call, so a get copies each string into
 * memory the master owns (copies[i], capacity[i] bytes, grown as needed and freed by
 * strings_release) and the set sends those copies. */
typedef struct {
    char **copies;        /* n strings, NULL before the first is stored */
    size_t *capacity;     /* bytes allocated for each */
    fmi2String *fetched;  /* n pointers: what the last fmi2GetString returned */
} Strings;

typedef struct {
    fmi2Component component;
    fmi2DoStepTYPE *do_step;
} Fmu;

/* A side of a joint step: its two calls (the joint-step ABI of the FMUs' shared layer). */
typedef struct {
    fmi2Component component;
    exocosimJointSystemTYPE *system;
    exocosimJointFinishTYPE *finish;
    int n;   /* coordinates */
    int fmu; /* index into fmus (timing, errors) */
} Side;

/* Two sides joined at their ports by a spring-damper whose law, linearized per world axis, is K and
 * D (read by the schedule from the coupling before the joint step). The force acts on side 0 with
 * the sign of -K (x_0 - x_1), on side 1 with the opposite. */
typedef struct {
    Side side[2];
    const double *K, *D;
    double *work; /* joint_work_size(n_0, n_1) doubles */
} Joint;

/* The operations of master/cosim/schedule.py (class Op). */
enum { OP_GET = 0, OP_SET = 1, OP_STEP = 2, OP_JOINT = 3, OP_TABLES = 4, OP_BONDS = 5 };

typedef struct {
    int code;  /* OP_GET, OP_SET: index into ports; OP_STEP: into fmus; OP_JOINT: into joints;
                  OP_TABLES: 0 at t, 1 at t + h; OP_BONDS: unused */
    int index;
} Operation;

/* A table input: rows of (time, values), linear or held between rows, end rows held outside. */
typedef struct {
    const double *times;
    const double *values; /* rows x width, row-major */
    int rows, width, hold;
    double *target;       /* where the values go in the input buffer */
} Table;

/* A power bond: the coupling's force and the side's velocity as read after a step, and the held
 * values the other side stepped with; or, where the side reports the wrench it applied, that
 * output in place of the held force. */
typedef struct {
    const double *force_out, *velocity_out, *force_held, *velocity_held;
    int n;
} Bond;

/* The communication points of a run, made once: after step k, t_k = start + k step (no
 * accumulated rounding, as libcosim's integer time), the last one at stop; a row is recorded at
 * the first point at or after each multiple of interval past start (every point for interval 0)
 * and at stop. */
typedef struct {
    double start, stop, step, interval;
    long steps; /* fixed steps from start to stop (the last one may be shorter) */
} Grid;

/* What a run did, accumulated step by step (master.cosim.statistics.Statistics reads it). */
typedef struct {
    long steps, iterations_total, iterations_max, rollbacks;
    double simulated_time, step_min, step_max;
    double energy_residual;     /* J, sum over steps and bonds of residual power * h */
    double energy_residual_abs; /* J, the same with absolute values */
    double power_residual_max;  /* W, largest |residual| of any bond in any step */
} Stats;

/* The FMI call that failed: its OP_ code, its port or FMU, and the status it returned. */
typedef struct {
    int code, index, status;
} Failure;

typedef struct {
    const Fmu *fmus;
    const Port *ports;
    const Operation *schedule;
    int schedule_length;
    const Joint *joints;
    const Table *tables;
    int table_count;
    const Bond *bonds;
    int bond_count;
    const int *bond_reads;    /* the ports an OP_BONDS reads before it measures (into ports) */
    int bond_read_count;
    double *bond_residual;    /* W per bond, the last step's */
    double *bond_exchanged;   /* W per bond, the last step's, as the coupling computed it */
    const double *inputs;     /* every fed input (checked for finite values after each step) */
    int input_count;
    const int *record_ports;  /* ports read into each recorded row, in order */
    int record_count;
    double *rows;             /* the recorder's rows (row_write) */
    int row_width;
    long row_capacity;
    double *fmu_seconds;      /* wall seconds in doStep, per FMU (added to) */
    Stats *stats;
    Grid grid;
} Loop;

/* Where a run stands on its grid. */
typedef struct {
    long k;             /* steps done */
    double t;           /* the time reached */
    double next_record; /* the next time to record at (start + interval before the first step) */
} Clock;

/* Where the C executor's run stands; kept by Python between calls. */
typedef struct {
    Clock clock;
    long rows;                    /* rows recorded */
    Failure failure;
} State;

/* What native_run returns. */
enum { RUN_PAUSED = 0, RUN_DONE = 1, RUN_FMI_FAILED = 2, RUN_INPUT_NOT_FINITE = 3,
       RUN_RECORD_NOT_FINITE = 4, RUN_RECORD_FULL = 5, RUN_JOINT_SINGULAR = 6,
       RUN_NO_MEMORY = 7 };

/* Steps until `until` steps are done (or the run ends or needs Python); returns a RUN_ code. */
int native_run(const Loop *loop, State *s, long until);

/* A port's call, in both executors: OP_GET reads the FMU's values into the buffer (a Real port's
 * as factor * value + offset, two roundings), OP_SET sends the buffer's values. Returns the
 * fmi2Status, or -1 where a String could not be copied (no memory left). */
int port_call(const Port *p, int code);

/* Copy text into s's string i (growing its memory as needed); 0 if no memory is left. */
int strings_store(Strings *s, size_t i, const char *text);

/* Free the n copies of s (each set back to NULL, so a second release is harmless). */
void strings_release(Strings *s, size_t n);

/* Write a table's value at `time` into its target: between rows linear (or the earlier row held),
 * outside its span the end rows held; the Python executor calls it too, for one arithmetic. */
void native_apply_table(const Table *t, double time);

/* The size of a joint's scratch memory for sides of n0 and n1 coordinates, in doubles. */
long joint_work_size(int n0, int n1);

/* The joint step of j from t over h (both executors' OP_JOINT); the sides' wall seconds added to
 * fmu_seconds (by FMU). Returns 1, 0 (a side failed: f says which) or -1 (a system is singular). */
int joint_step(const Joint *j, double t, double h, double *fmu_seconds, Failure *f);

/* Each bond's power residual P_coupling - P_side (W) and the power the coupling computed, from
 * the values its buffers hold (read after the step). */
void bonds_power(const Bond *bonds, int count, double *residual, double *exchanged);

/* Add one step of h that took `iterations` passes and left the bonds' residual (W) to s; a step
 * that rolls back counts its passes but the first as rollbacks. */
void stats_account(Stats *s, double h, long iterations, const double *residual, int bonds,
                   int rolls_back);

/* The grid of a run from start to stop in steps of step, recording every interval (0: every
 * step). */
Grid grid_make(double start, double stop, double step, double interval);

/* The step from communication point k to k + 1, as the difference of the two: t_k + h is then
 * t_{k+1} exactly, in the master and in an FMU that adds them (as FMPy passes it). */
double grid_step(const Grid *g, long k);

/* The end of a step of h from c->t (both executors, after each step): one more step done, c->t
 * its communication point (t_k; where the step adapts, c->t + h, held at stop past its end), the
 * step accounted in s as stats_account does; returns whether a row is recorded at the new c->t
 * (c->next_record then moved past it). */
int clock_advance(const Grid *g, Clock *c, double h, int adapts, Stats *s, long iterations,
                  const double *residual, int bonds, int rolls_back);

/* The master's columns of a row: time, step, iterations, energy residual, then the power residual
 * of each bond; returns where the recorded values begin. */
double *row_write(double *row, double t, double h, long iterations, double energy_residual,
                  const double *residual, int bonds);

/* The recorded values of a row, in both executors: the values of the ports which[0 .. count) of
 * ports read into out in order (a Real port's as the FMU gives them, an Integer port's through
 * its buffer, widened to double). Returns how many values it wrote, or -1 where a get failed (f
 * says which port, as an OP_GET). */
long row_read(const Port *ports, const int *which, int count, double *out, Failure *f);

/* The layout of the structures above, for compiled.py to check its mirror against: for each
 * structure in the order of this file, its size and then the offset of each field in order.
 * Writes at most `capacity` values; returns how many there are. */
size_t native_layout(size_t *out, size_t capacity);

#endif
