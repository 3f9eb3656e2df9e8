/*
 * fmu_host.c -- a small FMI 2.0 co-simulation host for the native-FMU tests, compiled for linux64
 * (optionally with -fsanitize=address,undefined) and for win64 (mingw-w64, run under wine64).
 *
 *   fmu_host run <library> <guid> <resource-uri> <steps> <h> [p:vr=value ...] [i:vr=value ...] [o:vr ...]
 *       instantiate, set the Real parameters p, initialise, then at each of `steps` steps set the
 *       inputs i, do one step of h seconds and print the outputs o, one line per communication point
 *       ("%.17g" values separated by spaces; the first line is the initial point).
 *   fmu_host misuse <library> <guid> <resource-uri> <bad-parameter vr> <bad value> <input vr> <output vr>
 *       call every entry point wrongly and print one line "<case> <status>" per call, then the
 *       messages the FMU logged ("log <status> <message>").
 *   fmu_host hostile <library> <guid> <resource-uri> <h> [i:vr ...] [p:vr ...] [n:vr ...] [o:vr ...]
 *       bad values and step sizes, each case from fmi2Reset: every Real input i and Real parameter
 *       p set to NaN, +Inf, -Inf, 1e308 and -1e308, every Integer parameter n to INT_MIN, -1 and
 *       INT_MAX (a parameter before initialisation, an input in Step Mode), then the Real outputs
 *       o read, a step of h, o read again; then steps of 0, -h, NaN, Inf and 1e9 s. One line per
 *       call, "<case> <call> <status> <outputs finite> <messages logged>", then the messages.
 *   fmu_host strings <library> <guid> <resource-uri> <vr> <value> [<value> ...]
 *       each value, from fmi2Reset, set to the String parameter vr before initialisation, then
 *       the initialisation entered and left (a controller's rst_file is read there). One line per
 *       call, "<k> <call> <status> 1 <messages logged>" (k: the value's index), then the messages.
 *
 * Exit code 0 when the library loaded and every call returned (a crash or a sanitizer report is
 * what the tests look for), 2 for a usage error.
 */
#include <limits.h>
#include <math.h>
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
    fmi2ResetTYPE *reset;
    fmi2SetRealTYPE *set_real;
    fmi2GetRealTYPE *get_real;
    fmi2SetIntegerTYPE *set_integer;
    fmi2GetIntegerTYPE *get_integer;
    fmi2GetBooleanTYPE *get_boolean;
    fmi2SetStringTYPE *set_string;
    fmi2GetStringTYPE *get_string;
    fmi2DoStepTYPE *do_step;
    fmi2SetDebugLoggingTYPE *set_debug_logging;
    fmi2GetFMUstateTYPE *get_state;
    fmi2GetRealStatusTYPE *get_real_status;
    fmi2CancelStepTYPE *cancel_step;
} F;

static char logged[64][1100];
static int n_logged;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    char text[1024];
    va_list args;
    (void)env;
    (void)name;
    (void)category;
    va_start(args, message);
    vsnprintf(text, sizeof text, message, args);
    va_end(args);
    if (n_logged < 64) {
        snprintf(logged[n_logged++], sizeof logged[0], "log %d %s", (int)status, text);
    }
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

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
    LOAD(reset, "fmi2Reset")
    LOAD(set_real, "fmi2SetReal")
    LOAD(get_real, "fmi2GetReal")
    LOAD(set_integer, "fmi2SetInteger")
    LOAD(get_integer, "fmi2GetInteger")
    LOAD(get_boolean, "fmi2GetBoolean")
    LOAD(set_string, "fmi2SetString")
    LOAD(get_string, "fmi2GetString")
    LOAD(do_step, "fmi2DoStep")
    LOAD(set_debug_logging, "fmi2SetDebugLogging")
    LOAD(get_state, "fmi2GetFMUstate")
    LOAD(get_real_status, "fmi2GetRealStatus")
    LOAD(cancel_step, "fmi2CancelStep")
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

