/*
 * plan_host.c -- a C host of a closed loop of FMI 2.0 co-simulation FMUs: no Python in the process.
 *
 *   plan_host <plan-file>
 *   plan_host --together <plan-file>
 *
 * The plan file (written by tests/fmus/test_c_host.py from our master's own plan) has one record a
 * line, numbers in "%.17g", names without spaces:
 *
 *   fmus N                                       then N lines, in the master's step order:
 *   fmu <library> <guid> <resource-uri> <name>
 *   experiment <t0> <stop> <h> <steps> <width>   the grid t_k = t0 + k*h, the value cache's width
 *   params <n>  then n lines, once per FMU in the same order: its start values, in the order to set them
 *   real|integer|boolean|string <vr> <value>
 *   first <n>  then n operation lines            the exchange of the first communication point
 *   plan <n>   then n operation lines            the exchange of every later one
 *   op read|write <fmu> <count> <vr>... <slot>...
 *
 * It makes the master's calls in the master's order (orchestration/master.py): per FMU
 * fmi2Instantiate (loggingOn), its start values, fmi2SetupExperiment(t0, stop), enter and exit
 * initialisation; then the steps with orchestration/c/plan_loop.c, the master's own C loop; then
 * fmi2Terminate and fmi2FreeInstance of each. It prints every row (time, then the cache) in
 * "%.17g", and the messages the FMUs logged on stderr. Exit code 0 on success, 1 when a call
 * failed or an FMU logged an error, 2 for a bad plan.
 *
 * --together: only instantiate the plan's FMUs, all at the same moment, each on a thread of its
 * own (a barrier), then free them; prints "instance <name> ok" or "... NULL" for each.
 */
#define _POSIX_C_SOURCE 200809L /* pthread barriers */
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "../native/hosts/host_util.h"
#include "plan_loop.c"

#define MAX_FMUS 8
#define MAX_OPS 64
#define MAX_WIDTH 256
#define TEXT 4096

typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2TerminateTYPE *terminate;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2SetBooleanTYPE *set_boolean;
    fmi2SetStringTYPE *set_string;
    fmi2DoStepTYPE *do_step;
    fmi2Component instance;
    char library[TEXT], guid[256], resources[TEXT], name[64];
} Fmu;

static Fmu fmus[MAX_FMUS];
static int n_fmus, errors_logged;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    va_list args;
    (void)env;
    (void)category;
    fprintf(stderr, "log %s %d ", name != NULL ? name : "?", (int)status);
    va_start(args, message);
    vfprintf(stderr, message, args);
    va_end(args);
    fputc('\n', stderr);
    if (status >= fmi2Error)
        errors_logged++;
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

static int load(Fmu *f)
{
    HostLibrary lib = host_load(f->library);
    if (lib == NULL) {
        return 0;
    }
#define LOAD(field, name)                                \
    if (!HOST_BIND(lib, f->library, f->field, name)) { \
        return 0;                                        \
    }
    LOAD(instantiate, "fmi2Instantiate")
    LOAD(free_instance, "fmi2FreeInstance")
    LOAD(setup, "fmi2SetupExperiment")
    LOAD(enter, "fmi2EnterInitializationMode")
    LOAD(exit_init, "fmi2ExitInitializationMode")
    LOAD(terminate, "fmi2Terminate")
    LOAD(set_real, "fmi2SetReal")
    LOAD(get_real, "fmi2GetReal")
    LOAD(set_integer, "fmi2SetInteger")
    LOAD(set_boolean, "fmi2SetBoolean")
    LOAD(set_string, "fmi2SetString")
    LOAD(do_step, "fmi2DoStep")
#undef LOAD
    return 1;
}

/* one start-value line: set it on the instantiated FMU f; its status, -1 for a bad line */
static int set_param(FILE *in, const Fmu *f)
{
    unsigned vr;
    char kind[16], value[TEXT];
    if (fscanf(in, " %15s %u %4095s", kind, &vr, value) != 3)
        return -1;
    if (strcmp(kind, "real") == 0) {
        const fmi2Real v = strtod(value, NULL);
        return f->set_real(f->instance, &vr, 1, &v);
    }
    if (strcmp(kind, "integer") == 0) {
        const fmi2Integer v = atoi(value);
        return f->set_integer(f->instance, &vr, 1, &v);
    }
    if (strcmp(kind, "boolean") == 0) {
        const fmi2Boolean v = atoi(value) != 0;
        return f->set_boolean(f->instance, &vr, 1, &v);
    }
    if (strcmp(kind, "string") == 0) {
        const fmi2String v = value;
        return f->set_string(f->instance, &vr, 1, &v);
    }
    return -1;
}

/* the "fmus N" record and its N "fmu" lines, each library loaded; 0 for a bad plan */
static int read_fmus(FILE *in)
{
    int i;
    if (fscanf(in, "fmus %d", &n_fmus) != 1 || n_fmus < 1 || n_fmus > MAX_FMUS)
        return 0;
    for (i = 0; i < n_fmus; i++)
        if (fscanf(in, " fmu %4095s %255s %4095s %63s", fmus[i].library, fmus[i].guid, fmus[i].resources,
                   fmus[i].name) != 4 || !load(&fmus[i]))
            return 0;
    return 1;
}

static unsigned vrs[2][MAX_OPS][MAX_VALUES];
static int slots[2][MAX_OPS][MAX_VALUES];

