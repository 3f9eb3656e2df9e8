/*
 * fmi3_layer.c -- the FMI 3.0 co-simulation layer shared by every native model.
 *
 * The FMI 3 twin of native/fmi2/fmi2_layer.c: the same model code (native/include/model.h) and
 * the same version-independent instance (native/common/fmi_instance.c: variable table from the
 * generated variables.h, range checks, messages, state machine), driven through the FMI 3.0 API
 * (FMI 3.0 §4, co-simulation without Event Mode); this file keeps only the FMI 3 entry points
 * and type conversions:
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
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The standard header declares the preemption callbacks with () (no prototype), which clang's
 * -Wpedantic rejects; it is not ours to change, so only its include is exempt. */
#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wstrict-prototypes"
#endif
#include "fmi3Functions.h"
#if defined(__clang__)
#pragma clang diagnostic pop
#endif
#include "fmi_instance.h"
#include "fmu_state.h"

/* the independent variable `time` [s], after the model's own variables */
#define TIME_VR ((fmi3ValueReference)MODEL_N_VARIABLES)

/* An fmi3Instance: the shared instance and the host's logger. */
typedef struct {
    Instance core; /* first: an fmi3Instance points to both */
    fmi3InstanceEnvironment environment;
    fmi3LogMessageCallback logger;
} Fmi3Instance;

static const char *const TYPE_NAMES[] = {"a Float64", "an Int32", "a Boolean", "a String", "another type"};

/* ---- logging -------------------------------------------------------------------------------- */

static fmi3Status fmi3_status(ModelStatus status)
{
    return status == MODEL_OK ? fmi3OK : status == MODEL_DISCARD ? fmi3Discard : fmi3Error;
}

/* FMI 3 messages are plain text (FMI 3.0 §2.3.1): no escaping of '%'. */
static void emit(Instance *core, ModelStatus status, const char *category, const char *text)
{
    Fmi3Instance *inst = (Fmi3Instance *)core;
    if (inst->logger == NULL) {
        return;
    }
    inst->logger(inst->environment, fmi3_status(status), category, text);
}

/* The instance behind a handle, or NULL (nothing can be logged without one). */
static Instance *instance_of(fmi3Instance c)
{
    return (Instance *)c;
}

/* nvr references with nValues values: scalars only, so the counts must agree (FMI 3.0 §2.2.6.2) */
static int values_ok(Instance *inst, const char *function, const fmi3ValueReference vr[], size_t nvr,
                     const void *values, size_t n_values)
{
    if (!arrays_ok(inst, function, vr, nvr, values)) {
        return 0;
    }
    if (n_values != nvr) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: %u values for %u value references (every variable of this "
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
            log_formatted(inst, MODEL_ERROR, "%s '%s': %s: value reference %u is time, a Float64 variable",
                          MODEL_NAME, inst->name, function, (unsigned)vr);
        } else {
            log_formatted(inst, MODEL_ERROR, "%s '%s': %s: unknown value reference %u (this FMU has 0..%d)",
                          MODEL_NAME, inst->name, function, (unsigned)vr, MODEL_N_VARIABLES);
        }
        return NULL;
    }
    info = &VARIABLES[vr];
    if (info->type != type) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: value reference %u is %s, %s variable", MODEL_NAME, inst->name,
                      function, (unsigned)vr, info->name, TYPE_NAMES[info->type]);
        return NULL;
    }
    return info;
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
    Fmi3Instance *inst;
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
    inst = (Fmi3Instance *)calloc(1, sizeof *inst);
    if (inst == NULL) {
        REFUSE("%s '%s': out of memory", MODEL_NAME, name);
    }
