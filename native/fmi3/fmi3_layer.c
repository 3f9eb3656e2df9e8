/*
 * fmi3_layer.c -- the FMI 3.0 co-simulation layer shared by every native model.
 *
 * The FMI 3 twin of native/fmi2/fmi2_layer.c: the same model code (native/include/model.h), the
 * same variable tables (generated variables.h), the same range checks and messages, driven
 * through the FMI 3.0 API (FMI 3.0 §4, co-simulation without Event Mode):
 *
 *   fmi3InstantiateCoSimulation -> Instantiated -> fmi3EnterInitializationMode -> Initialization
 *   Mode -> fmi3ExitInitializationMode -> Step Mode (fmi3DoStep) -> fmi3Terminate -> Terminated
 *
 * Differences from the FMI 2 layer, all required by FMI 3.0:
 *   - Real variables are Float64, Integer variables Int32 (the tables are the same);
 *   - the independent variable `time` (value reference MODEL_N_VARIABLES, read-only) is added:
 *     FMI 3.0 §2.4.7.4 requires exactly one variable with causality="independent";
 *   - the logger takes no instance name and its message is plain text (no printf format);
 *   - resourcePath is a native path ending in a separator, not a URI;
 *   - every get/set passes nValues (a scalar per reference here: nValues must equal nvr).
 *
 * Every entry point checks its arguments and the state it is called in; a misuse is logged and
 * answered with fmi3Error, never a crash. Functions of capabilities this FMU does not declare
 * (Model Exchange, Scheduled Execution, Event Mode, FMU state, derivatives, clocks) log why and
 * return fmi3Error. Nothing is allocated after instantiation, and fmi3DoStep does no I/O.
 */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "model.h"

#define LOG_CAPACITY 2048
#define PATH_CAPACITY 4096
#define NAME_CAPACITY 256

/* the independent variable `time` [s], after the model's own variables */
#define TIME_VR ((fmi3ValueReference)MODEL_N_VARIABLES)

typedef enum {
    STATE_INSTANTIATED,
    STATE_INITIALIZATION,
    STATE_STEP_MODE,  /* includes a step that returned fmi3Discard (state kept) */
    STATE_FAILED,     /* initialisation or a step failed: only reads, reset and free */
    STATE_TERMINATED
} State;

typedef struct Instance {
    Model model;
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback logger;
    char name[NAME_CAPACITY];
    char resources[PATH_CAPACITY];
    State state;
    int logging_on;
    int built;               /* model_initialize succeeded on the current parameters */
    int parameters_changed;  /* a parameter was set since the last build */
    int outputs_stale;       /* an input was set since the last evaluation or step */
    double start_time;
    double time;             /* end of the last completed step (or the start time) */
    char failure[LOG_CAPACITY]; /* why the model cannot step ("" if it can) */
    char message[LOG_CAPACITY]; /* formatting buffer of model_log */
} Instance;

/* ---- the variable table, indexed by value reference ----------------------------------------- */

typedef enum { TYPE_FLOAT64, TYPE_INT32, TYPE_BOOLEAN, TYPE_STRING, TYPE_OTHER } VarType;

static const char *const TYPE_NAMES[] = {"a Float64", "an Int32", "a Boolean", "a String", "another type"};

typedef struct {
    const char *name;
    VarType type;
    int causality;
    int variability;
    size_t offset; /* of the member in ModelVariables */
    double min, max;
    const char *min_text, *max_text, *unit_text;
} VarInfo;

