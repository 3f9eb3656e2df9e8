/*
 * fmi2_layer.c -- the FMI 2.0 co-simulation layer shared by every native model.
 *
 * The FMI 2.0 entry points and type conversions over the version-independent instance of
 * native/common/fmi_instance.c (state machine of FMI 2.0 §4.2.4, variable table built from the
 * generated variables.h, start values, declared-range check of parameters with the messages of
 * fmu_support.slave, time bookkeeping). FMI 2 only: the logger's message is a printf format
 * (so '%' is doubled), the resource location is a URI, the status queries, fmi2GetBooleanStatus
 * (fmi2Terminated) after a discarded step. The model (native/<model>/model.c) sees only
 * native/include/model.h.
 *
 * Every entry point checks its arguments and the state it is called in; a misuse is logged and
 * answered with fmi2Error, never a crash. Nothing is allocated after fmi2Instantiate, and
 * fmi2DoStep does no I/O (messages go to the host's logger callback).
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmi_instance.h"
#include "fmu_state.h"

/* An fmi2Component: the shared instance and what only FMI 2 has. */
typedef struct {
    Instance core; /* first: a component points to both */
    fmi2CallbackFunctions callbacks; /* a copy: the host's struct need not outlive the call */
    int step_refused;        /* the last fmi2DoStep was discarded: the model asks to end the run */
    char escaped[2 * LOG_CAPACITY]; /* the message with every '%' doubled (see emit) */
} Fmi2Instance;

/* ---- logging -------------------------------------------------------------------------------- */

static fmi2Status fmi2_status(ModelStatus status)
{
    return status == MODEL_OK ? fmi2OK : status == MODEL_DISCARD ? fmi2Discard : fmi2Error;
}

/* The logger's message argument is a printf format (FMI 2.0 §2.1.5), and some hosts (FMPy) show
 * it without formatting: so the finished text is passed as the format, with '%' doubled, and no
 * further arguments. */
static void escape_percent(const char *text, char *escaped, size_t capacity)
{
    size_t n = 0;
    for (; *text && n + 2 < capacity; text++) {
        if (*text == '%') {
            escaped[n++] = '%';
        }
        escaped[n++] = *text;
    }
    escaped[n] = '\0';
}

static void emit(Instance *core, ModelStatus status, const char *category, const char *text)
{
    Fmi2Instance *inst = (Fmi2Instance *)core;
    if (inst->callbacks.logger == NULL) {
        return;
    }
    escape_percent(text, inst->escaped, sizeof inst->escaped);
    inst->callbacks.logger(inst->callbacks.componentEnvironment, core->name, fmi2_status(status), category,
                           inst->escaped);
}

/* The instance of a component, or NULL (nothing can be logged without one). */
static Instance *instance_of(fmi2Component c)
{
    return (Instance *)c;
}

static const VarInfo *lookup(Instance *inst, const char *function, fmi2ValueReference vr, VarType type)
{
    static const char *const TYPE_NAMES[] = {"a Real", "an Integer", "a Boolean", "a String"};
    const VarInfo *info;
    if (vr >= MODEL_N_VARIABLES) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: unknown value reference %u (this FMU has 0..%d)", MODEL_NAME,
                      inst->name, function, (unsigned)vr, MODEL_N_VARIABLES - 1);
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

/* "file:///C:/a%20b/resources" -> "C:/a b/resources"; "file:///tmp/r" -> "/tmp/r". */
static void resource_path(const char *uri, char *path, size_t capacity)
{
    size_t n = 0;
    const char *c = uri;
    path[0] = '\0';
    if (uri == NULL) {
        return;
    }
    if (strncmp(c, "file://", 7) == 0) {
        c += 7;
        if (strncmp(c, "localhost/", 10) == 0) {
            c += 9;
        }
    } else if (strncmp(c, "file:", 5) == 0) {
        c += 5;
    }
    if (c[0] == '/' && c[1] != '\0' && c[2] == ':') {
        c++; /* /C:/... on Windows */
    }
    for (; *c && n + 1 < capacity; c++) {
        if (c[0] == '%' && c[1] && c[2]) {
            char hex[3] = {c[1], c[2], '\0'};
            char *end;
            long code = strtol(hex, &end, 16);
            if (*end == '\0') {
                path[n++] = (char)code;
                c += 2;
                continue;
            }
        }
        path[n++] = *c;
    }
    path[n] = '\0';
}