#undef REFUSE
    inst->environment = instanceEnvironment;
    inst->logger = logMessage;
    resource_path(resourcePath, inst->core.resources, sizeof inst->core.resources);
    instance_start(&inst->core, emit, name, loggingOn ? 1 : 0);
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
    Instance *inst = instance_of(instance);
    if (inst == NULL) {
        return fmi3Error;
    }
    return set_debug_logging(inst, "fmi3SetDebugLogging", loggingOn, nCategories, categories) ? fmi3OK : fmi3Error;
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
    if (!set_experiment(inst, "fmi3EnterInitializationMode", startTime, stopTimeDefined, stopTime)) {
        return fmi3Error;
    }
    instance_enter_initialization(inst);
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    Instance *inst = instance_of(instance);
    return inst != NULL && instance_exit_initialization(inst, "fmi3ExitInitializationMode") ? fmi3OK : fmi3Error;
}

fmi3Status fmi3Terminate(fmi3Instance instance)
{
    Instance *inst = instance_of(instance);
    return inst != NULL && instance_terminate(inst, "fmi3Terminate") ? fmi3OK : fmi3Error;
}

fmi3Status fmi3Reset(fmi3Instance instance)
{
    Instance *inst = instance_of(instance);
    if (inst == NULL) {
        return fmi3Error;
    }
    instance_reset(inst);
    return fmi3OK;
}

/* ---- variable access ------------------------------------------------------------------------ */