#define REAL_INFO(vr, name_, caus, var, start, lo, hi, lo_text, hi_text, unit) \
    [vr] = {#name_, TYPE_FLOAT64, caus, var, offsetof(ModelVariables, name_), lo, hi, lo_text, hi_text, unit},
#define INTEGER_INFO(vr, name_, caus, var, start, lo, hi, lo_text, hi_text, unit) \
    [vr] = {#name_, TYPE_INT32, caus, var, offsetof(ModelVariables, name_), lo, hi, lo_text, hi_text, unit},
#define BOOLEAN_INFO(vr, name_, caus, var, start) \
    [vr] = {#name_, TYPE_BOOLEAN, caus, var, offsetof(ModelVariables, name_), 0, 1, "0", "1", ""},
#define STRING_INFO(vr, name_, caus, var, start) \
    [vr] = {#name_, TYPE_STRING, caus, var, offsetof(ModelVariables, name_), 0, 0, "", "", ""},

static const VarInfo VARIABLES[MODEL_N_VARIABLES] = {
    MODEL_REALS(REAL_INFO) MODEL_INTEGERS(INTEGER_INFO) MODEL_BOOLEANS(BOOLEAN_INFO) MODEL_STRINGS(STRING_INFO)
};

static void set_start_values(ModelVariables *v)
{
#define REAL_START(vr, name_, caus, var, start, ...) v->name_ = start;
#define INTEGER_START(vr, name_, caus, var, start, ...) v->name_ = start;
#define BOOLEAN_START(vr, name_, caus, var, start) v->name_ = start;
#define STRING_START(vr, name_, caus, var, start) \
    strncpy(v->name_, start, MODEL_STRING_CAPACITY - 1); \
    v->name_[MODEL_STRING_CAPACITY - 1] = '\0';
    MODEL_REALS(REAL_START)
    MODEL_INTEGERS(INTEGER_START)
    MODEL_BOOLEANS(BOOLEAN_START)
    MODEL_STRINGS(STRING_START)
#undef REAL_START
#undef INTEGER_START
#undef BOOLEAN_START
#undef STRING_START
}

/* ---- logging -------------------------------------------------------------------------------- */

static const char *category_of(fmi3Status status)
{
    switch (status) {
    case fmi3Warning: return "logStatusWarning";
    case fmi3Discard: return "logStatusDiscard";
    case fmi3Error: return "logStatusError";
    case fmi3Fatal: return "logStatusFatal";
    default: return "logAll";
    }
}

/* FMI 3 messages are plain text (FMI 3.0 §2.3.1): no escaping of '%'. */
static void emit(Instance *inst, fmi3Status status, const char *text)
{
    if (inst->logger == NULL) {
        return;
    }
    if (status == fmi3OK && !inst->logging_on) {
        return; /* errors are always reported; information only when logging is on */
    }
    inst->logger(inst->environment, status, category_of(status), text);
}

static void log_formatted(Instance *inst, fmi3Status status, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static void log_formatted(Instance *inst, fmi3Status status, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vsnprintf(inst->message, sizeof inst->message, format, args);
    va_end(args);
    emit(inst, status, inst->message);
}

void model_log(const Model *m, ModelStatus status, const char *format, ...)
{
    Instance *inst = (Instance *)m->layer;
    va_list args;
    va_start(args, format);
    vsnprintf(inst->message, sizeof inst->message, format, args);
    va_end(args);
    emit(inst, status == MODEL_OK ? fmi3OK : status == MODEL_DISCARD ? fmi3Discard : fmi3Error, inst->message);
}

ModelStatus model_fail(Model *m, const char *format, ...)
{
    Instance *inst = (Instance *)m->layer;
    int n = snprintf(inst->failure, sizeof inst->failure, "%s '%s': ", MODEL_NAME, inst->name);
    va_list args;
    if (n < 0 || (size_t)n >= sizeof inst->failure) {
        return MODEL_ERROR;
    }
    va_start(args, format);
    vsnprintf(inst->failure + n, sizeof inst->failure - (size_t)n, format, args);
    va_end(args);
    return MODEL_ERROR;
}

/* ---- checks shared by the entry points ------------------------------------------------------ */

static const char *state_name(State state)
{
    switch (state) {
    case STATE_INSTANTIATED: return "Instantiated";
    case STATE_INITIALIZATION: return "Initialization Mode";
    case STATE_STEP_MODE: return "Step Mode";
    case STATE_FAILED: return "Error (a failed initialisation or step)";
    default: return "Terminated";
    }
}

/* States as bit masks, for "allowed in" tests. */
#define IN(state) (1u << (state))
#define SETUP (IN(STATE_INSTANTIATED) | IN(STATE_INITIALIZATION))
#define READABLE (IN(STATE_INITIALIZATION) | IN(STATE_STEP_MODE) | IN(STATE_FAILED) | IN(STATE_TERMINATED))

static int allowed(Instance *inst, const char *function, unsigned states)
{
    if (states & IN(inst->state)) {
        return 1;
    }
    log_formatted(inst, fmi3Error, "%s '%s': %s is not allowed in state %s", MODEL_NAME, inst->name, function,
                  state_name(inst->state));
    return 0;
}

/* The instance behind a handle, or NULL (nothing can be logged without one). */
static Instance *instance_of(fmi3Instance c)
{
    return (Instance *)c;
}

/* nvr references with nValues values: scalars only, so the counts must agree (FMI 3.0 §2.2.6.2) */
static int arrays_ok(Instance *inst, const char *function, const fmi3ValueReference vr[], size_t nvr,
                     const void *values, size_t n_values)
{
    if (nvr > 0 && (vr == NULL || values == NULL)) {
        log_formatted(inst, fmi3Error, "%s '%s': %s called with a NULL %s for %u variables", MODEL_NAME,
                      inst->name, function, vr == NULL ? "value-reference array" : "value array",
                      (unsigned)nvr);
        return 0;
    }
    if (n_values != nvr) {
        log_formatted(inst, fmi3Error, "%s '%s': %s: %u values for %u value references (every variable of this "
                      "FMU is a scalar)", MODEL_NAME, inst->name, function, (unsigned)n_values, (unsigned)nvr);
        return 0;
    }
    return 1;
}

static const VarInfo *lookup(Instance *inst, const char *function, fmi3ValueReference vr, VarType type)
{
    const VarInfo *info;
    if (vr >= MODEL_N_VARIABLES) {
        if (vr == TIME_VR) {
            log_formatted(inst, fmi3Error, "%s '%s': %s: value reference %u is time, a Float64 variable",
                          MODEL_NAME, inst->name, function, (unsigned)vr);
        } else {
            log_formatted(inst, fmi3Error, "%s '%s': %s: unknown value reference %u (this FMU has 0..%d)",
                          MODEL_NAME, inst->name, function, (unsigned)vr, MODEL_N_VARIABLES);
        }
        return NULL;
    }
    info = &VARIABLES[vr];
    if (info->type != type) {
        log_formatted(inst, fmi3Error, "%s '%s': %s: value reference %u is %s, %s variable", MODEL_NAME, inst->name,
                      function, (unsigned)vr, info->name, TYPE_NAMES[info->type]);
        return NULL;
    }
    return info;
}

/* Whether the host may set this variable now (FMI 3.0 §4.2.4, co-simulation state machine). */
static int settable(Instance *inst, const char *function, const VarInfo *info)
{
    int ok;
    if (info->causality == MODEL_OUTPUT || info->causality == MODEL_LOCAL) {
        log_formatted(inst, fmi3Error, "%s '%s': %s: %s is an output and cannot be set", MODEL_NAME, inst->name,
                      function, info->name);
        return 0;
    }
    if (inst->state == STATE_INSTANTIATED || inst->state == STATE_INITIALIZATION) {
        return 1;
    }
    ok = inst->state == STATE_STEP_MODE && (info->causality == MODEL_INPUT || info->variability == MODEL_TUNABLE);
    if (!ok) {
        log_formatted(inst, fmi3Error, "%s '%s': %s: %s cannot be set in state %s%s", MODEL_NAME, inst->name,
                      function, info->name, state_name(inst->state),
                      info->causality == MODEL_PARAMETER ? " (a fixed parameter is set before initialisation)" : "");
    }
    return ok;
}

static void mark_set(Instance *inst, const VarInfo *info)
{
    if (info->causality == MODEL_INPUT) {
        inst->outputs_stale = 1;
    } else {
        inst->parameters_changed = 1;
    }
}

/* Record a failure without the instance prefix (the Python flavour writes its range messages so). */
static void range_failure(Instance *inst, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void range_failure(Instance *inst, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vsnprintf(inst->failure, sizeof inst->failure, format, args);
    va_end(args);
}

/* The declared [min, max] check of every Float64 and Int32 parameter (same order and messages as
 * the FMI 2 layer and fmu_support.slave): the first violation fails the build. */
static int parameters_in_range(Instance *inst)
{
    size_t i;
    char text[32];
    for (i = 0; i < MODEL_N_VARIABLES; i++) {
        const VarInfo *info = &VARIABLES[i];
        const char *base = (const char *)&inst->model.v + info->offset;
        if (info->causality != MODEL_PARAMETER) {
            continue;
        }
        if (info->type == TYPE_FLOAT64) {
            double value;
            memcpy(&value, base, sizeof value);
            if (!isfinite(value)) {
                range_failure(inst, "parameter %s = %s%s must be a finite number", info->name,
                              model_repr(value, text), info->unit_text);
                return 0;
            }
            if (!(info->min <= value && value <= info->max)) {
                range_failure(inst, "parameter %s = %s%s is outside the allowed range [%s, %s]%s", info->name,
                              model_repr(value, text), info->unit_text, info->min_text, info->max_text,
                              info->unit_text);
                return 0;
            }
        } else if (info->type == TYPE_INT32) {
            int value;
            memcpy(&value, base, sizeof value);
            if (!(info->min <= value && value <= info->max)) {
                range_failure(inst, "parameter %s = %d%s is outside the allowed range [%s, %s]%s", info->name,
                              value, info->unit_text, info->min_text, info->max_text, info->unit_text);
                return 0;
            }
        }
    }
    return 1;
}

/* Check the parameters and build the model; the reason of a failure stays in inst->failure. */
static int build(Instance *inst)
{
    inst->failure[0] = '\0';
    inst->parameters_changed = 0;
    inst->built = parameters_in_range(inst) && model_initialize(&inst->model) == MODEL_OK;
    if (!inst->built && inst->failure[0] == '\0') {
        model_fail(&inst->model, "initialisation failed");
    }
    inst->outputs_stale = inst->built;
    return inst->built;
}

/* Before an output is read: rebuild after a parameter change in Initialization Mode, then
 * evaluate the feed-through outputs on the inputs set since the last evaluation. */
static void refresh_outputs(Instance *inst)
{
    if (inst->state == STATE_INITIALIZATION && inst->parameters_changed) {
        build(inst);
    }
    if (inst->outputs_stale && inst->built &&
        (inst->state == STATE_INITIALIZATION || inst->state == STATE_STEP_MODE)) {
        model_evaluate(&inst->model);
        inst->outputs_stale = 0;
    }
}

/* resourcePath is a native path with a trailing separator (FMI 3.0 §2.3.1); the model gets it
 * without the separator, like the FMI 2 layer gives it. */
static void resource_path(const char *native, char *path, size_t capacity)
{
    size_t n;
    path[0] = '\0';
    if (native == NULL) {
        return;
    }
    strncpy(path, native, capacity - 1);
    path[capacity - 1] = '\0';
    n = strlen(path);
    while (n > 1 && (path[n - 1] == '/' || path[n - 1] == '\\')) {
        path[--n] = '\0';
    }
}

/* ---- FMI 3.0 entry points: version, instantiation, life cycle -------------------------------- */

const char *fmi3GetVersion(void)
{
    return fmi3Version;
}

/* Log why an instantiation function returns NULL (no instance yet: format on the stack). */
static void refuse_instantiation(fmi3LogMessageCallback logger, fmi3InstanceEnvironment environment,
                                 const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static void refuse_instantiation(fmi3LogMessageCallback logger, fmi3InstanceEnvironment environment,
                                 const char *format, ...)
{
    char text[1024];
    va_list args;
    if (logger == NULL) {
        return;
    }
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    logger(environment, fmi3Error, "logStatusError", text);
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName, fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                         fmi3Boolean eventModeUsed, fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate)
{
    Instance *inst;
    const char *name = instanceName != NULL ? instanceName : "";
    (void)visible;
    (void)earlyReturnAllowed;  /* the FMU never returns early: allowed either way */
    (void)intermediateUpdate;  /* providesIntermediateUpdate="false": never called */
#define REFUSE(...)                                                    \
    do {                                                               \
        refuse_instantiation(logMessage, instanceEnvironment, __VA_ARGS__); \
        return NULL;                                                   \
    } while (0)
    if (instanceName == NULL || instanceName[0] == '\0') {
        REFUSE("%s: fmi3InstantiateCoSimulation needs a non-empty instance name", MODEL_NAME);
    }
    if (strlen(instanceName) >= NAME_CAPACITY) {
        REFUSE("%s: the instance name has %u bytes, at most %d are allowed", MODEL_NAME,
               (unsigned)strlen(instanceName), NAME_CAPACITY - 1);
    }
    if (instantiationToken == NULL || strcmp(instantiationToken, MODEL_TOKEN) != 0) {
        REFUSE("%s '%s': instantiation token %s does not match this binary's %s (modelDescription and binary of "
               "different builds)", MODEL_NAME, name, instantiationToken != NULL ? instantiationToken : "(NULL)",
               MODEL_TOKEN);
    }
    if (eventModeUsed) {
        REFUSE("%s '%s': eventModeUsed = true, but this FMU has no Event Mode (hasEventMode=\"false\")",
               MODEL_NAME, name);
    }
    if (nRequiredIntermediateVariables > 0 && requiredIntermediateVariables == NULL) {
        REFUSE("%s '%s': fmi3InstantiateCoSimulation called with a NULL requiredIntermediateVariables array for "
               "%u variables", MODEL_NAME, name, (unsigned)nRequiredIntermediateVariables);
    }
    if (resourcePath != NULL && strlen(resourcePath) >= PATH_CAPACITY) {
        REFUSE("%s '%s': the resource path has %u bytes, at most %d are allowed", MODEL_NAME, name,
               (unsigned)strlen(resourcePath), PATH_CAPACITY - 1);
    }
    inst = (Instance *)calloc(1, sizeof *inst);
    if (inst == NULL) {
        REFUSE("%s '%s': out of memory", MODEL_NAME, name);
    }
#undef REFUSE
    inst->environment = instanceEnvironment;
    inst->logger = logMessage;
    strncpy(inst->name, name, sizeof inst->name - 1);
    resource_path(resourcePath, inst->resources, sizeof inst->resources);
    inst->logging_on = loggingOn ? 1 : 0;
    inst->model.instance_name = inst->name;
    inst->model.resource_dir = inst->resources;
    inst->model.layer = inst;
    set_start_values(&inst->model.v);
    model_reset(&inst->model);
    inst->state = STATE_INSTANTIATED;
    inst->parameters_changed = 1;
    return inst;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName, fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage)
{
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    refuse_instantiation(logMessage, instanceEnvironment, "%s '%s': this FMU supports co-simulation only "
                         "(fmi3InstantiateModelExchange)", MODEL_NAME, instanceName != NULL ? instanceName : "");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName, fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible, fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instantiationToken;
    (void)resourcePath;
    (void)visible;
    (void)loggingOn;
    (void)clockUpdate;
    (void)lockPreemption;
    (void)unlockPreemption;
    refuse_instantiation(logMessage, instanceEnvironment, "%s '%s': this FMU supports co-simulation only "
                         "(fmi3InstantiateScheduledExecution)", MODEL_NAME, instanceName != NULL ? instanceName : "");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance)
{
    free(instance_of(instance)); /* NULL is allowed */
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    static const char *const KNOWN[] = {"logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal",
                                        "logAll"};
    Instance *inst = instance_of(instance);
    size_t i, k;
    if (inst == NULL) {
        return fmi3Error;
    }
    if (nCategories > 0 && categories == NULL) {
        log_formatted(inst, fmi3Error, "%s '%s': fmi3SetDebugLogging called with a NULL category array", MODEL_NAME,
                      inst->name);
        return fmi3Error;
    }
    for (i = 0; i < nCategories; i++) {
        int known = 0;
        for (k = 0; k < sizeof KNOWN / sizeof KNOWN[0]; k++) {
            known |= categories[i] != NULL && strcmp(categories[i], KNOWN[k]) == 0;
        }
        if (!known) {
            log_formatted(inst, fmi3Error, "%s '%s': fmi3SetDebugLogging: unknown log category %s", MODEL_NAME,
                          inst->name, categories[i] != NULL ? categories[i] : "(NULL)");
            return fmi3Error;
        }
    }
    inst->logging_on = loggingOn ? 1 : 0;
    return fmi3OK;
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64 tolerance,
                                       fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime)
{
    Instance *inst = instance_of(instance);
    (void)toleranceDefined;
    (void)tolerance;
    if (inst == NULL || !allowed(inst, "fmi3EnterInitializationMode", IN(STATE_INSTANTIATED))) {
        return fmi3Error;
    }
    if (!isfinite(startTime) || (stopTimeDefined && !(stopTime >= startTime))) {
        log_formatted(inst, fmi3Error, "%s '%s': fmi3EnterInitializationMode: start time %g s and stop time %g s "
                      "must be finite with stop >= start", MODEL_NAME, inst->name, startTime, stopTime);
        return fmi3Error;
    }
    inst->start_time = inst->time = startTime;
    inst->state = STATE_INITIALIZATION;
    /* build now, so that outputs read in Initialization Mode are the initial values; a failure is
     * reported when initialisation ends (parameters may still change) */
    build(inst);
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    Instance *inst = instance_of(instance);
    if (inst == NULL || !allowed(inst, "fmi3ExitInitializationMode", IN(STATE_INITIALIZATION))) {
        return fmi3Error;
    }
    if (!inst->built || inst->parameters_changed) {
        build(inst);
    }
    if (!inst->built) {
        inst->state = STATE_FAILED;
        emit(inst, fmi3Error, inst->failure);
        return fmi3Error;
    }
    refresh_outputs(inst);
    inst->state = STATE_STEP_MODE; /* no Event Mode (eventModeUsed is false) */
    return fmi3OK;
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    Instance *inst = instance_of(instance);
    if (inst == NULL || !allowed(inst, "fmi3Terminate", IN(STATE_STEP_MODE) | IN(STATE_FAILED))) {
        return fmi3Error;
    }
    inst->state = STATE_TERMINATED;
    return fmi3OK;
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    Instance *inst = instance_of(instance);
    if (inst == NULL) {
        return fmi3Error;
    }
    set_start_values(&inst->model.v);
    model_reset(&inst->model);
    inst->state = STATE_INSTANTIATED;
    inst->built = 0;
    inst->parameters_changed = 1;
    inst->outputs_stale = 0;
    inst->failure[0] = '\0';
    inst->start_time = inst->time = 0.0;
    return fmi3OK;
}

/* ---- variable access ------------------------------------------------------------------------ */

/* The checks every getter and setter starts with; the instance or NULL. */
static Instance *begin_access(fmi3Instance instance, const char *function, unsigned states,
                              const fmi3ValueReference vr[], size_t nvr, const void *values, size_t n_values)
{
    Instance *inst = instance_of(instance);
    if (inst == NULL || !allowed(inst, function, states) || !arrays_ok(inst, function, vr, nvr, values, n_values)) {
        return NULL;
    }
    return inst;
}

#define SETTABLE_STATES (SETUP | IN(STATE_STEP_MODE))

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 values[],
                          size_t nValues)
{
    Instance *inst = begin_access(instance, "fmi3GetFloat64", READABLE, vr, nvr, values, nValues);
    size_t i;
    if (inst == NULL) {
        return fmi3Error;
    }
    refresh_outputs(inst);
    for (i = 0; i < nvr; i++) {
        const VarInfo *info;
        if (vr[i] == TIME_VR) {
            values[i] = inst->time;
            continue;
        }
        info = lookup(inst, "fmi3GetFloat64", vr[i], TYPE_FLOAT64);
        if (info == NULL) {
            return fmi3Error;
        }
        memcpy(&values[i], (const char *)&inst->model.v + info->offset, sizeof(double));
    }
    return fmi3OK;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Int32 values[],
                        size_t nValues)
{
    Instance *inst = begin_access(instance, "fmi3GetInt32", READABLE, vr, nvr, values, nValues);
    size_t i;
    if (inst == NULL) {
        return fmi3Error;
    }
    refresh_outputs(inst);
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = lookup(inst, "fmi3GetInt32", vr[i], TYPE_INT32);
        int v;
        if (info == NULL) {
            return fmi3Error;
        }
        memcpy(&v, (const char *)&inst->model.v + info->offset, sizeof v);
        values[i] = (fmi3Int32)v;
    }
    return fmi3OK;
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Boolean values[],
                          size_t nValues)
{
    Instance *inst = begin_access(instance, "fmi3GetBoolean", READABLE, vr, nvr, values, nValues);
    size_t i;
    if (inst == NULL) {
        return fmi3Error;
    }
    refresh_outputs(inst);
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = lookup(inst, "fmi3GetBoolean", vr[i], TYPE_BOOLEAN);
        int v;
        if (info == NULL) {
            return fmi3Error;
        }
        memcpy(&v, (const char *)&inst->model.v + info->offset, sizeof v);
        values[i] = v ? fmi3True : fmi3False;
    }
    return fmi3OK;
}

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3String values[],
                         size_t nValues)
{
    Instance *inst = begin_access(instance, "fmi3GetString", READABLE, vr, nvr, values, nValues);
    size_t i;
    if (inst == NULL) {
        return fmi3Error;
    }
    refresh_outputs(inst);
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = lookup(inst, "fmi3GetString", vr[i], TYPE_STRING);
        if (info == NULL) {
            return fmi3Error;
        }
        values[i] = (const char *)&inst->model.v + info->offset;
    }
    return fmi3OK;
}

/* All or nothing: every reference is checked before any value is set. */
static int all_settable(Instance *inst, const char *function, const fmi3ValueReference vr[], size_t nvr,
                        VarType type)
{
    size_t i;
    for (i = 0; i < nvr; i++) {
        const VarInfo *info;
        if (vr[i] == TIME_VR) {
            log_formatted(inst, fmi3Error, "%s '%s': %s: time is the independent variable and cannot be set",
                          MODEL_NAME, inst->name, function);
            return 0;
        }
        info = lookup(inst, function, vr[i], type);
        if (info == NULL || !settable(inst, function, info)) {
            return 0;
        }
    }
    return 1;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t nValues)
{
    Instance *inst = begin_access(instance, "fmi3SetFloat64", SETTABLE_STATES, vr, nvr, values, nValues);
    size_t i;
    if (inst == NULL || !all_settable(inst, "fmi3SetFloat64", vr, nvr, TYPE_FLOAT64)) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = &VARIABLES[vr[i]];
        memcpy((char *)&inst->model.v + info->offset, &values[i], sizeof(double));
        mark_set(inst, info);
    }
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 values[],
                        size_t nValues)
{
    Instance *inst = begin_access(instance, "fmi3SetInt32", SETTABLE_STATES, vr, nvr, values, nValues);
    size_t i;
    if (inst == NULL || !all_settable(inst, "fmi3SetInt32", vr, nvr, TYPE_INT32)) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = &VARIABLES[vr[i]];
        int v = (int)values[i];
        memcpy((char *)&inst->model.v + info->offset, &v, sizeof v);
        mark_set(inst, info);
    }
    return fmi3OK;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean values[], size_t nValues)
{
    Instance *inst = begin_access(instance, "fmi3SetBoolean", SETTABLE_STATES, vr, nvr, values, nValues);
    size_t i;
    if (inst == NULL || !all_settable(inst, "fmi3SetBoolean", vr, nvr, TYPE_BOOLEAN)) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = &VARIABLES[vr[i]];
        int v = values[i] ? 1 : 0;
        memcpy((char *)&inst->model.v + info->offset, &v, sizeof v);
        mark_set(inst, info);
    }
    return fmi3OK;
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const fmi3String values[], size_t nValues)
{
    Instance *inst = begin_access(instance, "fmi3SetString", SETTABLE_STATES, vr, nvr, values, nValues);
    size_t i;
    if (inst == NULL || !all_settable(inst, "fmi3SetString", vr, nvr, TYPE_STRING)) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = &VARIABLES[vr[i]];
        if (values[i] == NULL) {
            log_formatted(inst, fmi3Error, "%s '%s': fmi3SetString: NULL value for %s", MODEL_NAME, inst->name,
                          info->name);
            return fmi3Error;
        }
        if (strlen(values[i]) >= MODEL_STRING_CAPACITY) {
            log_formatted(inst, fmi3Error, "%s '%s': fmi3SetString: the value of %s has %u bytes, at most %d are "
                          "allowed", MODEL_NAME, inst->name, info->name, (unsigned)strlen(values[i]),
                          MODEL_STRING_CAPACITY - 1);
            return fmi3Error;
        }
    }
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = &VARIABLES[vr[i]];
        char *target = (char *)&inst->model.v + info->offset;
        memmove(target, values[i], strlen(values[i]) + 1);
        mark_set(inst, info);
    }
    return fmi3OK;
}