/* ---- FMI 2.0 entry points ------------------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

/* Log why fmi2Instantiate returns NULL (there is no instance yet: format on the stack). */
static void refuse_instantiation(const fmi2CallbackFunctions *functions, const char *name, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static void refuse_instantiation(const fmi2CallbackFunctions *functions, const char *name, const char *format, ...)
{
    char text[1024], escaped[2048];
    va_list args;
    if (functions->logger == NULL) {
        return;
    }
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    escape_percent(text, escaped, sizeof escaped);
    functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError", escaped);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Fmi2Instance *inst;
    const char *name = instanceName != NULL ? instanceName : "";
    (void)visible;
    if (functions == NULL) {
        return NULL; /* no logger to tell why */
    }
#define REFUSE(...)                                  \
    do {                                             \
        refuse_instantiation(functions, name, __VA_ARGS__); \
        return NULL;                                 \
    } while (0)
    if (instanceName == NULL || instanceName[0] == '\0') {
        REFUSE("%s: fmi2Instantiate needs a non-empty instance name", MODEL_NAME);
    }
    if (fmuType != fmi2CoSimulation) {
        REFUSE("%s '%s': this FMU supports co-simulation only (fmuType = %d)", MODEL_NAME, name, (int)fmuType);
    }
    if (fmuGUID == NULL || strcmp(fmuGUID, MODEL_TOKEN) != 0) {
        REFUSE("%s '%s': GUID %s does not match this binary's %s (modelDescription and binary of different builds)",
               MODEL_NAME, name, fmuGUID != NULL ? fmuGUID : "(NULL)", MODEL_TOKEN);
    }
    inst = (Fmi2Instance *)calloc(1, sizeof *inst);
    if (inst == NULL) {
        REFUSE("%s '%s': out of memory", MODEL_NAME, name);
    }
#undef REFUSE
    inst->callbacks = *functions;
    resource_path(fmuResourceLocation, inst->core.resources, sizeof inst->core.resources);
    instance_start(&inst->core, emit, name, loggingOn ? 1 : 0);
    return inst;
}

void fmi2FreeInstance(fmi2Component c)
{
    free(instance_of(c)); /* NULL is allowed */
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    Instance *inst = instance_of(c);
    if (inst == NULL) {
        return fmi2Error;
    }
    return set_debug_logging(inst, "fmi2SetDebugLogging", loggingOn, nCategories, categories) ? fmi2OK : fmi2Error;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance,
                               fmi2Real startTime, fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    Instance *inst = instance_of(c);
    (void)toleranceDefined;
    (void)tolerance;
    if (inst == NULL || !allowed(inst, "fmi2SetupExperiment", IN(STATE_INSTANTIATED))) {
        return fmi2Error;
    }
    return set_experiment(inst, "fmi2SetupExperiment", startTime, stopTimeDefined, stopTime) ? fmi2OK : fmi2Error;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Instance *inst = instance_of(c);
    if (inst == NULL || !allowed(inst, "fmi2EnterInitializationMode", IN(STATE_INSTANTIATED))) {
        return fmi2Error;
    }
    instance_enter_initialization(inst);
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Instance *inst = instance_of(c);
    return inst != NULL && instance_exit_initialization(inst, "fmi2ExitInitializationMode") ? fmi2OK : fmi2Error;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    Instance *inst = instance_of(c);
    return inst != NULL && instance_terminate(inst, "fmi2Terminate") ? fmi2OK : fmi2Error;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    Instance *inst = instance_of(c);
    if (inst == NULL) {
        return fmi2Error;
    }
    instance_reset(inst);
    ((Fmi2Instance *)inst)->step_refused = 0;
    return fmi2OK;
}

/* ---- variable access ------------------------------------------------------------------------ */

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    Instance *inst = instance_of(c);
    size_t i;
    if (inst == NULL || !allowed(inst, "fmi2GetReal", READABLE) || !arrays_ok(inst, "fmi2GetReal", vr, nvr, value)) {
        return fmi2Error;
    }
    refresh_outputs(inst);
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = lookup(inst, "fmi2GetReal", vr[i], TYPE_REAL);
        if (info == NULL || !read_real(inst, "fmi2GetReal", info, &value[i])) {
            return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    Instance *inst = instance_of(c);
    size_t i;
    if (inst == NULL || !allowed(inst, "fmi2GetInteger", READABLE) ||
        !arrays_ok(inst, "fmi2GetInteger", vr, nvr, value)) {
        return fmi2Error;
    }
    refresh_outputs(inst);
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = lookup(inst, "fmi2GetInteger", vr[i], TYPE_INTEGER);
        if (info == NULL) {
            return fmi2Error;
        }
        value[i] = int_of(inst, info);
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    Instance *inst = instance_of(c);
    size_t i;
    if (inst == NULL || !allowed(inst, "fmi2GetBoolean", READABLE) ||
        !arrays_ok(inst, "fmi2GetBoolean", vr, nvr, value)) {
        return fmi2Error;
    }
    refresh_outputs(inst);
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = lookup(inst, "fmi2GetBoolean", vr[i], TYPE_BOOLEAN);
        if (info == NULL) {
            return fmi2Error;
        }
        value[i] = int_of(inst, info) ? fmi2True : fmi2False;
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[])
{
    Instance *inst = instance_of(c);
    size_t i;
    if (inst == NULL || !allowed(inst, "fmi2GetString", READABLE) ||
        !arrays_ok(inst, "fmi2GetString", vr, nvr, value)) {
        return fmi2Error;
    }
    refresh_outputs(inst);
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = lookup(inst, "fmi2GetString", vr[i], TYPE_STRING);
        if (info == NULL) {
            return fmi2Error;
        }
        value[i] = slot_of(inst, info);
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    Instance *inst = instance_of(c);
    size_t i;
    if (inst == NULL || !allowed(inst, "fmi2SetReal", SETUP | IN(STATE_STEP_MODE)) ||
        !arrays_ok(inst, "fmi2SetReal", vr, nvr, value)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) { /* all or nothing: check every reference before setting one */
        const VarInfo *info = lookup(inst, "fmi2SetReal", vr[i], TYPE_REAL);
        if (info == NULL || !settable(inst, "fmi2SetReal", info)) {
            return fmi2Error;
        }
    }
    for (i = 0; i < nvr; i++) {
        set_real(inst, &VARIABLES[vr[i]], value[i]);
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    Instance *inst = instance_of(c);
    size_t i;
    if (inst == NULL || !allowed(inst, "fmi2SetInteger", SETUP | IN(STATE_STEP_MODE)) ||
        !arrays_ok(inst, "fmi2SetInteger", vr, nvr, value)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = lookup(inst, "fmi2SetInteger", vr[i], TYPE_INTEGER);
        if (info == NULL || !settable(inst, "fmi2SetInteger", info)) {
            return fmi2Error;
        }
    }
    for (i = 0; i < nvr; i++) {
        set_int(inst, &VARIABLES[vr[i]], value[i]);
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    Instance *inst = instance_of(c);
    size_t i;
    if (inst == NULL || !allowed(inst, "fmi2SetBoolean", SETUP | IN(STATE_STEP_MODE)) ||
        !arrays_ok(inst, "fmi2SetBoolean", vr, nvr, value)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = lookup(inst, "fmi2SetBoolean", vr[i], TYPE_BOOLEAN);
        if (info == NULL || !settable(inst, "fmi2SetBoolean", info)) {
            return fmi2Error;
        }
    }
    for (i = 0; i < nvr; i++) {
        set_int(inst, &VARIABLES[vr[i]], value[i] ? 1 : 0);
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    Instance *inst = instance_of(c);
    size_t i;
    if (inst == NULL || !allowed(inst, "fmi2SetString", SETUP | IN(STATE_STEP_MODE)) ||
        !arrays_ok(inst, "fmi2SetString", vr, nvr, value)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = lookup(inst, "fmi2SetString", vr[i], TYPE_STRING);
        if (info == NULL || !settable(inst, "fmi2SetString", info)) {
            return fmi2Error;
        }
        if (!string_ok(inst, "fmi2SetString", info, value[i])) {
            return fmi2Error;
        }
    }
    for (i = 0; i < nvr; i++) {
        set_string(inst, &VARIABLES[vr[i]], value[i]);
    }
    return fmi2OK;
}

/* ---- stepping ------------------------------------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    Instance *inst = instance_of(c);
    ModelStatus status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (inst == NULL) {
        return fmi2Error;
    }
    status = instance_do_step(inst, "fmi2DoStep", currentCommunicationPoint, communicationStepSize);
    if (status == MODEL_OK) {
        ((Fmi2Instance *)inst)->step_refused = 0;
    } else if (status == MODEL_DISCARD) {
        /* the same step would be refused again (e.g. the platform left the workspace), so
         * fmi2GetBooleanStatus(fmi2Terminated) now answers true: without it a host such as FMPy's
         * simulate_fmu retries the same step forever (FMI 3 sets terminateSimulation) */
        ((Fmi2Instance *)inst)->step_refused = 1;
    }
    return fmi2_status(status);
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    Instance *inst = instance_of(c);
    if (inst != NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': fmi2CancelStep: steps are synchronous, nothing to cancel",
                      MODEL_NAME, inst->name);
    }
    return fmi2Error;
}

static fmi2Status status_query(fmi2Component c, const char *function, const void *value)
{
    Instance *inst = instance_of(c);
    if (inst == NULL) {
        return fmi2Error;
    }
    if (value == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s called with a NULL value pointer", MODEL_NAME, inst->name,
                      function);
        return fmi2Error;
    }
    if (!allowed(inst, function, READABLE)) {
        return fmi2Error;
    }
    return fmi2OK;
}