/* The checks every getter and setter starts with; the instance or NULL. */
static Instance *begin_access(fmi3Instance instance, const char *function, unsigned states,
                              const fmi3ValueReference vr[], size_t nvr, const void *values, size_t n_values)
{
    Instance *inst = instance_of(instance);
    if (inst == NULL || !allowed(inst, function, states) || !values_ok(inst, function, vr, nvr, values, n_values)) {
        return NULL;
    }
    return inst;
}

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
        info = lookup(inst, "fmi3GetFloat64", vr[i], TYPE_REAL);
        if (info == NULL || !read_real(inst, "fmi3GetFloat64", info, &values[i])) {
            return fmi3Error;
        }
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
        const VarInfo *info = lookup(inst, "fmi3GetInt32", vr[i], TYPE_INTEGER);
        if (info == NULL) {
            return fmi3Error;
        }
        values[i] = (fmi3Int32)int_of(inst, info);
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
        if (info == NULL) {
            return fmi3Error;
        }
        values[i] = int_of(inst, info) ? fmi3True : fmi3False;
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
        values[i] = slot_of(inst, info);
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
            log_formatted(inst, MODEL_ERROR, "%s '%s': %s: time is the independent variable and cannot be set",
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
    if (inst == NULL || !all_settable(inst, "fmi3SetFloat64", vr, nvr, TYPE_REAL)) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        set_real(inst, &VARIABLES[vr[i]], values[i]);
    }
    return fmi3OK;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 values[],
                        size_t nValues)
{
    Instance *inst = begin_access(instance, "fmi3SetInt32", SETTABLE_STATES, vr, nvr, values, nValues);
    size_t i;
    if (inst == NULL || !all_settable(inst, "fmi3SetInt32", vr, nvr, TYPE_INTEGER)) {
        return fmi3Error;
    }
    for (i = 0; i < nvr; i++) {
        set_int(inst, &VARIABLES[vr[i]], (int)values[i]);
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
        set_int(inst, &VARIABLES[vr[i]], values[i] ? 1 : 0);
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
        if (!string_ok(inst, "fmi3SetString", &VARIABLES[vr[i]], values[i])) {
            return fmi3Error;
        }
    }
    for (i = 0; i < nvr; i++) {
        set_string(inst, &VARIABLES[vr[i]], values[i]);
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
            log_formatted(inst, MODEL_ERROR, "%s '%s': fmi3GetBinary called with a NULL valueSizes array",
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
            log_formatted(inst, MODEL_ERROR, "%s '%s': fmi3SetBinary called with a NULL valueSizes array",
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
    ModelStatus status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (inst == NULL) {
        return fmi3Error;
    }
    if (eventHandlingNeeded == NULL || terminateSimulation == NULL || earlyReturn == NULL ||
        lastSuccessfulTime == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': fmi3DoStep called with a NULL output pointer (eventHandlingNeeded, "
                      "terminateSimulation, earlyReturn and lastSuccessfulTime are required)", MODEL_NAME,
                      inst->name);
        return fmi3Error;
    }
    *eventHandlingNeeded = fmi3False;
    *terminateSimulation = fmi3False;
    *earlyReturn = fmi3False;
    *lastSuccessfulTime = inst->time;
    status = instance_do_step(inst, "fmi3DoStep", currentCommunicationPoint, communicationStepSize);
    if (status == MODEL_OK) {
        *lastSuccessfulTime = inst->time;
    } else if (status == MODEL_DISCARD) {
        /* state kept at t; the model cannot go on (e.g. the platform left the workspace), so the
         * FMU asks the importer to end the simulation (FMI 3.0 fmi3DoStep, terminateSimulation) */
        *terminateSimulation = fmi3True;
    }
    return fmi3_status(status);
}

/* ---- FMU state (native/common/fmu_state.c, docs/fmu-state.md) -------------------------------- */

/* A state is its serialized blob: get serializes, set deserializes; allowed in every state. */
fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    Instance *inst = instance_of(instance);
    FmuState *state;
    if (inst == NULL) {
        return fmi3Error;
    }
    if (FMUState == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': fmi3GetFMUState called with a NULL FMUState pointer", MODEL_NAME,
                      inst->name);
        return fmi3Error;
    }
    if (*FMUState != NULL && !state_is_ours(inst, "fmi3GetFMUState", *FMUState)) {
        return fmi3Error;
    }
    state = state_capture(inst, "fmi3GetFMUState");
    if (state == NULL) {
        return fmi3Error;
    }
    state_free((FmuState *)*FMUState); /* a previous state given back to be overwritten */
    *FMUState = state;
    return fmi3OK;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    Instance *inst = instance_of(instance);
    if (inst == NULL || !state_is_ours(inst, "fmi3SetFMUState", FMUState) ||
        !state_restore(inst, "fmi3SetFMUState", (const FmuState *)FMUState)) {
        return fmi3Error;
    }
    return fmi3OK;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    Instance *inst = instance_of(instance);
    if (inst == NULL) {
        return fmi3Error;
    }
    if (FMUState == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': fmi3FreeFMUState called with a NULL FMUState pointer",
                      MODEL_NAME, inst->name);
        return fmi3Error;
    }
    if (*FMUState == NULL) {
        return fmi3OK;
    }
    if (!state_is_ours(inst, "fmi3FreeFMUState", *FMUState)) {
        return fmi3Error;
    }
    state_free((FmuState *)*FMUState);
    *FMUState = NULL;
    return fmi3OK;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState, size_t *size)
{
    Instance *inst = instance_of(instance);
    if (inst == NULL || !state_is_ours(inst, "fmi3SerializedFMUStateSize", FMUState)) {
        return fmi3Error;
    }
    if (size == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': fmi3SerializedFMUStateSize called with a NULL size pointer",
                      MODEL_NAME, inst->name);
        return fmi3Error;
    }
    *size = ((const FmuState *)FMUState)->size;
    return fmi3OK;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte serializedState[], size_t size)
{
    Instance *inst = instance_of(instance);
    const FmuState *state = (const FmuState *)FMUState;
    if (inst == NULL || !state_is_ours(inst, "fmi3SerializeFMUState", FMUState)) {
        return fmi3Error;
    }
    if (serializedState == NULL || size < state->size) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': fmi3SerializeFMUState needs an array of %u bytes, got %s of %u",
                      MODEL_NAME, inst->name, (unsigned)state->size, serializedState == NULL ? "NULL" : "one",
                      (unsigned)size);
        return fmi3Error;
    }
    memcpy(serializedState, state->bytes, state->size);
    return fmi3OK;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[], size_t size,
                                   fmi3FMUState *FMUState)
{
    Instance *inst = instance_of(instance);
    FmuState *state;
    if (inst == NULL) {
        return fmi3Error;
    }
    if (FMUState == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': fmi3DeserializeFMUState called with a NULL FMUState pointer",
                      MODEL_NAME, inst->name);
        return fmi3Error;
    }
    if (*FMUState != NULL && !state_is_ours(inst, "fmi3DeserializeFMUState", *FMUState)) {
        return fmi3Error;
    }
    state = state_from_bytes(inst, "fmi3DeserializeFMUState", (const unsigned char *)serializedState, size);
    if (state == NULL) {
        return fmi3Error;
    }
    state_free((FmuState *)*FMUState);
    *FMUState = state;
    return fmi3OK;
}

