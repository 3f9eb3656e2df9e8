/*
 * fmi3_loop_host.c -- a small FMI 3.0 co-simulation master in C99 for
 * tests/native/platforms/test_aarch64.py: it steps a closed loop of several FMUs with the Jacobi
 * exchange and prints the chosen outputs.
 * Built for x86_64-linux and for aarch64-linux (zig cc), so that the same loop runs on the FMUs'
 * x86_64-linux and aarch64-linux binaries (the latter under qemu-aarch64).
 *
 *   fmi3_loop_host <steps> <h> <argument>...
 *     fmu:<library>:<token>:<resource-path>   a component (numbered 0, 1, ... in this order)
 *     f<k>:<vr>=<value>  i<k>:<vr>=<value>  s<k>:<vr>=<text>
 *                        a Float64, Int32 or String parameter of component k (set before initialisation)
 *     c:<k>:<vr>:<m>:<vr>  a connection: Float64 output vr of k into Float64 input vr of m
 *     o:<k>:<vr>           a Float64 variable of k to print
 *
 * At every communication point t_n = n h (n = 0..steps): every connection's output is read, then
 * every input set (Jacobi), the outputs are printed ("%.17g" separated by spaces, one line), then
 * every component steps by h. Exit code 0 when all went through, 1 when an FMI call failed (its
 * messages on stderr), 2 for a usage error.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3FunctionTypes.h"
#include "host_util.h"

#define MAX_COMPONENTS 4
#define MAX_ITEMS 64

typedef struct {
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3SetFloat64TYPE *set_float64;
    fmi3GetFloat64TYPE *get_float64;
    fmi3SetInt32TYPE *set_int32;
    fmi3SetStringTYPE *set_string;
    fmi3DoStepTYPE *do_step;
    fmi3TerminateTYPE *terminate;
    fmi3Instance instance;
} Component;

typedef struct {
    int from, to;
    fmi3ValueReference from_vr, to_vr;
} Connection;

static Component components[MAX_COMPONENTS];
static Connection connections[MAX_ITEMS];
static int outputs[MAX_ITEMS][2];
static int n_components, n_connections, n_outputs;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)env;
    fprintf(stderr, "log %d %s %s\n", (int)status, category, message);
}

#define BIND(lib, c, field, name) HOST_BIND(lib, library, (c)->field, name)

static int add_component(const char *spec)
{
    char text[4096], *library, *token, *resources;
    HostLibrary lib;
    Component *c = &components[n_components];
    if (n_components == MAX_COMPONENTS || strlen(spec) >= sizeof text) {
        return 0;
    }
    strcpy(text, spec + 4);
    library = strtok(text, ":");
    token = strtok(NULL, ":");
    resources = strtok(NULL, "");
    if (library == NULL || token == NULL || resources == NULL) {
        fprintf(stderr, "bad component %s\n", spec);
        return 0;
    }
    if ((lib = host_load(library)) == NULL) {
        return 0;
    }
    if (!(BIND(lib, c, instantiate, "fmi3InstantiateCoSimulation") && BIND(lib, c, free_instance, "fmi3FreeInstance")
          && BIND(lib, c, enter, "fmi3EnterInitializationMode") && BIND(lib, c, exit_init, "fmi3ExitInitializationMode")
          && BIND(lib, c, set_float64, "fmi3SetFloat64") && BIND(lib, c, get_float64, "fmi3GetFloat64")
          && BIND(lib, c, set_int32, "fmi3SetInt32") && BIND(lib, c, set_string, "fmi3SetString")
          && BIND(lib, c, do_step, "fmi3DoStep") && BIND(lib, c, terminate, "fmi3Terminate"))) {
        return 0;
    }
    c->instance = c->instantiate("loop", token, resources, fmi3False, fmi3True, fmi3False, fmi3False, NULL, 0, NULL,
                                 logger, NULL);
    n_components++;
    return c->instance != NULL;
}

static int set_parameter(const char *arg)
{
    char kind = arg[0];
    int k, used = 0;
    unsigned vr;
    if (sscanf(arg + 1, "%d:%u=%n", &k, &vr, &used) != 2 || used == 0 || k < 0 || k >= n_components) {
        return 0;
    }
    {
        Component *c = &components[k];
        fmi3ValueReference ref = vr;
        const char *value = arg + 1 + used;
        if (kind == 'f') {
            fmi3Float64 x = strtod(value, NULL);
            return c->set_float64(c->instance, &ref, 1, &x, 1) == fmi3OK;
        }
        if (kind == 'i') {
            fmi3Int32 x = (fmi3Int32)strtol(value, NULL, 10);
            return c->set_int32(c->instance, &ref, 1, &x, 1) == fmi3OK;
        }
        return kind == 's' && c->set_string(c->instance, &ref, 1, &value, 1) == fmi3OK;
    }
}

static int parse(int argc, char **argv)
{
    int a;
    for (a = 3; a < argc; a++) {
        const char *arg = argv[a];
        Connection *w = &connections[n_connections];
        unsigned fv, tv;
        if (strncmp(arg, "fmu:", 4) == 0) {
            if (!add_component(arg)) {
                return 1;
            }
        } else if (sscanf(arg, "c:%d:%u:%d:%u", &w->from, &fv, &w->to, &tv) == 4 && n_connections < MAX_ITEMS) {
            w->from_vr = fv;
            w->to_vr = tv;
            n_connections++;
        } else if (sscanf(arg, "o:%d:%d", &outputs[n_outputs][0], &outputs[n_outputs][1]) == 2 && n_outputs < MAX_ITEMS) {
            n_outputs++;
        } else if (strchr("fis", arg[0]) == NULL || !set_parameter(arg)) {
            fprintf(stderr, "bad or refused argument %s\n", arg);
            return 2;
        }
    }
    return 0;
}

static int exchange_and_print(void)
{
    fmi3Float64 values[MAX_ITEMS];
    int j;
    for (j = 0; j < n_connections; j++) {
        Component *c = &components[connections[j].from];
        if (c->get_float64(c->instance, &connections[j].from_vr, 1, &values[j], 1) != fmi3OK) {
            return 0;
        }
    }
    for (j = 0; j < n_connections; j++) {
        Component *c = &components[connections[j].to];
        if (c->set_float64(c->instance, &connections[j].to_vr, 1, &values[j], 1) != fmi3OK) {
            return 0;
        }
    }
    for (j = 0; j < n_outputs; j++) {
        Component *c = &components[outputs[j][0]];
        fmi3ValueReference vr = (fmi3ValueReference)outputs[j][1];
        fmi3Float64 x;
        if (c->get_float64(c->instance, &vr, 1, &x, 1) != fmi3OK) {
            return 0;
        }
        printf(j + 1 < n_outputs ? "%.17g " : "%.17g\n", x);
    }
    return 1;
}

int main(int argc, char **argv)
{
    int steps, n, k, status;
    double h;
    if (argc < 4 || (steps = atoi(argv[1])) < 0 || (h = strtod(argv[2], NULL)) <= 0.0) {
        fprintf(stderr, "usage: fmi3_loop_host <steps> <h> <argument>...\n");
        return 2;
    }
    if ((status = parse(argc, argv)) != 0) {
        return status;
    }
    for (k = 0; k < n_components; k++) {
        Component *c = &components[k];
        if (c->enter(c->instance, fmi3False, 0.0, 0.0, fmi3False, 0.0) != fmi3OK || c->exit_init(c->instance) != fmi3OK) {
            return 1;
        }
    }
    for (n = 0; n <= steps; n++) {
        if (!exchange_and_print()) {
            return 1;
        }
        for (k = 0; k < n_components && n < steps; k++) {
            Component *c = &components[k];
            fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
            fmi3Float64 last = 0.0;
            if (c->do_step(c->instance, n * h, h, fmi3True, &event, &terminate, &early, &last) != fmi3OK) {
                return 1;
            }
        }
    }
    for (k = 0; k < n_components; k++) {
        components[k].terminate(components[k].instance);
        components[k].free_instance(components[k].instance);
    }
    return 0;
}
