/* libcosim_host: a C host of libcosim (the C library libcosimc that PyPI's libcosimpy ships),
 * so that an SSP of native FMUs runs in libcosim with no Python in the process at all.
 *
 *   libcosim_host SSP STEP_NS STEPS OUT.csv COMPONENT.VARIABLE...
 *
 * loads the SSP with libcosim's fixed-step algorithm (step STEP_NS nanoseconds), observes every
 * listed Real variable with a time-series observer, runs STEPS steps and writes OUT.csv: one row
 * per step 0..STEPS, the values in the order given, with 17 significant digits. Exit status 0 on
 * success, 1 with a message on stderr otherwise. The declarations below are those of libcosimc's
 * C API (cosim.h) that this program uses; libcosimpy does not ship the header. */
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NAME_SIZE 1024 /* SLAVE_NAME_MAX_SIZE of libcosimc */

typedef struct cosim_execution_s cosim_execution;
typedef struct cosim_observer_s cosim_observer;
typedef struct {
    char name[NAME_SIZE];
    int index;
} cosim_slave_info;
typedef struct {
    char name[NAME_SIZE];
    uint32_t reference;
    int type, causality, variability;
} cosim_variable_description;

cosim_execution *cosim_ssp_fixed_step_execution_create(const char *ssp_dir, bool start_time_defined,
                                                       int64_t start_time, int64_t step_size);
int cosim_execution_destroy(cosim_execution *execution);
int cosim_execution_get_num_slaves(cosim_execution *execution);
int cosim_execution_get_slave_infos(cosim_execution *execution, cosim_slave_info infos[], size_t count);
int cosim_slave_get_num_variables(cosim_execution *execution, int slave);
int cosim_slave_get_variables(cosim_execution *execution, int slave, cosim_variable_description variables[],
                              size_t count);
cosim_observer *cosim_buffered_time_series_observer_create(uint64_t buffer_size);
int cosim_execution_add_observer(cosim_execution *execution, cosim_observer *observer);
int cosim_observer_start_observing(cosim_observer *observer, int slave, int type, uint32_t reference);
int cosim_execution_step(cosim_execution *execution, int64_t steps);
int64_t cosim_observer_slave_get_real_samples(cosim_observer *observer, int slave, uint32_t reference,
                                              int64_t from_step, size_t count, double values[],
                                              int64_t steps[], int64_t times[]);
const char *cosim_last_error_message(void);
int cosim_log_setup_simple_console_logging(void);
void cosim_log_set_output_level(int level);

#define COSIM_REAL 0
#define COSIM_LOG_WARNING 3

static int fail(const char *what, const char *detail)
{
    const char *last = cosim_last_error_message();
    fprintf(stderr, "libcosim_host: %s%s%s%s%s\n", what, detail ? " " : "", detail ? detail : "",
            last && *last ? ": " : "", last && *last ? last : "");
    return 1;
}

/* slave index and value reference of "component.variable"; 0 on success */
static int locate(cosim_execution *ex, const cosim_slave_info *slaves, int n_slaves, const char *column, int *slave,
                  uint32_t *reference)
{
    const char *dot = strchr(column, '.');
    int i, j;
    if (dot == NULL)
        return -1;
    for (i = 0; i < n_slaves; i++) {
        if (strlen(slaves[i].name) == (size_t)(dot - column) && !strncmp(slaves[i].name, column, dot - column)) {
            int n = cosim_slave_get_num_variables(ex, slaves[i].index);
            cosim_variable_description *vars;
            if (n <= 0)
                return -1;
            vars = calloc((size_t)n, sizeof *vars);
            if (vars == NULL || cosim_slave_get_variables(ex, slaves[i].index, vars, (size_t)n) < 0) {
                free(vars);
                return -1;
            }
            for (j = 0; j < n; j++)
                if (!strcmp(vars[j].name, dot + 1) && vars[j].type == COSIM_REAL) {
                    *slave = slaves[i].index;
                    *reference = vars[j].reference;
                    free(vars);
                    return 0;
                }
            free(vars);
            return -1;
        }
    }
    return -1;
}