/* A getter or setter of a type no variable of this FMU has: fine for zero references, else the
 * first reference is named with its real type. */
static fmi3Status no_variable_of_type(fmi3Instance instance, const char *function, unsigned states,
                                      const fmi3ValueReference vr[], size_t nvr, const void *values, size_t n_values)
{
    Instance *inst = begin_access(instance, function, states, vr, nvr, values, n_values);
    if (inst == NULL) {
        return fmi3Error;
    }
    if (nvr == 0) {
        return fmi3OK;
    }
    lookup(inst, function, vr[0], TYPE_OTHER);
    return fmi3Error;
}

#define ABSENT_GETTER(fn, ctype)                                                                                   \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, ctype values[], size_t nValues) \
    {                                                                                                              \
        return no_variable_of_type(instance, #fn, READABLE, vr, nvr, values, nValues);                             \
    }
#define ABSENT_SETTER(fn, ctype)                                                                                   \
    fmi3Status fn(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const ctype values[],         \
                  size_t nValues)                                                                                  \
    {                                                                                                              \
        return no_variable_of_type(instance, #fn, SETTABLE_STATES, vr, nvr, values, nValues);                      \
    }

ABSENT_GETTER(fmi3GetFloat32, fmi3Float32)
ABSENT_GETTER(fmi3GetInt8, fmi3Int8)
ABSENT_GETTER(fmi3GetUInt8, fmi3UInt8)
ABSENT_GETTER(fmi3GetInt16, fmi3Int16)
ABSENT_GETTER(fmi3GetUInt16, fmi3UInt16)
ABSENT_GETTER(fmi3GetUInt32, fmi3UInt32)
ABSENT_GETTER(fmi3GetInt64, fmi3Int64)
ABSENT_GETTER(fmi3GetUInt64, fmi3UInt64)
ABSENT_SETTER(fmi3SetFloat32, fmi3Float32)
ABSENT_SETTER(fmi3SetInt8, fmi3Int8)
ABSENT_SETTER(fmi3SetUInt8, fmi3UInt8)
ABSENT_SETTER(fmi3SetInt16, fmi3Int16)
ABSENT_SETTER(fmi3SetUInt16, fmi3UInt16)
ABSENT_SETTER(fmi3SetUInt32, fmi3UInt32)
ABSENT_SETTER(fmi3SetInt64, fmi3Int64)
ABSENT_SETTER(fmi3SetUInt64, fmi3UInt64)

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
                         fmi3Binary values[], size_t nValues)
{
    if (nvr > 0 && valueSizes == NULL) {
        Instance *inst = instance_of(instance);
        if (inst != NULL) {
            log_formatted(inst, fmi3Error, "%s '%s': fmi3GetBinary called with a NULL valueSizes array",
                          MODEL_NAME, inst->name);
        }
        return fmi3Error;
    }
    return no_variable_of_type(instance, "fmi3GetBinary", READABLE, vr, nvr, values, nValues);
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues)
{
    if (nvr > 0 && valueSizes == NULL) {
        Instance *inst = instance_of(instance);
        if (inst != NULL) {
            log_formatted(inst, fmi3Error, "%s '%s': fmi3SetBinary called with a NULL valueSizes array",
                          MODEL_NAME, inst->name);
        }
        return fmi3Error;
    }
    return no_variable_of_type(instance, "fmi3SetBinary", SETTABLE_STATES, vr, nvr, values, nValues);
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[])
{
    return no_variable_of_type(instance, "fmi3GetClock", READABLE, vr, nvr, values, nvr);
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[])
{
    return no_variable_of_type(instance, "fmi3SetClock", SETTABLE_STATES, vr, nvr, values, nvr);
}

/* ---- stepping ------------------------------------------------------------------------------- */

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                      fmi3Float64 *lastSuccessfulTime)
{
    Instance *inst = instance_of(instance);
    double t = currentCommunicationPoint, h = communicationStepSize;
    ModelStatus status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (inst == NULL) {
        return fmi3Error;
    }
    if (eventHandlingNeeded == NULL || terminateSimulation == NULL || earlyReturn == NULL ||
        lastSuccessfulTime == NULL) {
        log_formatted(inst, fmi3Error, "%s '%s': fmi3DoStep called with a NULL output pointer (eventHandlingNeeded, "
                      "terminateSimulation, earlyReturn and lastSuccessfulTime are required)", MODEL_NAME,
                      inst->name);
        return fmi3Error;
    }
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = inst->time;
    if (inst->state == STATE_FAILED && inst->failure[0] != '\0') {
        log_formatted(inst, fmi3Error, "cannot step: %s", inst->failure);
        return fmi3Error;
    }
    if (!allowed(inst, "fmi3DoStep", IN(STATE_STEP_MODE))) {
        return fmi3Error;
    }
    if (!(isfinite(h) && h > 0.0)) {
        log_formatted(inst, fmi3Error, "%s '%s': communication step size %g s must be finite and > 0", MODEL_NAME,
                      inst->name, h);
        return fmi3Error;
    }
    /* the host's time must be the end of the previous step (rounding of t0 + n h tolerated) */
    if (!isfinite(t) || fabs(t - inst->time) > 1e-6 * h + 8.0 * DBL_EPSILON * fabs(inst->time)) {
        log_formatted(inst, fmi3Error, "%s '%s': fmi3DoStep at t = %.17g s, but the previous step ended at "
                      "t = %.17g s", MODEL_NAME, inst->name, t, inst->time);
        return fmi3Error;
    }
    status = model_do_step(&inst->model, t, h);
    if (status == MODEL_OK) {
        inst->time = t + h;
        inst->outputs_stale = 0; /* the step committed the outputs of this sample */
        *lastSuccessfulTime = inst->time;
        return fmi3OK;
    }
    if (status == MODEL_DISCARD) {
        /* state kept at t; the model cannot go on (e.g. the platform left the workspace), so the
         * FMU asks the importer to end the simulation (FMI 3.0 fmi3DoStep, terminateSimulation) */
        *terminateSimulation = fmi3True;
        return fmi3Discard;
    }
    inst->state = STATE_FAILED;
    snprintf(inst->failure, sizeof inst->failure, "%s '%s': a step failed at t = %g s", MODEL_NAME, inst->name, t);
    return fmi3Error;
}