/* A status kind this FMU does not provide (logged). */
static fmi2Status not_provided(fmi2Component c, const char *function, fmi2StatusKind s)
{
    log_formatted(instance_of(c), MODEL_ERROR, "%s '%s': %s: status kind %d is not provided", MODEL_NAME,
                  instance_of(c)->name, function, (int)s);
    return fmi2Discard;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    fmi2Status ok = status_query(c, "fmi2GetStatus", value);
    if (ok != fmi2OK) {
        return ok;
    }
    if (s != fmi2DoStepStatus) {
        return not_provided(c, "fmi2GetStatus", s);
    }
    *value = instance_of(c)->state == STATE_FAILED ? fmi2Error : fmi2OK;
    return fmi2OK;
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    fmi2Status ok = status_query(c, "fmi2GetRealStatus", value);
    if (ok != fmi2OK) {
        return ok;
    }
    if (s != fmi2LastSuccessfulTime) {
        return not_provided(c, "fmi2GetRealStatus", s);
    }
    *value = instance_of(c)->time;
    return fmi2OK;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value)
{
    fmi2Status ok = status_query(c, "fmi2GetIntegerStatus", value);
    (void)s;
    if (ok != fmi2OK) {
        return ok;
    }
    log_formatted(instance_of(c), MODEL_ERROR, "%s '%s': fmi2GetIntegerStatus: no integer status is provided",
                  MODEL_NAME, instance_of(c)->name);
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value)
{
    fmi2Status ok = status_query(c, "fmi2GetBooleanStatus", value);
    if (ok != fmi2OK) {
        return ok;
    }
    if (s != fmi2Terminated) {
        return not_provided(c, "fmi2GetBooleanStatus", s);
    }
    *value = ((Fmi2Instance *)c)->step_refused ? fmi2True : fmi2False; /* see fmi2DoStep */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    fmi2Status ok = status_query(c, "fmi2GetStringStatus", value);
    (void)s;
    if (ok != fmi2OK) {
        return ok;
    }
    log_formatted(instance_of(c), MODEL_ERROR, "%s '%s': fmi2GetStringStatus: no string status is provided",
                  MODEL_NAME, instance_of(c)->name);
    return fmi2Discard;
}