int main(int argc, char **argv)
{
    cosim_execution *ex;
    cosim_observer *observer;
    cosim_slave_info *slaves;
    int n_slaves, n_columns, c, *slave;
    uint32_t *reference;
    long long steps, step_ns, k;
    double *values;
    int64_t *step_numbers, *times;
    FILE *out;
    if (argc < 6) {
        fprintf(stderr, "usage: libcosim_host SSP STEP_NS STEPS OUT.csv COMPONENT.VARIABLE...\n");
        return 2;
    }
    cosim_log_setup_simple_console_logging();
    cosim_log_set_output_level(COSIM_LOG_WARNING);
    step_ns = atoll(argv[2]);
    steps = atoll(argv[3]);
    n_columns = argc - 5;
    if (step_ns <= 0 || steps <= 0)
        return fail("STEP_NS and STEPS must be positive integers", NULL);
    ex = cosim_ssp_fixed_step_execution_create(argv[1], false, 0, step_ns);
    if (ex == NULL)
        return fail("cannot load the SSP", argv[1]);
    n_slaves = cosim_execution_get_num_slaves(ex);
    slaves = calloc((size_t)(n_slaves > 0 ? n_slaves : 1), sizeof *slaves);
    slave = calloc((size_t)n_columns, sizeof *slave);
    reference = calloc((size_t)n_columns, sizeof *reference);
    values = calloc((size_t)(steps + 1), sizeof *values);
    step_numbers = calloc((size_t)(steps + 1), sizeof *step_numbers);
    times = calloc((size_t)(steps + 1), sizeof *times);
    observer = cosim_buffered_time_series_observer_create((uint64_t)steps + 10);
    if (!slaves || !slave || !reference || !values || !step_numbers || !times || observer == NULL)
        return fail("out of memory", NULL);
    if (cosim_execution_get_slave_infos(ex, slaves, (size_t)n_slaves) < 0 || cosim_execution_add_observer(ex, observer) < 0)
        return fail("cannot read the slaves", NULL);
    for (c = 0; c < n_columns; c++) {
        if (locate(ex, slaves, n_slaves, argv[5 + c], &slave[c], &reference[c]))
            return fail("libcosim does not see the Real variable", argv[5 + c]);
        if (cosim_observer_start_observing(observer, slave[c], COSIM_REAL, reference[c]) < 0)
            return fail("cannot observe", argv[5 + c]);
    }
    if (cosim_execution_step(ex, steps) < 0)
        return fail("the simulation failed", NULL);
    out = fopen(argv[4], "w");
    if (out == NULL)
        return fail("cannot write", argv[4]);
    /* column by column into a (steps + 1) x n_columns table: keep every column's samples */
    {
        double *table = calloc((size_t)((steps + 1) * n_columns), sizeof *table);
        if (table == NULL)
            return fail("out of memory", NULL);
        for (c = 0; c < n_columns; c++) {
            int64_t got = cosim_observer_slave_get_real_samples(observer, slave[c], reference[c], 0,
                                                                (size_t)(steps + 1), values, step_numbers, times);
            if (got != steps + 1)
                return fail("missing samples of", argv[5 + c]);
            for (k = 0; k <= steps; k++) {
                if (step_numbers[k] != k)
                    return fail("samples out of order for", argv[5 + c]);
                table[k * n_columns + c] = values[k];
            }
        }
        for (k = 0; k <= steps; k++)
            for (c = 0; c < n_columns; c++)
                fprintf(out, "%.17g%s", table[k * n_columns + c], c + 1 < n_columns ? "," : "\n");
        free(table);
    }
    fclose(out);
    cosim_execution_destroy(ex);
    return 0;
}
