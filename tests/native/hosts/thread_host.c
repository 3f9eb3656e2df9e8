/*
 * thread_host.c -- two instances of one native FMI 2.0 FMU, each stepped in its own thread at the
 * same time, for tests/native/conformance/test_threads.py (built with -fsanitize=thread together
 * with the FMU's sources: ThreadSanitizer then reports any memory that the two instances share and write,
 * e.g. a function-static cache).
 *
 *   thread_host <library> <guid> <resource-uri> <steps> <h> [i:vr=value ...] [o:vr ...]
 *       each thread instantiates, initialises (start values), then at each of `steps` steps sets
 *       the inputs i, does one step of h seconds and reads the outputs o; a barrier starts both
 *       threads' instantiation and initialisation together. Prints one line per thread: the
 *       status of the first failed call (0 when all succeeded) and the last outputs ("%.17g").
 *
 * Exit code 0 when both threads ran every call with fmi2OK and printed equal outputs, 1 if not,
 * 2 for a usage error.
 */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "host_util.h"

static struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *free_instance;
    fmi2SetupExperimentTYPE *setup;
    fmi2EnterInitializationModeTYPE *enter;
    fmi2ExitInitializationModeTYPE *exit_init;
    fmi2TerminateTYPE *terminate;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2DoStepTYPE *do_step;
} F;

/* read-only once the threads run */
static const char *guid, *resources;
static int steps;
static double h;
static HostVariables vars; /* the inputs i and outputs o */
static pthread_barrier_t start_together;

typedef struct {
    const char *name;
    int status;
    double out[HOST_MAX_VARIABLES];
    char text[4096];
} Run;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    (void)env;
    (void)name;
    (void)status;
    (void)category;
    (void)message; /* nothing is logged on the good path; the status says enough */
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

static void *run(void *arg)
{
    Run *r = arg;
    fmi2Component c;
    int k;
    pthread_barrier_wait(&start_together);
    c = F.instantiate(r->name, fmi2CoSimulation, guid, resources, &CALLBACKS, fmi2False, fmi2False);
    if (c == NULL) {
        r->status = 99;
        return NULL;
    }
    r->status = F.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    if (r->status == fmi2OK) r->status = F.enter(c);
    if (r->status == fmi2OK) r->status = F.exit_init(c);
    for (k = 0; k < steps && r->status == fmi2OK; k++) {
        r->status = F.set_real(c, vars.input, vars.inputs, vars.input_value);
        if (r->status == fmi2OK) r->status = F.do_step(c, k * h, h, fmi2True);
        if (r->status == fmi2OK) r->status = F.get_real(c, vars.output, vars.outputs, r->out);
    }
    if (r->status == fmi2OK) r->status = F.terminate(c);
    F.free_instance(c);
    return NULL;
}

static int load(const char *path)
{
    HostLibrary lib = host_load(path);
    if (lib == NULL) {
        return 0;
    }
#define LOAD(field, name)                       \
    if (!HOST_BIND(lib, path, F.field, name)) { \
        return 0;                               \
    }
    LOAD(instantiate, "fmi2Instantiate")
    LOAD(free_instance, "fmi2FreeInstance")
    LOAD(setup, "fmi2SetupExperiment")
    LOAD(enter, "fmi2EnterInitializationMode")
    LOAD(exit_init, "fmi2ExitInitializationMode")
    LOAD(terminate, "fmi2Terminate")
    LOAD(set_real, "fmi2SetReal")
    LOAD(get_real, "fmi2GetReal")
    LOAD(do_step, "fmi2DoStep")
#undef LOAD
    return 1;
}

static void describe(Run *r)
{
    size_t j, used = 0;
    used += (size_t)snprintf(r->text, sizeof r->text, "%s %d", r->name, r->status);
    for (j = 0; j < vars.outputs && used < sizeof r->text; j++) {
        used += (size_t)snprintf(r->text + used, sizeof r->text - used, " %.17g", r->out[j]);
    }
}

int main(int argc, char **argv)
{
    Run runs[2] = {{"first", 0, {0}, ""}, {"second", 0, {0}, ""}};
    pthread_t threads[2];
    int i;
    if (argc < 6 || !load(argv[1]) || !host_read_variables(6, argc, argv, "io", &vars)) {
        fprintf(stderr, "usage: thread_host <library> <guid> <resource-uri> <steps> <h> [i:vr=value ...] [o:vr ...]\n");
        return 2;
    }
    guid = argv[2];
    resources = argv[3];
    steps = atoi(argv[4]);
    h = atof(argv[5]);
    pthread_barrier_init(&start_together, NULL, 2);
    for (i = 0; i < 2; i++) {
        pthread_create(&threads[i], NULL, run, &runs[i]);
    }
    for (i = 0; i < 2; i++) {
        pthread_join(threads[i], NULL);
        describe(&runs[i]);
        printf("%s\n", runs[i].text);
    }
    pthread_barrier_destroy(&start_together);
    return runs[0].status == 0 && runs[1].status == 0 &&
                   strcmp(strchr(runs[0].text, ' '), strchr(runs[1].text, ' ')) == 0
               ? 0
               : 1;
}