/* ---- FMU state (native/common/fmu_state.c, docs/fmu-state.md) -------------------------------- */

/* A state is its serialized blob: get serializes, set deserializes; allowed in every state. */
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    Instance *inst = instance_of(c);
    FmuState *state;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (FMUstate == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': fmi2GetFMUstate called with a NULL FMUstate pointer", MODEL_NAME,
                      inst->name);
        return fmi2Error;
    }
    if (*FMUstate != NULL && !state_is_ours(inst, "fmi2GetFMUstate", *FMUstate)) {
        return fmi2Error;
    }
    state = state_capture(inst, "fmi2GetFMUstate");
    if (state == NULL) {
        return fmi2Error;
    }
    state_free((FmuState *)*FMUstate); /* a previous state given back to be overwritten */
    *FMUstate = state;
    return fmi2OK;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    Instance *inst = instance_of(c);
    if (inst == NULL || !state_is_ours(inst, "fmi2SetFMUstate", FMUstate) ||
        !state_restore(inst, "fmi2SetFMUstate", (const FmuState *)FMUstate)) {
        return fmi2Error;
    }
    ((Fmi2Instance *)inst)->step_refused = 0;
    return fmi2OK;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    Instance *inst = instance_of(c);
    if (inst == NULL) {
        return fmi2Error;
    }
    if (FMUstate == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': fmi2FreeFMUstate called with a NULL FMUstate pointer",
                      MODEL_NAME, inst->name);
        return fmi2Error;
    }
    if (*FMUstate == NULL) {
        return fmi2OK;
    }
    if (!state_is_ours(inst, "fmi2FreeFMUstate", *FMUstate)) {
        return fmi2Error;
    }
    state_free((FmuState *)*FMUstate);
    *FMUstate = NULL;
    return fmi2OK;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    Instance *inst = instance_of(c);
    if (inst == NULL || !state_is_ours(inst, "fmi2SerializedFMUstateSize", FMUstate)) {
        return fmi2Error;
    }
    if (size == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': fmi2SerializedFMUstateSize called with a NULL size pointer",
                      MODEL_NAME, inst->name);
        return fmi2Error;
    }
    *size = ((const FmuState *)FMUstate)->size;
    return fmi2OK;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    Instance *inst = instance_of(c);
    const FmuState *state = (const FmuState *)FMUstate;
    if (inst == NULL || !state_is_ours(inst, "fmi2SerializeFMUstate", FMUstate)) {
        return fmi2Error;
    }
    if (serializedState == NULL || size < state->size) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': fmi2SerializeFMUstate needs an array of %u bytes, got %s of %u",
                      MODEL_NAME, inst->name, (unsigned)state->size, serializedState == NULL ? "NULL" : "one",
                      (unsigned)size);
        return fmi2Error;
    }
    memcpy(serializedState, state->bytes, state->size);
    return fmi2OK;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    Instance *inst = instance_of(c);
    FmuState *state;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (FMUstate == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': fmi2DeSerializeFMUstate called with a NULL FMUstate pointer",
                      MODEL_NAME, inst->name);
        return fmi2Error;
    }
    if (*FMUstate != NULL && !state_is_ours(inst, "fmi2DeSerializeFMUstate", *FMUstate)) {
        return fmi2Error;
    }
    state = state_from_bytes(inst, "fmi2DeSerializeFMUstate", (const unsigned char *)serializedState, size);
    if (state == NULL) {
        return fmi2Error;
    }
    state_free((FmuState *)*FMUstate);
    *FMUstate = state;
    return fmi2OK;
}

/* ---- capabilities this FMU does not have (declared false in its modelDescription) ----------- */

static fmi2Status unsupported(fmi2Component c, const char *function)
{
    Instance *inst = instance_of(c);
    if (inst != NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s is not supported by this FMU", MODEL_NAME, inst->name,
                      function);
    }
    return fmi2Error;
}

/* The stubs below name their parameters only to match the FMI prototypes: none is used. */
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    return unsupported(c, "fmi2GetDirectionalDerivative");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    return unsupported(c, "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}

#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