/* ---- capabilities this FMU does not have (declared absent in its modelDescription) ---------- */

static fmi3Status unsupported(fmi3Instance instance, const char *function, const char *why)
{
    Instance *inst = instance_of(instance);
    if (inst != NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s is not supported by this FMU (%s)", MODEL_NAME, inst->name,
                      function, why);
    }
    return fmi3Error;
}

/* The stubs below name their parameters only to match the FMI prototypes: none is used. */
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif

#define NO_EVENT_MODE "co-simulation without Event Mode"
#define NO_ME "co-simulation only, no Model Exchange"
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
    return unsupported(instance, "fmi3GetNumberOfVariableDependencies",
                       "the dependencies are declared in ModelStructure");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[], fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies)
{
    return unsupported(instance, "fmi3GetVariableDependencies", "the dependencies are declared in ModelStructure");
}

fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                        const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    return unsupported(instance, "fmi3GetDirectionalDerivative", NO_DERIVATIVES);
}

fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
                                    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
                                    size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity)
{
    return unsupported(instance, "fmi3GetAdjointDerivative", "providesAdjointDerivatives=\"false\"");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                    const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues)
{
    return unsupported(instance, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder=\"0\"");
}

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[])
{
    return unsupported(instance, "fmi3GetIntervalDecimal", "no clocks");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[])
{
    return unsupported(instance, "fmi3GetIntervalFraction", "no clocks");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               fmi3Float64 shifts[])
{
    return unsupported(instance, "fmi3GetShiftDecimal", "no clocks");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                fmi3UInt64 counters[], fmi3UInt64 resolutions[])
{
    return unsupported(instance, "fmi3GetShiftFraction", "no clocks");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                  const fmi3Float64 intervals[])
{
    return unsupported(instance, "fmi3SetIntervalDecimal", "no clocks");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                   const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    return unsupported(instance, "fmi3SetIntervalFraction", "no clocks");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                               const fmi3Float64 shifts[])
{
    return unsupported(instance, "fmi3SetShiftDecimal", "no clocks");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3UInt64 counters[], const fmi3UInt64 resolutions[])
{
    return unsupported(instance, "fmi3SetShiftFraction", "no clocks");
}

fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    return unsupported(instance, "fmi3EnterContinuousTimeMode", NO_ME);
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode, fmi3Boolean *terminateSimulation)
{
    return unsupported(instance, "fmi3CompletedIntegratorStep", NO_ME);
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    return unsupported(instance, "fmi3SetTime", NO_ME);
}

fmi3Status fmi3SetContinuousStates(fmi3Instance instance, const fmi3Float64 continuousStates[],
                                   size_t nContinuousStates)
{
    return unsupported(instance, "fmi3SetContinuousStates", NO_ME);
}

fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance, fmi3Float64 derivatives[],
                                             size_t nContinuousStates)
{
    return unsupported(instance, "fmi3GetContinuousStateDerivatives", NO_ME);
}

fmi3Status fmi3GetEventIndicators(fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators)
{
    return unsupported(instance, "fmi3GetEventIndicators", NO_ME);
}

fmi3Status fmi3GetContinuousStates(fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates)
{
    return unsupported(instance, "fmi3GetContinuousStates", NO_ME);
}

fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance, fmi3Float64 nominals[],
                                             size_t nContinuousStates)
{
    return unsupported(instance, "fmi3GetNominalsOfContinuousStates", NO_ME);
}

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators)
{
    return unsupported(instance, "fmi3GetNumberOfEventIndicators", NO_ME);
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates)
{
    return unsupported(instance, "fmi3GetNumberOfContinuousStates", NO_ME);
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime)
{
    return unsupported(instance, "fmi3ActivateModelPartition", "no Scheduled Execution");
}

#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
