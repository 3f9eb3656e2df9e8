/* libcosim_host: a C host of libcosim (the C library libcosimc that PyPI's libcosimpy ships),
 * so that an SSP of native FMUs runs in libcosim with no Python in the process at all.
 *
 *   libcosim_host [--all-cpus] SSP STEP_NS STEPS OUT COMPONENT.VARIABLE...
 *
 * loads the SSP with libcosim's fixed-step algorithm (step STEP_NS nanoseconds), runs STEPS steps
 * and writes OUT: the listed Real variables at steps 0..STEPS, in the order given, as a binary
 * table (see write_table: a 24-byte header, then little-endian float64, row-major). Exit status
 * 0 on success, 1 with a message on stderr otherwise, 2 for a usage error.
 *
 * How it reads the values: step 0 (the values after libcosim's initialisation, which happens in
 * the first step call) from a time-series observer that observes the columns during that first
 * step only; steps 1..STEPS from a last-value observer read after each single step, one
 * cosim_observer_slave_get_real call per slave for all its columns, into a table allocated
 * before the loop (a time-series observer over the whole run copied its sample map for every
 * column read, and printing 17-digit CSV cost as much again).
 *
 * The process keeps itself on the CPU it starts on (sched_setaffinity, before the execution
 * and so libcosim's worker threads exist), unless --all-cpus: the fixed-step algorithm steps
 * the slaves on a pool of hardware_concurrency() - 1 threads, and handing FMUs that step in
 * microseconds to another core and back costs more than it spreads (docs/hosts/libcosim.md).
 * libstdc++ sizes hardware_concurrency() by glibc's get_nprocs(), which counts the machine's online
 * CPUs whatever the affinity; this program defines get_nprocs() as the number of CPUs it may run on
 * (its affinity mask, as glibc 2.34 did), so that on one CPU libcosim's pool has no thread and the
 * slaves step inline; linked with -rdynamic so that the definition is the one libstdc++ finds.
 *
 * The declarations below are those of libcosimc's C API (cosim.h) that this program uses;
 * libcosimpy does not ship the header. */
#define _GNU_SOURCE /* sched_getcpu, CPU_SET, CPU_COUNT */
#include <sched.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/sysinfo.h>
#include <unistd.h>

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
cosim_observer *cosim_buffered_time_series_observer_create(size_t buffer_size);
cosim_observer *cosim_last_value_observer_create(void);
int cosim_observer_destroy(cosim_observer *observer);
int cosim_execution_add_observer(cosim_execution *execution, cosim_observer *observer);
int cosim_observer_start_observing(cosim_observer *observer, int slave, int type, uint32_t reference);
int cosim_observer_stop_observing(cosim_observer *observer, int slave, int type, uint32_t reference);
int cosim_execution_step(cosim_execution *execution, size_t steps);
int64_t cosim_observer_slave_get_real_samples(cosim_observer *observer, int slave, uint32_t reference,
                                              int64_t from_step, size_t count, double values[],
                                              int64_t steps[], int64_t times[]);
int cosim_observer_slave_get_real(cosim_observer *observer, int slave, const uint32_t variables[], size_t count,
                                  double values[]);
const char *cosim_last_error_message(void);
int cosim_log_setup_simple_console_logging(void);
void cosim_log_set_output_level(int level);

#define COSIM_REAL 0
#define COSIM_LOG_WARNING 3

/* OUT's header: 8 bytes "OGTABLE1", then rows and columns as little-endian uint64 */
#define TABLE_MAGIC "OGTABLE1"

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

/* The CPUs this process may run on (see the top of the file): what libstdc++'s
 * hardware_concurrency(), and so libcosim's worker pool, is sized by. */
int get_nprocs(void)
{
    cpu_set_t set;
    long online;
    if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0)
        return CPU_COUNT(&set);
    online = sysconf(_SC_NPROCESSORS_ONLN);
    return online > 0 ? (int)online : 1;
}

/* keep this process (and the threads it starts from now on) on the CPU it runs on; 0 on success */
static int stay_on_this_cpu(void)
{
    cpu_set_t set;
    int cpu = sched_getcpu();
    if (cpu < 0)
        return -1;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    return sched_setaffinity(0, sizeof set, &set);
}

static void put_u64_le(unsigned char *out, uint64_t value)
{
    int i;
    for (i = 0; i < 8; i++)
        out[i] = (unsigned char)(value >> (8 * i));
}

/* OUT: header (TABLE_MAGIC, rows, columns), then rows x columns float64, row-major, little-endian */
static int write_table(const char *path, const double *table, uint64_t rows, uint64_t columns)
{
    unsigned char header[24];
    FILE *out;
    size_t n = (size_t)(rows * columns);
    int ok;
    memcpy(header, TABLE_MAGIC, 8);
    put_u64_le(header + 8, rows);
    put_u64_le(header + 16, columns);
    out = fopen(path, "wb");
    if (out == NULL)
        return -1;
    ok = fwrite(header, 1, sizeof header, out) == sizeof header && fwrite(table, sizeof *table, n, out) == n;
    return (fclose(out) == 0 && ok) ? 0 : -1;
}

/* the columns of one slave: one cosim_observer_slave_get_real call reads them all */
typedef struct {
    int slave;
    size_t count;
    uint32_t *references;
    int *columns; /* their positions in a row of the table */
} slave_group;

