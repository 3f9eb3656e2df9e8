/*
 * fmi3_host.c -- a small FMI 3.0 co-simulation host for the FMI 3 layer's tests, compiled for
 * x86_64-linux (optionally with -fsanitize=address,undefined) and for x86_64-windows (mingw-w64, run under
 * wine64).
 *
 *   fmi3_host run <library> <token> <resource-path> <steps> <h> [p:vr=value ...] [i:vr=value ...] [o:vr ...]
 *       instantiate, set the Float64 parameters p, initialise, then at each of `steps` steps set the
 *       inputs i, do one step of h seconds and print the outputs o, one line per communication point
 *       ("%.17g" values separated by spaces; the first line is the initial point).
 *   fmi3_host misuse <library> <token> <resource-path> <bad-parameter vr> <bad value> <input vr> <output vr>
 *                    <time vr>
 *       call the entry points wrongly and print one line "<case> <status>" per call, then the
 *       messages the FMU logged ("log <status> <message>").
 *
 * Exit code 0 when the library loaded and every call returned (a crash or a sanitizer report is
 * what the tests look for), 2 for a usage error.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3FunctionTypes.h"
#include "host_util.h"

static struct {
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3InstantiateModelExchangeTYPE *instantiate_me;
    fmi3FreeInstanceTYPE *free_instance;
    fmi3EnterInitializationModeTYPE *enter;
    fmi3ExitInitializationModeTYPE *exit_init;
    fmi3TerminateTYPE *terminate;
    fmi3ResetTYPE *reset;
    fmi3SetFloat64TYPE *set_float64;
    fmi3GetFloat64TYPE *get_float64;
    fmi3SetInt32TYPE *set_int32;
    fmi3GetStringTYPE *get_string;
    fmi3SetStringTYPE *set_string;
    fmi3GetUInt8TYPE *get_uint8;
    fmi3DoStepTYPE *do_step;
    fmi3SetDebugLoggingTYPE *set_debug_logging;
    fmi3GetFMUStateTYPE *get_state;
    fmi3EnterEventModeTYPE *enter_event_mode;
    fmi3EnterStepModeTYPE *enter_step_mode;
    fmi3GetClockTYPE *get_clock;
} F;

static char logged[64][1100];
static int n_logged;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message)
{
    (void)env;
    (void)category;
    if (n_logged < 64) {
        snprintf(logged[n_logged++], sizeof logged[0], "log %d %s", (int)status, message);
    }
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
    LOAD(instantiate, "fmi3InstantiateCoSimulation")
    LOAD(instantiate_me, "fmi3InstantiateModelExchange")
    LOAD(free_instance, "fmi3FreeInstance")
    LOAD(enter, "fmi3EnterInitializationMode")
    LOAD(exit_init, "fmi3ExitInitializationMode")
    LOAD(terminate, "fmi3Terminate")
    LOAD(reset, "fmi3Reset")
    LOAD(set_float64, "fmi3SetFloat64")
    LOAD(get_float64, "fmi3GetFloat64")
    LOAD(set_int32, "fmi3SetInt32")
    LOAD(get_string, "fmi3GetString")
    LOAD(set_string, "fmi3SetString")
    LOAD(get_uint8, "fmi3GetUInt8")
    LOAD(do_step, "fmi3DoStep")
    LOAD(set_debug_logging, "fmi3SetDebugLogging")
    LOAD(get_state, "fmi3GetFMUState")
    LOAD(enter_event_mode, "fmi3EnterEventMode")
    LOAD(enter_step_mode, "fmi3EnterStepMode")
    LOAD(get_clock, "fmi3GetClock")
#undef LOAD
    return 1;
}

static void print_log(void)
{
    int i;
    for (i = 0; i < n_logged; i++) {
        printf("%s\n", logged[i]);
    }
    n_logged = 0;
}

static fmi3Instance instantiate(const char *name, const char *token, const char *resources)
{
    return F.instantiate(name, token, resources, fmi3False, fmi3True, fmi3False, fmi3False, NULL, 0, NULL, logger,
                         NULL);
}

static fmi3Boolean event, terminate_flag, early;
static fmi3Float64 last_time;

static fmi3Status step(fmi3Instance c, double t, double h)
{
    return F.do_step(c, t, h, fmi3True, &event, &terminate_flag, &early, &last_time);
}

static int run(int argc, char **argv)
{
    HostVariables v;
    double out[HOST_MAX_VARIABLES];
    size_t j;
    int steps, k;
    double h;
    fmi3Instance c;
    if (argc < 7 || !host_read_variables(7, argc, argv, "pio", &v)) {
        return 2;
    }
    steps = atoi(argv[5]);
    h = atof(argv[6]);
    c = instantiate("host", argv[3], argv[4]);
    if (c == NULL) {
        print_log();
        return 1;
    }
    if (F.set_float64(c, v.parameter, v.parameters, v.parameter_value, v.parameters) != fmi3OK || F.enter(c, fmi3False, 0.0, 0.0, fmi3False, 0.0) != fmi3OK ||
        F.exit_init(c) != fmi3OK) {
        print_log();
        F.free_instance(c);
        return 1;
    }
    for (k = 0; k <= steps; k++) {
        if (k > 0) {
            if (F.set_float64(c, v.input, v.inputs, v.input_value, v.inputs) != fmi3OK ||
                step(c, (k - 1) * h, h) != fmi3OK) {
                print_log();
                F.free_instance(c);
                return 1;
            }
        }
        if (F.get_float64(c, v.output, v.outputs, out, v.outputs) != fmi3OK) {
            print_log();
            F.free_instance(c);
            return 1;
        }
        for (j = 0; j < v.outputs; j++) {
            printf(j + 1 < v.outputs ? "%.17g " : "%.17g\n", out[j]);
        }
    }
    F.terminate(c);
    F.free_instance(c);
    return 0;
}

#define CASE(name, call) printf("%s %d\n", name, (int)(call))

static int misuse(int argc, char **argv)
{
    const char *token, *resources;
    fmi3ValueReference bad_vr, input_vr, output_vr, time_vr, unknown = 100000, vrs[2];
    double bad_value, values[2] = {1.0, 2.0};
    fmi3Int32 integer = 0;
    fmi3UInt8 byte = 0;
    fmi3Clock clock = fmi3False;
    fmi3String string = NULL;
    fmi3Instance c;
    const char *categories[1] = {"noSuchCategory"};
    if (argc < 10) {
        return 2;
    }
    token = argv[3];
    resources = argv[4];
    bad_vr = (fmi3ValueReference)atoi(argv[5]);
    bad_value = atof(argv[6]);
    input_vr = (fmi3ValueReference)atoi(argv[7]);
    output_vr = (fmi3ValueReference)atoi(argv[8]);
    time_vr = (fmi3ValueReference)atoi(argv[9]);

    /* instantiation */
    CASE("instantiate_wrong_token", instantiate("host", "{nope}", resources) == NULL);
    CASE("instantiate_null_name", instantiate(NULL, token, resources) == NULL);
    CASE("instantiate_null_token_no_logger",
         F.instantiate("host", NULL, resources, 0, 1, 0, 0, NULL, 0, NULL, NULL, NULL) == NULL);
    CASE("instantiate_event_mode", F.instantiate("host", token, resources, 0, 1, 1, 0, NULL, 0, NULL, logger, NULL) == NULL);
    CASE("instantiate_null_intermediate",
         F.instantiate("host", token, resources, 0, 1, 0, 0, NULL, 3, NULL, logger, NULL) == NULL);
    CASE("instantiate_model_exchange", F.instantiate_me("host", token, resources, 0, 1, NULL, logger) == NULL);

    /* a NULL instance everywhere */
    CASE("null_instance_enter", F.enter(NULL, 0, 0.0, 0.0, 0, 0.0));
    CASE("null_instance_get_float64", F.get_float64(NULL, vrs, 1, values, 1));
    CASE("null_instance_do_step", step(NULL, 0.0, 1e-3));
    CASE("null_instance_reset", F.reset(NULL));
    F.free_instance(NULL);

    c = instantiate("host", token, resources);
    CASE("instantiated", c != NULL);
    if (c == NULL) {
        print_log();
        return 1;
    }
    /* wrong state */
    CASE("do_step_before_initialization", step(c, 0.0, 1e-3));
    vrs[0] = output_vr;
    CASE("get_float64_before_initialization", F.get_float64(c, vrs, 1, values, 1));
    CASE("exit_without_enter", F.exit_init(c));
    CASE("terminate_before_initialization", F.terminate(c));
    /* arguments */
    CASE("set_float64_null_vr", F.set_float64(c, NULL, 1, values, 1));
    vrs[0] = input_vr;
    CASE("set_float64_null_values", F.set_float64(c, vrs, 1, NULL, 1));
    CASE("set_float64_zero_count_null_arrays", F.set_float64(c, NULL, 0, NULL, 0));
    CASE("set_float64_wrong_value_count", F.set_float64(c, vrs, 1, values, 2));
    vrs[0] = unknown;
    CASE("set_float64_unknown_vr", F.set_float64(c, vrs, 1, values, 1));
    vrs[0] = output_vr;
    CASE("set_float64_output", F.set_float64(c, vrs, 1, values, 1));
    vrs[0] = input_vr;
    CASE("set_int32_on_float64", F.set_int32(c, vrs, 1, &integer, 1));
    CASE("get_string_on_float64", F.get_string(c, vrs, 1, &string, 1));
    CASE("set_string_null_value", F.set_string(c, vrs, 1, &string, 1));
    CASE("debug_logging_unknown_category", F.set_debug_logging(c, 1, 1, categories));
    CASE("debug_logging_null_categories", F.set_debug_logging(c, 1, 1, NULL));
    CASE("enter_stop_before_start", F.enter(c, 0, 0.0, 1.0, 1, 0.5));
    CASE("get_fmu_state_null", F.get_state(c, NULL));
    CASE("enter_event_mode", F.enter_event_mode(c));

    /* a good initialisation, then bad steps */
    CASE("enter", F.enter(c, 0, 0.0, 0.0, 0, 0.0));
    CASE("exit", F.exit_init(c));
    vrs[0] = output_vr;
    CASE("get_float64_null_values", F.get_float64(c, vrs, 1, NULL, 1));
    vrs[0] = unknown;
    CASE("get_float64_unknown_vr", F.get_float64(c, vrs, 1, values, 1));
    vrs[0] = input_vr;
    CASE("get_uint8_on_float64", F.get_uint8(c, vrs, 1, &byte, 1));
    CASE("get_clock_on_float64", F.get_clock(c, vrs, 1, &clock));
    vrs[0] = bad_vr;
    CASE("set_fixed_parameter_in_step_mode", F.set_float64(c, vrs, 1, &bad_value, 1));
    CASE("enter_step_mode", F.enter_step_mode(c));
    CASE("do_step_zero", step(c, 0.0, 0.0));
    CASE("do_step_negative", step(c, 0.0, -1e-3));
    CASE("do_step_nan", step(c, 0.0, NAN));
    CASE("do_step_infinite", step(c, 0.0, INFINITY));
    CASE("do_step_wrong_time", step(c, 0.5, 2.5e-3));
    CASE("do_step_null_outputs", F.do_step(c, 0.0, 2.5e-3, fmi3True, NULL, NULL, NULL, NULL));
    CASE("do_step_good", step(c, 0.0, 2.5e-3));
    printf("last_successful_time_value %.17g\n", last_time);
    vrs[0] = time_vr;
    CASE("get_time", F.get_float64(c, vrs, 1, values, 1));
    printf("time_value %.17g\n", values[0]);
    CASE("set_time", F.set_float64(c, vrs, 1, values, 1));
    CASE("enter_twice", F.enter(c, 0, 0.0, 0.0, 0, 0.0));

    /* a bad parameter: initialisation fails, every step is refused */
    CASE("reset", F.reset(c));
    vrs[0] = bad_vr;
    CASE("set_bad_parameter", F.set_float64(c, vrs, 1, &bad_value, 1));
    CASE("enter_with_bad_parameter", F.enter(c, 0, 0.0, 0.0, 0, 0.0));
    CASE("exit_with_bad_parameter", F.exit_init(c));
    CASE("do_step_after_failed_initialization", step(c, 0.0, 2.5e-3));
    vrs[0] = output_vr;
    CASE("get_float64_after_failed_initialization", F.get_float64(c, vrs, 1, values, 1));
    CASE("terminate_after_failure", F.terminate(c));
    F.free_instance(c);
    print_log();
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 3 || !load(argv[2])) {
        fprintf(stderr, "usage: fmi3_host run|misuse <library> <token> <resource-path> ...\n");
        return 2;
    }
    if (strcmp(argv[1], "run") == 0) {
        return run(argc, argv);
    }
    if (strcmp(argv[1], "misuse") == 0) {
        return misuse(argc, argv);
    }
    return 2;
}