static int run(int argc, char **argv)
{
    HostVariables v;
    double out[HOST_MAX_VARIABLES];
    size_t j;
    int steps, k;
    double h;
    fmi2Component c;
    if (argc < 7 || !host_read_variables(7, argc, argv, "pio", &v)) {
        return 2;
    }
    steps = atoi(argv[5]);
    h = atof(argv[6]);
    c = F.instantiate("host", fmi2CoSimulation, argv[3], argv[4], &CALLBACKS, fmi2False, fmi2False);
    if (c == NULL) {
        print_log();
        return 1;
    }
    if (F.set_real(c, v.parameter, v.parameters, v.parameter_value) != fmi2OK || F.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK ||
        F.enter(c) != fmi2OK || F.exit_init(c) != fmi2OK) {
        print_log();
        F.free_instance(c);
        return 1;
    }
    for (k = 0; k <= steps; k++) {
        if (k > 0) {
            if (F.set_real(c, v.input, v.inputs, v.input_value) != fmi2OK ||
                F.do_step(c, (k - 1) * h, h, fmi2True) != fmi2OK) {
                print_log();
                F.free_instance(c);
                return 1;
            }
        }
        if (F.get_real(c, v.output, v.outputs, out) != fmi2OK) {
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
    const char *guid, *resources;
    fmi2ValueReference bad_vr, input_vr, output_vr, unknown = 100000, vrs[1];
    double bad_value, value = 0.0, values[1] = {1.0};
    int integer = 0;
    fmi2String string = NULL;
    fmi2Component c;
    fmi2CallbackFunctions no_logger = CALLBACKS;
    const char *categories[1] = {"noSuchCategory"};
    if (argc < 9) {
        return 2;
    }
    guid = argv[3];
    resources = argv[4];
    bad_vr = (fmi2ValueReference)atoi(argv[5]);
    bad_value = atof(argv[6]);
    input_vr = (fmi2ValueReference)atoi(argv[7]);
    output_vr = (fmi2ValueReference)atoi(argv[8]);
    no_logger.logger = NULL;

    /* instantiation */
    CASE("instantiate_null_callbacks", F.instantiate("host", fmi2CoSimulation, guid, resources, NULL, 0, 1) == NULL);
    CASE("instantiate_wrong_guid", F.instantiate("host", fmi2CoSimulation, "{nope}", resources, &CALLBACKS, 0, 1) == NULL);
    CASE("instantiate_model_exchange", F.instantiate("host", fmi2ModelExchange, guid, resources, &CALLBACKS, 0, 1) == NULL);
    CASE("instantiate_null_name", F.instantiate(NULL, fmi2CoSimulation, guid, resources, &CALLBACKS, 0, 1) == NULL);
    CASE("instantiate_null_guid_no_logger", F.instantiate("host", fmi2CoSimulation, NULL, resources, &no_logger, 0, 1) == NULL);

    /* a NULL component everywhere */
    CASE("null_component_setup", F.setup(NULL, 0, 0.0, 0.0, 0, 0.0));
    CASE("null_component_enter", F.enter(NULL));
    CASE("null_component_get_real", F.get_real(NULL, vrs, 1, values));
    CASE("null_component_do_step", F.do_step(NULL, 0.0, 1e-3, 1));
    CASE("null_component_reset", F.reset(NULL));
    F.free_instance(NULL);

    c = F.instantiate("host", fmi2CoSimulation, guid, resources, &CALLBACKS, 0, 1);
    CASE("instantiated", c != NULL);
    if (c == NULL) {
        print_log();
        return 1;
    }
    /* wrong state */
    CASE("do_step_before_initialization", F.do_step(c, 0.0, 1e-3, 1));
    vrs[0] = output_vr;
    CASE("get_real_before_initialization", F.get_real(c, vrs, 1, values));
    CASE("exit_without_enter", F.exit_init(c));
    CASE("terminate_before_initialization", F.terminate(c));
    /* arguments */
    CASE("set_real_null_vr", F.set_real(c, NULL, 1, values));
    vrs[0] = input_vr;
    CASE("set_real_null_values", F.set_real(c, vrs, 1, NULL));
    CASE("set_real_zero_count_null_arrays", F.set_real(c, NULL, 0, NULL));
    vrs[0] = unknown;
    CASE("set_real_unknown_vr", F.set_real(c, vrs, 1, values));
    vrs[0] = output_vr;
    CASE("set_real_output", F.set_real(c, vrs, 1, values));
    vrs[0] = input_vr;
    CASE("set_integer_on_real", F.set_integer(c, vrs, 1, &integer));
    CASE("get_string_on_real", F.get_string(c, vrs, 1, &string));
    CASE("set_string_null_value", F.set_string(c, vrs, 1, &string));
    CASE("debug_logging_unknown_category", F.set_debug_logging(c, 1, 1, categories));
    CASE("debug_logging_null_categories", F.set_debug_logging(c, 1, 1, NULL));
    CASE("setup_stop_before_start", F.setup(c, 0, 0.0, 1.0, 1, 0.5));
    CASE("get_fmu_state_null", F.get_state(c, NULL));
    CASE("cancel_step", F.cancel_step(c));

    /* a good initialisation, then bad steps */
    CASE("setup", F.setup(c, 0, 0.0, 0.0, 0, 0.0));
    CASE("enter", F.enter(c));
    CASE("exit", F.exit_init(c));
    vrs[0] = output_vr;
    CASE("get_real_null_values", F.get_real(c, vrs, 1, NULL));
    vrs[0] = unknown;
    CASE("get_real_unknown_vr", F.get_real(c, vrs, 1, values));
    vrs[0] = bad_vr;
    CASE("set_fixed_parameter_in_step_mode", F.set_real(c, vrs, 1, &bad_value));
    CASE("do_step_zero", F.do_step(c, 0.0, 0.0, 1));
    CASE("do_step_negative", F.do_step(c, 0.0, -1e-3, 1));
    CASE("do_step_nan", F.do_step(c, 0.0, NAN, 1));
    CASE("do_step_infinite", F.do_step(c, 0.0, INFINITY, 1));
    CASE("do_step_wrong_time", F.do_step(c, 0.5, 2.5e-3, 1));
    CASE("do_step_good", F.do_step(c, 0.0, 2.5e-3, 1));
    CASE("last_successful_time", F.get_real_status(c, fmi2LastSuccessfulTime, &value));
    printf("last_successful_time_value %.17g\n", value);
    CASE("get_real_status_null", F.get_real_status(c, fmi2LastSuccessfulTime, NULL));
    CASE("enter_twice", F.enter(c));

    /* a bad parameter: initialisation fails, every step is refused */
    CASE("reset", F.reset(c));
    vrs[0] = bad_vr;
    CASE("set_bad_parameter", F.set_real(c, vrs, 1, &bad_value));
    CASE("setup_again", F.setup(c, 0, 0.0, 0.0, 0, 0.0));
    CASE("enter_with_bad_parameter", F.enter(c));
    CASE("exit_with_bad_parameter", F.exit_init(c));
    CASE("do_step_after_failed_initialization", F.do_step(c, 0.0, 2.5e-3, 1));
    vrs[0] = output_vr;
    CASE("get_real_after_failed_initialization", F.get_real(c, vrs, 1, values));
    CASE("terminate_after_failure", F.terminate(c));
    F.free_instance(c);
    print_log();
    return 0;
}

/* ---- hostile: bad values and step sizes, each case from a reset instance ------------------- */

static const double HOSTILE_REALS[] = {NAN, INFINITY, -INFINITY, 1e308, -1e308};
static const int HOSTILE_INTEGERS[] = {INT_MIN, -1, INT_MAX};

/* the Real outputs in `ov`, read: one line "<case> <call> <status> <finite> <messages logged>" */
static void read_outputs(const char *label, fmi2Component c, const fmi2ValueReference *ov, size_t no)
{
    double out[HOST_MAX_VARIABLES];
    int before = n_logged, finite = 1;
    size_t j;
    fmi2Status status = F.get_real(c, ov, no, out);
    for (j = 0; j < no; j++) {
        finite &= isfinite(out[j]) != 0;
    }
    printf("%s get %d %d %d\n", label, (int)status, finite, n_logged - before);
}

#define REPORTED(label, call_name, expr)                                                  \
    do {                                                                                  \
        int before_ = n_logged;                                                           \
        int status_ = (int)(expr);                                                        \
        printf("%s %s %d 1 %d\n", label, call_name, status_, n_logged - before_);         \
    } while (0)

/* reset, set up and (unless `value` goes to an input) initialise; the bad value is set where a
 * host may set it: a parameter before initialisation, an input in Step Mode; then read, step h,
 * read */
static void hostile_case(fmi2Component c, const char *label, char kind, fmi2ValueReference vr, double real,
                         int integer, double h, const fmi2ValueReference *ov, size_t no)
{
    n_logged = 0;
    F.reset(c);
    F.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    if (kind == 'p') {
        REPORTED(label, "set", F.set_real(c, &vr, 1, &real));
    } else if (kind == 'n') {
        REPORTED(label, "set", F.set_integer(c, &vr, 1, &integer));
    }
    REPORTED(label, "enter", F.enter(c));
    REPORTED(label, "exit", F.exit_init(c));
    if (kind == 'i') {
        REPORTED(label, "set", F.set_real(c, &vr, 1, &real));
    }
    read_outputs(label, c, ov, no);
    REPORTED(label, "step", F.do_step(c, 0.0, h, fmi2True));
    read_outputs(label, c, ov, no);
    print_log();
}

static int hostile(int argc, char **argv)
{
    fmi2ValueReference vars[HOST_MAX_VARIABLES], ov[HOST_MAX_VARIABLES];
    char kinds[HOST_MAX_VARIABLES], label[64];
    const double steps[] = {0.0, -2.5e-3, NAN, INFINITY, 1e9};
    size_t nv = 0, no = 0, i, j;
    double h;
    int a;
    fmi2Component c;
    if (argc < 6) {
        return 2;
    }
    h = atof(argv[5]);
    for (a = 6; a < argc && nv < HOST_MAX_VARIABLES && no < HOST_MAX_VARIABLES; a++) {
        unsigned vr;
        char kind;
        if (sscanf(argv[a], "%c:%u", &kind, &vr) != 2 || strchr("ipno", kind) == NULL) {
            fprintf(stderr, "bad argument %s\n", argv[a]);
            return 2;
        }
        if (kind == 'o') {
            ov[no++] = vr;
        } else {
            kinds[nv] = kind;
            vars[nv++] = vr;
        }
    }
    c = F.instantiate("host", fmi2CoSimulation, argv[3], argv[4], &CALLBACKS, fmi2False, fmi2False);
    if (c == NULL) {
        print_log();
        return 1;
    }
    for (i = 0; i < nv; i++) {
        size_t n = kinds[i] == 'n' ? sizeof HOSTILE_INTEGERS / sizeof HOSTILE_INTEGERS[0]
                                   : sizeof HOSTILE_REALS / sizeof HOSTILE_REALS[0];
        for (j = 0; j < n; j++) {
            if (kinds[i] == 'n') {
                snprintf(label, sizeof label, "%c:%u=%d", kinds[i], (unsigned)vars[i], HOSTILE_INTEGERS[j]);
            } else {
                snprintf(label, sizeof label, "%c:%u=%g", kinds[i], (unsigned)vars[i], HOSTILE_REALS[j]);
            }
            hostile_case(c, label, kinds[i], vars[i], HOSTILE_REALS[j % 5], HOSTILE_INTEGERS[j % 3], h, ov, no);
        }
    }
    for (j = 0; j < sizeof steps / sizeof steps[0]; j++) {
        snprintf(label, sizeof label, "h=%g", steps[j]);
        hostile_case(c, label, 's', 0, 0.0, 0, steps[j], ov, no);
    }
    F.free_instance(c);
    return 0;
}

/* ---- strings: values of a String parameter, each from a reset instance --------------------- */

static int strings(int argc, char **argv)
{
    fmi2ValueReference vr;
    unsigned number;
    char label[32];
    int a;
    fmi2Component c;
    if (argc < 7 || sscanf(argv[5], "%u", &number) != 1) {
        return 2;
    }
    vr = number;
    c = F.instantiate("host", fmi2CoSimulation, argv[3], argv[4], &CALLBACKS, fmi2False, fmi2False);
    if (c == NULL) {
        print_log();
        return 1;
    }
    for (a = 6; a < argc; a++) {
        fmi2String value = argv[a];
        n_logged = 0;
        snprintf(label, sizeof label, "%d", a - 6);
        F.reset(c);
        F.setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
        REPORTED(label, "set", F.set_string(c, &vr, 1, &value));
        REPORTED(label, "enter", F.enter(c));
        REPORTED(label, "exit", F.exit_init(c));
        print_log();
    }
    F.free_instance(c);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 3 || !load(argv[2])) {
        fprintf(stderr, "usage: fmu_host run|misuse|hostile|strings <library> <guid> <resource-uri> ...\n");
        return 2;
    }
    if (strcmp(argv[1], "run") == 0) {
        return run(argc, argv);
    }
    if (strcmp(argv[1], "misuse") == 0) {
        return misuse(argc, argv);
    }
    if (strcmp(argv[1], "hostile") == 0) {
        return hostile(argc, argv);
    }
    if (strcmp(argv[1], "strings") == 0) {
        return strings(argc, argv);
    }
    return 2;
}
