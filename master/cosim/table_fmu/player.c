/* A table input as an FMU: plays a sampled signal (resources/table.txt) on its output `values`, for
 * masters without table inputs (master/cosim/table_fmu.py generates its model.yaml and data).
 *
 * The output at the FMU's time t is the table's value as master/cosim/tables.py computes it, with
 * the same arithmetic: linear between rows (or the earlier row held), the first or last row outside
 * the table's time span. The layer's time after a step from t over h is t + h, as the master's.
 *
 * table.txt: "rows width hold" on the first line, then per row its time and `width` values (written
 * with round-trip precision, so the doubles are the master's).
 */
#include <stdio.h>
#include <stdlib.h>

#include "fmu.h"

typedef struct {
    int rows, width, hold;
    double *times, *values; /* rows; rows x width */
} Table;

#define WIDTH ((int)(sizeof(((ModelVariables *)0)->values) / sizeof(double)))

static void free_table(Table *table) {
    if (!table) return;
    free(table->times);
    free(table->values);
    free(table);
}

static fmi2Status read_table(Instance *inst, FILE *file, Table *table) {
    if (fscanf(file, "%d %d %d", &table->rows, &table->width, &table->hold) != 3 ||
        table->rows < 1 || table->width != WIDTH) {
        log_error(inst, "table.txt: expected a header 'rows %d hold'", WIDTH);
        return fmi2Error;
    }
    table->times = calloc((size_t)table->rows, sizeof(double));
    table->values = calloc((size_t)table->rows * (size_t)table->width, sizeof(double));
    if (!table->times || !table->values) {
        log_error(inst, "out of memory for a table of %d rows", table->rows);
        return fmi2Error;
    }
    for (int r = 0; r < table->rows; r++) {
        int ok = fscanf(file, "%lf", &table->times[r]) == 1;
        for (int c = 0; ok && c < table->width; c++)
            ok = fscanf(file, "%lf", &table->values[(size_t)r * table->width + c]) == 1;
        if (!ok) {
            log_error(inst, "table.txt: row %d is incomplete", r + 1);
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status model_instantiate(Instance *inst) {
    char path[4096];
    if (!resource_path(inst, "table.txt", path, sizeof path)) {
        log_error(inst, "the path of resources/table.txt is too long");
        return fmi2Error;
    }
    FILE *file = fopen(path, "r");
    if (!file) {
        log_error(inst, "cannot open %s", path);
        return fmi2Error;
    }
    Table *table = calloc(1, sizeof(Table));
    inst->model = table;
    fmi2Status status = table ? read_table(inst, file, table) : fmi2Error;
    fclose(file);
    return status;
}

void model_free(Instance *inst) { free_table(inst->model); }
fmi2Status model_initialize(Instance *inst) { return fmi2OK; }
fmi2Status model_step(Instance *inst, double h) { return fmi2OK; }
size_t model_state_size(const Instance *inst) { return 0; }
void model_save_state(const Instance *inst, void *buffer) {}
void model_load_state(Instance *inst, const void *buffer) {}

/* The number of rows whose time is at or before t (numpy's searchsorted, side right). */
static int rows_up_to(const Table *table, double t) {
    int low = 0, high = table->rows;
    while (low < high) {
        int mid = low + (high - low) / 2;
        if (table->times[mid] <= t) low = mid + 1;
        else high = mid;
    }
    return low;
}

fmi2Status model_outputs(Instance *inst) {
    const Table *table = inst->model;
    double *out = inst->v.values;
    const int i = rows_up_to(table, inst->time), n = table->width;
    const double *before = table->values + (size_t)(i > 0 ? i - 1 : 0) * n;
    if (i == 0 || i == table->rows || table->hold) {
        for (int c = 0; c < n; c++) out[c] = before[c];
        return fmi2OK;
    }
    const double *after = before + n;
    const double w = (inst->time - table->times[i - 1]) / (table->times[i] - table->times[i - 1]);
    for (int c = 0; c < n; c++) out[c] = before[c] + w * (after[c] - before[c]);
    return fmi2OK;
}