/* "first n" or "plan n" and its n operations into ops[] (which = 0 or 1) */
static int read_ops(FILE *in, const char *keyword, int which, plan_op ops[], int width)
{
    char word[16], kind[16];
    int n, k, j, i, count;
    if (fscanf(in, "%15s %d", word, &n) != 2 || strcmp(word, keyword) != 0 || n < 1 || n > MAX_OPS)
        return -1;
    for (k = 0; k < n; k++) {
        if (fscanf(in, "%15s %15s %d %d", word, kind, &i, &count) != 4 || strcmp(word, "op") != 0 || i < 0 ||
            i >= n_fmus || count < 1 || count > MAX_VALUES)
            return -1;
        for (j = 0; j < count; j++)
            if (fscanf(in, "%u", &vrs[which][k][j]) != 1)
                return -1;
        for (j = 0; j < count; j++)
            if (fscanf(in, "%d", &slots[which][k][j]) != 1 || slots[which][k][j] < 0 || slots[which][k][j] >= width)
                return -1;
        ops[k].kind = strcmp(kind, "read") == 0 ? OP_READ : OP_WRITE;
        ops[k].fmi_major = 2;
        ops[k].function = ops[k].kind == OP_READ ? (fmi_function)fmus[i].get_real : (fmi_function)fmus[i].set_real;
        ops[k].instance = fmus[i].instance;
        ops[k].count = count;
        ops[k].vrs = vrs[which][k];
        ops[k].slots = slots[which][k];
    }
    return n;
}

static int run(FILE *in)
{
    static plan_op first[MAX_OPS], plan[MAX_OPS];
    double t0, stop, h, cache[MAX_WIDTH], *rows;
    int i, k, j, steps, width, n_first, n_plan, n_params, versions[MAX_FMUS], status;
    fmi_function step_functions[MAX_FMUS];
    void *instances[MAX_FMUS];
    plan_result result;
    if (!read_fmus(in))
        return 2;
    if (fscanf(in, " experiment %lf %lf %lf %d %d", &t0, &stop, &h, &steps, &width) != 5 || steps < 1 ||
        width < 1 || width > MAX_WIDTH)
        return 2;
    for (i = 0; i < n_fmus; i++) { /* instantiated and initialised one after the other, as the master does */
        Fmu *f = &fmus[i];
        if (fscanf(in, " params %d", &n_params) != 1 || n_params < 0)
            return 2;
        f->instance = f->instantiate(f->name, fmi2CoSimulation, f->guid, f->resources, &CALLBACKS, fmi2False, fmi2True);
        if (f->instance == NULL)
            return 1;
        for (k = 0; k < n_params; k++) {
            status = set_param(in, f);
            if (status != fmi2OK)
                return status < 0 ? 2 : 1;
        }
        if (f->setup(f->instance, fmi2False, 0.0, t0, fmi2True, stop) > fmi2Warning ||
            f->enter(f->instance) > fmi2Warning || f->exit_init(f->instance) > fmi2Warning || errors_logged)
            return 1;
        versions[i] = 2;
        step_functions[i] = (fmi_function)f->do_step;
        instances[i] = f->instance;
    }
    n_first = read_ops(in, "first", 0, first, width);
    n_plan = read_ops(in, "plan", 1, plan, width);
    if (n_first < 0 || n_plan < 0)
        return 2;
    rows = malloc(sizeof(double) * (size_t)(steps + 1) * (size_t)(width + 1));
    if (rows == NULL)
        return 1;
    memset(cache, 0, sizeof cache);
    status = plan_run(first, n_first, plan, n_plan, versions, step_functions, instances, n_fmus, cache, width, rows,
                      t0, h, 0, steps, steps, 0, &result);
    for (k = 0; k < result.rows; k++)
        for (j = 0; j <= width; j++)
            printf(j < width ? "%.17g " : "%.17g\n", rows[(size_t)k * (size_t)(width + 1) + (size_t)j]);
    free(rows);
    for (i = 0; i < n_fmus; i++) {
        fmus[i].terminate(fmus[i].instance);
        fmus[i].free_instance(fmus[i].instance);
    }
    return status != 0 || errors_logged ? 1 : 0;
}

static pthread_barrier_t start_line;

static void *instantiate_at_once(void *fmu)
{
    Fmu *f = fmu;
    pthread_barrier_wait(&start_line);
    f->instance = f->instantiate(f->name, fmi2CoSimulation, f->guid, f->resources, &CALLBACKS, fmi2False, fmi2True);
    return NULL;
}

static int together(FILE *in)
{
    pthread_t threads[MAX_FMUS];
    int i, failed = 0;
    if (!read_fmus(in))
        return 2;
    pthread_barrier_init(&start_line, NULL, (unsigned)n_fmus);
    for (i = 0; i < n_fmus; i++)
        if (pthread_create(&threads[i], NULL, instantiate_at_once, &fmus[i]) != 0)
            return 1; /* the barrier waits for every thread: nothing to do but leave */
    for (i = 0; i < n_fmus; i++)
        pthread_join(threads[i], NULL);
    for (i = 0; i < n_fmus; i++) {
        printf("instance %s %s\n", fmus[i].name, fmus[i].instance != NULL ? "ok" : "NULL");
        if (fmus[i].instance == NULL)
            failed = 1;
        else
            fmus[i].free_instance(fmus[i].instance);
    }
    return failed;
}

int main(int argc, char **argv)
{
    FILE *in;
    int code, at_once = argc == 3 && strcmp(argv[1], "--together") == 0;
    if (argc != 2 && !at_once) {
        fprintf(stderr, "usage: plan_host [--together] <plan-file>\n");
        return 2;
    }
    in = fopen(argv[argc - 1], "r");
    if (in == NULL) {
        fprintf(stderr, "cannot open %s\n", argv[argc - 1]);
        return 2;
    }
    code = at_once ? together(in) : run(in);
    fclose(in);
    if (code == 2)
        fprintf(stderr, "bad plan file %s\n", argv[argc - 1]);
    return code;
}