/* ---- capabilities this FMU does not have (declared absent in its modelDescription) ---------- */

static fmi3Status unsupported(fmi3Instance instance, const char *function, const char *why)
{
    Instance *inst = instance_of(instance);
    if (inst != NULL) {
        log_formatted(inst, fmi3Error, "%s '%s': %s is not supported by this FMU (%s)", MODEL_NAME, inst->name,
                      function, why);
    }
    return fmi3Error;
}

#define NO_EVENT_MODE "co-simulation without Event Mode"
#define NO_ME "co-simulation only, no Model Exchange"
#define NO_STATE "canGetAndSetFMUState=\"false\""
#define NO_DERIVATIVES "providesDirectionalDerivatives=\"false\""

fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterEventMode", NO_EVENT_MODE);
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    /* Step Mode is entered by fmi3ExitInitializationMode (eventModeUsed is false) */
    return unsupported(instance, "fmi3EnterStepMode", NO_EVENT_MODE);
}

fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EvaluateDiscreteStates", NO_EVENT_MODE);
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation, fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged, fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime)
{
    (void)discreteStatesNeedUpdate;
    (void)terminateSimulation;
    (void)nominalsOfContinuousStatesChanged;
    (void)valuesOfContinuousStatesChanged;
    (void)nextEventTimeDefined;
    (void)nextEventTime;
    return unsupported(instance, "fmi3UpdateDiscreteStates", NO_EVENT_MODE);
}

fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterConfigurationMode", "no structural parameters");
}

fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3ExitConfigurationMode", "no structural parameters");
}

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance, fmi3ValueReference valueReference,
                                               size_t *nDependencies)
{
    (void)valueReference;
    (void)nDependencies;
    return unsupported(instance, "fmi3GetNumberOfVariableDependencies",
                       "the dependencies are declared in ModelStructure");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies)
{
    (void)dependent;
    (void)elementIndicesOfDependent;
    (void)independents;
    (void)elementIndicesOfIndependents;
    (void)dependencyKinds;
    (void)nDependencies;
    return unsupported(instance, "fmi3GetVariableDependencies", "the dependencies are declared in ModelStructure");
}

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    (void)FMUState;
    return unsupported(instance, "fmi3GetFMUState", NO_STATE);
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    (void)FMUState;
    return unsupported(instance, "fmi3SetFMUState", NO_STATE);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    (void)FMUState;
    return unsupported(instance, "fmi3FreeFMUState", NO_STATE);
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    (void)FMUState;
    (void)size;
    return unsupported(instance, "fmi3SerializedFMUStateSize", NO_STATE);
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[],
                                 size_t size)
{
    (void)FMUState;
    (void)serializedState;
    (void)size;
    return unsupported(instance, "fmi3SerializeFMUState", NO_STATE);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState)
{
    (void)serializedState;
    (void)size;
    (void)FMUState;
    return unsupported(instance, "fmi3DeserializeFMUState", NO_STATE);
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return unsupported(instance, "fmi3GetDirectionalDerivative", NO_DERIVATIVES);
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    (void)unknowns;
    (void)nUnknowns;
    (void)knowns;
    (void)nKnowns;
    (void)seed;
    (void)nSeed;
    (void)sensitivity;
    (void)nSensitivity;
    return unsupported(instance, "fmi3GetAdjointDerivative", "providesAdjointDerivatives=\"false\"");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues)
{
    (void)vr;
    (void)nvr;
    (void)orders;
    (void)values;
    (void)nValues;
    return unsupported(instance, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder=\"0\"");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
{
    (void)vr;
    (void)nvr;
    (void)intervals;
    (void)qualifiers;
    return unsupported(instance, "fmi3GetIntervalDecimal", "no clocks");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[])
{
    (void)vr;
    (void)nvr;
    (void)counters;
    (void)resolutions;
    (void)qualifiers;
    return unsupported(instance, "fmi3GetIntervalFraction", "no clocks");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               fmi3Float64 shifts[])
{
    (void)vr;
    (void)nvr;
    (void)shifts;
    return unsupported(instance, "fmi3GetShiftDecimal", "no clocks");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                fmi3UInt64 counters[], fmi3UInt64 resolutions[])
{
    (void)vr;
    (void)nvr;
    (void)counters;
    (void)resolutions;
    return unsupported(instance, "fmi3GetShiftFraction", "no clocks");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[])
{
    (void)vr;
    (void)nvr;
    (void)intervals;
    return unsupported(instance, "fmi3SetIntervalDecimal", "no clocks");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    (void)vr;
    (void)nvr;
    (void)counters;
    (void)resolutions;
    return unsupported(instance, "fmi3SetIntervalFraction", "no clocks");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Float64 shifts[])
{
    (void)vr;
    (void)nvr;
    (void)shifts;
    return unsupported(instance, "fmi3SetShiftDecimal", "no clocks");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    (void)vr;
    (void)nvr;
    (void)counters;
    (void)resolutions;
    return unsupported(instance, "fmi3SetShiftFraction", "no clocks");
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterContinuousTimeMode", NO_ME);
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    (void)enterEventMode;
    (void)terminateSimulation;
    return unsupported(instance, "fmi3CompletedIntegratorStep", NO_ME);
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    (void)time;
    return unsupported(instance, "fmi3SetTime", NO_ME);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    (void)continuousStates;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3SetContinuousStates", NO_ME);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates)
{
    (void)derivatives;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetContinuousStateDerivatives", NO_ME);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators)
{
    (void)eventIndicators;
    (void)nEventIndicators;
    return unsupported(instance, "fmi3GetEventIndicators", NO_ME);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates)
{
    (void)continuousStates;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetContinuousStates", NO_ME);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates)
{
    (void)nominals;
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetNominalsOfContinuousStates", NO_ME);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    (void)nEventIndicators;
    return unsupported(instance, "fmi3GetNumberOfEventIndicators", NO_ME);
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    (void)nContinuousStates;
    return unsupported(instance, "fmi3GetNumberOfContinuousStates", NO_ME);
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    (void)clockReference;
    (void)activationTime;
    return unsupported(instance, "fmi3ActivateModelPartition", "no Scheduled Execution");
}