int main(int argc, char **argv)
{
    cosim_execution *ex;
    cosim_observer *first, *last;
    cosim_slave_info *slaves;
    slave_group *groups;
    int n_slaves, n_groups = 0, n_columns, c, g, *slave, arg = 1, pin = 1;
    uint32_t *reference;
    long long steps, step_ns, k;
    double *table, *values;
    const uint16_t probe = 1;
    if (argc > 1 && !strcmp(argv[1], "--all-cpus")) {
        pin = 0;
        arg = 2;
    }
    if (argc - arg < 5) {
        fprintf(stderr, "usage: libcosim_host [--all-cpus] SSP STEP_NS STEPS OUT COMPONENT.VARIABLE...\n");
        return 2;
    }
    if (*(const unsigned char *)&probe != 1) {
        fprintf(stderr, "libcosim_host: OUT holds little-endian doubles; this machine is big-endian\n");
        return 1;
    }
    step_ns = atoll(argv[arg + 1]);
    steps = atoll(argv[arg + 2]);
    n_columns = argc - arg - 4;
    if (step_ns <= 0 || steps <= 0) {
        fprintf(stderr, "libcosim_host: STEP_NS and STEPS must be positive integers, got %s and %s\n", argv[arg + 1],
                argv[arg + 2]);
        return 2;
    }
    if (pin && stay_on_this_cpu() != 0)
        fprintf(stderr, "libcosim_host: warning: cannot keep the process on one CPU; running on all\n");
    cosim_log_setup_simple_console_logging();
    cosim_log_set_output_level(COSIM_LOG_WARNING);
    ex = cosim_ssp_fixed_step_execution_create(argv[arg], false, 0, step_ns);
    if (ex == NULL)
        return fail("cannot load the SSP", argv[arg]);
    n_slaves = cosim_execution_get_num_slaves(ex);
    slaves = calloc((size_t)(n_slaves > 0 ? n_slaves : 1), sizeof *slaves);
    groups = calloc((size_t)n_columns, sizeof *groups);
    slave = calloc((size_t)n_columns, sizeof *slave);
    reference = calloc((size_t)n_columns, sizeof *reference);
    values = calloc((size_t)n_columns, sizeof *values);
    table = calloc((size_t)(steps + 1) * (size_t)n_columns, sizeof *table);
    first = cosim_buffered_time_series_observer_create(2);
    last = cosim_last_value_observer_create();
    if (!slaves || !groups || !slave || !reference || !values || !table || first == NULL || last == NULL)
        return fail("out of memory", NULL);
    if (cosim_execution_get_slave_infos(ex, slaves, (size_t)n_slaves) < 0 || cosim_execution_add_observer(ex, first) < 0
        || cosim_execution_add_observer(ex, last) < 0)
        return fail("cannot read the slaves", NULL);
    for (c = 0; c < n_columns; c++) {
        if (locate(ex, slaves, n_slaves, argv[arg + 4 + c], &slave[c], &reference[c]))
            return fail("libcosim does not see the Real variable", argv[arg + 4 + c]);
        if (cosim_observer_start_observing(first, slave[c], COSIM_REAL, reference[c]) < 0)
            return fail("cannot observe", argv[arg + 4 + c]);
        for (g = 0; g < n_groups && groups[g].slave != slave[c]; g++)
            ;
        if (g == n_groups) {
            groups[g].slave = slave[c];
            groups[g].references = calloc((size_t)n_columns, sizeof *groups[g].references);
            groups[g].columns = calloc((size_t)n_columns, sizeof *groups[g].columns);
            if (!groups[g].references || !groups[g].columns)
                return fail("out of memory", NULL);
            n_groups++;
        }
        groups[g].references[groups[g].count] = reference[c];
        groups[g].columns[groups[g].count++] = c;
    }
    for (k = 1; k <= steps; k++) {
        double *row = table + (size_t)k * (size_t)n_columns;
        if (cosim_execution_step(ex, 1) < 0) {
            char at[64];
            snprintf(at, sizeof at, "in step %lld of %lld", k, steps);
            return fail("the simulation failed", at);
        }
        for (g = 0; g < n_groups; g++) {
            size_t i;
            if (cosim_observer_slave_get_real(last, groups[g].slave, groups[g].references, groups[g].count, values) < 0)
                return fail("cannot read the last values", NULL);
            for (i = 0; i < groups[g].count; i++)
                row[groups[g].columns[i]] = values[i];
        }
        if (k == 1) { /* step 0 from the first observer, which then observes nothing more */
            for (c = 0; c < n_columns; c++) {
                int64_t step_number = -1, time_ns;
                if (cosim_observer_slave_get_real_samples(first, slave[c], reference[c], 0, 1, &table[c], &step_number,
                                                          &time_ns) != 1 || step_number != 0)
                    return fail("no initial sample of", argv[arg + 4 + c]);
                if (cosim_observer_stop_observing(first, slave[c], COSIM_REAL, reference[c]) < 0)
                    return fail("cannot stop observing", argv[arg + 4 + c]);
            }
        }
    }
    if (write_table(argv[arg + 3], table, (uint64_t)steps + 1, (uint64_t)n_columns) != 0)
        return fail("cannot write", argv[arg + 3]);
    cosim_execution_destroy(ex);
    cosim_observer_destroy(first);
    cosim_observer_destroy(last);
    return 0;
}
