/*
 * fmi2_layer.c -- the FMI 2.0 co-simulation layer shared by every native model.
 *
 * All FMI plumbing lives here: the instance and its state machine (FMI 2.0 §4.2.4), argument
 * checks, the value-reference table built from the generated variables.h, start values, the
 * declared-range check of parameters (same messages as fmu_support.slave), time bookkeeping and
 * logging. The model (native/<model>/model.c) sees only native/include/model.h.
 *
 * Every entry point checks its arguments and the state it is called in; a misuse is logged and
 * answered with fmi2Error, never a crash. Nothing is allocated after fmi2Instantiate, and
 * fmi2DoStep does no I/O (messages go to the host's logger callback).
 */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "model.h"

#define LOG_CAPACITY 2048
#define PATH_CAPACITY 4096
#define NAME_CAPACITY 256

typedef enum {
    STATE_INSTANTIATED,
    STATE_INITIALIZATION,
    STATE_STEP_COMPLETE, /* includes a step that returned fmi2Discard (state kept) */
    STATE_FAILED,        /* initialisation or a step failed: only reads, reset and free */
    STATE_TERMINATED
} State;

typedef struct Instance {
    Model model;
    fmi2CallbackFunctions callbacks; /* a copy: the host's struct need not outlive the call */
    char name[NAME_CAPACITY];
    char resources[PATH_CAPACITY];
    State state;
    int logging_on;
    int built;               /* model_initialize succeeded on the current parameters */
    int parameters_changed;  /* a parameter was set since the last build */
    int outputs_stale;       /* an input was set since the last evaluation or step */
    int step_refused;        /* the last fmi2DoStep was discarded: the model asks to end the run */
    double start_time;
    double time;             /* end of the last completed step (or the start time) */
    char failure[LOG_CAPACITY]; /* why the model cannot step ("" if it can) */
    char message[LOG_CAPACITY]; /* formatting buffer of model_log */
    char escaped[2 * LOG_CAPACITY]; /* the message with every '%' doubled (see emit) */
} Instance;

/* ---- the variable table, indexed by value reference ----------------------------------------- */

typedef enum { TYPE_REAL, TYPE_INTEGER, TYPE_BOOLEAN, TYPE_STRING } VarType;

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
    [vr] = {#name_, TYPE_REAL, caus, var, offsetof(ModelVariables, name_), lo, hi, lo_text, hi_text, unit},
#define INTEGER_INFO(vr, name_, caus, var, start, lo, hi, lo_text, hi_text, unit) \
    [vr] = {#name_, TYPE_INTEGER, caus, var, offsetof(ModelVariables, name_), lo, hi, lo_text, hi_text, unit},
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

static const char *category_of(fmi2Status status)
{
    switch (status) {
    case fmi2Warning: return "logStatusWarning";
    case fmi2Discard: return "logStatusDiscard";
    case fmi2Error: return "logStatusError";
    case fmi2Fatal: return "logStatusFatal";
    default: return "logAll";
    }
}

/* The logger's message argument is a printf format (FMI 2.0 §2.1.5), and some hosts (FMPy) show
 * it without formatting: so the finished text is passed as the format, with '%' doubled, and no
 * further arguments. */
static void emit(Instance *inst, fmi2Status status, const char *text)
{
    size_t n = 0;
    if (inst->callbacks.logger == NULL) {
        return;
    }
    if (status == fmi2OK && !inst->logging_on) {
        return; /* errors are always reported; information only when logging is on */
    }
    for (; *text && n + 2 < sizeof inst->escaped; text++) {
        if (*text == '%') {
            inst->escaped[n++] = '%';
        }
        inst->escaped[n++] = *text;
    }
    inst->escaped[n] = '\0';
    inst->callbacks.logger(inst->callbacks.componentEnvironment, inst->name, status, category_of(status),
                           inst->escaped);
}

static void log_formatted(Instance *inst, fmi2Status status, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static void log_formatted(Instance *inst, fmi2Status status, const char *format, ...)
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
    emit(inst, status == MODEL_OK ? fmi2OK : status == MODEL_DISCARD ? fmi2Discard : fmi2Error, inst->message);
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
    case STATE_STEP_COMPLETE: return "Step Mode";
    case STATE_FAILED: return "Error (a failed initialisation or step)";
    default: return "Terminated";
    }
}

/* States as bit masks, for "allowed in" tests. */
#define IN(state) (1u << (state))
#define SETUP (IN(STATE_INSTANTIATED) | IN(STATE_INITIALIZATION))
#define READABLE (IN(STATE_INITIALIZATION) | IN(STATE_STEP_COMPLETE) | IN(STATE_FAILED) | IN(STATE_TERMINATED))

static int allowed(Instance *inst, const char *function, unsigned states)
{
    if (states & IN(inst->state)) {
        return 1;
    }
    log_formatted(inst, fmi2Error, "%s '%s': %s is not allowed in state %s", MODEL_NAME, inst->name, function,
                  state_name(inst->state));
    return 0;
}

/* The instance of a component, or NULL (nothing can be logged without one). */
static Instance *instance_of(fmi2Component c)
{
    return (Instance *)c;
}

static int arrays_ok(Instance *inst, const char *function, const fmi2ValueReference vr[], size_t nvr,
                     const void *values)
{
    if (nvr > 0 && (vr == NULL || values == NULL)) {
        log_formatted(inst, fmi2Error, "%s '%s': %s called with a NULL %s for %u variables", MODEL_NAME,
                      inst->name, function, vr == NULL ? "value-reference array" : "value array",
                      (unsigned)nvr);
        return 0;
    }
    return 1;
}

static const VarInfo *lookup(Instance *inst, const char *function, fmi2ValueReference vr, VarType type)
{
    static const char *const TYPE_NAMES[] = {"a Real", "an Integer", "a Boolean", "a String"};
    const VarInfo *info;
    if (vr >= MODEL_N_VARIABLES) {
        log_formatted(inst, fmi2Error, "%s '%s': %s: unknown value reference %u (this FMU has 0..%d)", MODEL_NAME,
                      inst->name, function, (unsigned)vr, MODEL_N_VARIABLES - 1);
        return NULL;
    }
    info = &VARIABLES[vr];
    if (info->type != type) {
        log_formatted(inst, fmi2Error, "%s '%s': %s: value reference %u is %s, %s variable", MODEL_NAME, inst->name,
                      function, (unsigned)vr, info->name, TYPE_NAMES[info->type]);
        return NULL;
    }
    return info;
}

/* Whether the host may set this variable now (FMI 2.0 §4.2.4, table of fmi2SetXXX). */
static int settable(Instance *inst, const char *function, const VarInfo *info)
{
    int ok;
    if (info->causality == MODEL_OUTPUT || info->causality == MODEL_LOCAL) {
        log_formatted(inst, fmi2Error, "%s '%s': %s: %s is an output and cannot be set", MODEL_NAME, inst->name,
                      function, info->name);
        return 0;
    }
    if (inst->state == STATE_INSTANTIATED || inst->state == STATE_INITIALIZATION) {
        return 1;
    }
    ok = inst->state == STATE_STEP_COMPLETE &&
         (info->causality == MODEL_INPUT || info->variability == MODEL_TUNABLE);
    if (!ok) {
        log_formatted(inst, fmi2Error, "%s '%s': %s: %s cannot be set in state %s%s", MODEL_NAME, inst->name,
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

/* The declared [min, max] check of every Real and Integer parameter (fmu_support.slave's
 * declared_range_violation): the first violation, in value-reference order, fails the build. */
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
        if (info->type == TYPE_REAL) {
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
        } else if (info->type == TYPE_INTEGER) {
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
        (inst->state == STATE_INITIALIZATION || inst->state == STATE_STEP_COMPLETE)) {
        model_evaluate(&inst->model);
        inst->outputs_stale = 0;
    }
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
    size_t n = 0;
    const char *c;
    va_list args;
    if (functions->logger == NULL) {
        return;
    }
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    for (c = text; *c && n + 2 < sizeof escaped; c++) {
        if (*c == '%') {
            escaped[n++] = '%';
        }
        escaped[n++] = *c;
    }
    escaped[n] = '\0';
    functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError", escaped);
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions *functions,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    Instance *inst;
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
    inst = (Instance *)calloc(1, sizeof *inst);
    if (inst == NULL) {
        REFUSE("%s '%s': out of memory", MODEL_NAME, name);
    }
#undef REFUSE
    inst->callbacks = *functions;
    strncpy(inst->name, name, sizeof inst->name - 1);
    resource_path(fmuResourceLocation, inst->resources, sizeof inst->resources);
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

void fmi2FreeInstance(fmi2Component c)
{
    free(instance_of(c)); /* NULL is allowed */
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[])
{
    static const char *const KNOWN[] = {"logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal",
                                        "logAll"};
    Instance *inst = instance_of(c);
    size_t i, k;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (nCategories > 0 && categories == NULL) {
        log_formatted(inst, fmi2Error, "%s '%s': fmi2SetDebugLogging called with a NULL category array", MODEL_NAME,
                      inst->name);
        return fmi2Error;
    }
    for (i = 0; i < nCategories; i++) {
        int known = 0;
        for (k = 0; k < sizeof KNOWN / sizeof KNOWN[0]; k++) {
            known |= categories[i] != NULL && strcmp(categories[i], KNOWN[k]) == 0;
        }
        if (!known) {
            log_formatted(inst, fmi2Error, "%s '%s': fmi2SetDebugLogging: unknown log category %s", MODEL_NAME,
                          inst->name, categories[i] != NULL ? categories[i] : "(NULL)");
            return fmi2Error;
        }
    }
    inst->logging_on = loggingOn ? 1 : 0;
    return fmi2OK;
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
    if (!isfinite(startTime) || (stopTimeDefined && !(stopTime >= startTime))) {
        log_formatted(inst, fmi2Error, "%s '%s': fmi2SetupExperiment: start time %g s and stop time %g s must be "
                      "finite with stop >= start", MODEL_NAME, inst->name, startTime, stopTime);
        return fmi2Error;
    }
    inst->start_time = inst->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Instance *inst = instance_of(c);
    if (inst == NULL || !allowed(inst, "fmi2EnterInitializationMode", IN(STATE_INSTANTIATED))) {
        return fmi2Error;
    }
    inst->state = STATE_INITIALIZATION;
    inst->time = inst->start_time;
    /* build now, so that outputs read in Initialization Mode are the initial values; a failure is
     * reported when initialisation ends (parameters may still change) */
    build(inst);
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Instance *inst = instance_of(c);
    if (inst == NULL || !allowed(inst, "fmi2ExitInitializationMode", IN(STATE_INITIALIZATION))) {
        return fmi2Error;
    }
    if (!inst->built || inst->parameters_changed) {
        build(inst);
    }
    if (!inst->built) {
        inst->state = STATE_FAILED;
        emit(inst, fmi2Error, inst->failure);
        return fmi2Error;
    }
    refresh_outputs(inst);
    inst->state = STATE_STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c)
{
    Instance *inst = instance_of(c);
    if (inst == NULL || !allowed(inst, "fmi2Terminate", IN(STATE_STEP_COMPLETE) | IN(STATE_FAILED))) {
        return fmi2Error;
    }
    inst->state = STATE_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c)
{
    Instance *inst = instance_of(c);
    if (inst == NULL) {
        return fmi2Error;
    }
    set_start_values(&inst->model.v);
    model_reset(&inst->model);
    inst->state = STATE_INSTANTIATED;
    inst->built = 0;
    inst->parameters_changed = 1;
    inst->outputs_stale = 0;
    inst->step_refused = 0;
    inst->failure[0] = '\0';
    inst->start_time = inst->time = 0.0;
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
        if (info == NULL) {
            return fmi2Error;
        }
        memcpy(&value[i], (const char *)&inst->model.v + info->offset, sizeof(double));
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
        int v;
        if (info == NULL) {
            return fmi2Error;
        }
        memcpy(&v, (const char *)&inst->model.v + info->offset, sizeof v);
        value[i] = v;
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
        int v;
        if (info == NULL) {
            return fmi2Error;
        }
        memcpy(&v, (const char *)&inst->model.v + info->offset, sizeof v);
        value[i] = v ? fmi2True : fmi2False;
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
        value[i] = (const char *)&inst->model.v + info->offset;
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    Instance *inst = instance_of(c);
    size_t i;
    if (inst == NULL || !allowed(inst, "fmi2SetReal", SETUP | IN(STATE_STEP_COMPLETE)) ||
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
        const VarInfo *info = &VARIABLES[vr[i]];
        memcpy((char *)&inst->model.v + info->offset, &value[i], sizeof(double));
        mark_set(inst, info);
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[])
{
    Instance *inst = instance_of(c);
    size_t i;
    if (inst == NULL || !allowed(inst, "fmi2SetInteger", SETUP | IN(STATE_STEP_COMPLETE)) ||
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
        const VarInfo *info = &VARIABLES[vr[i]];
        int v = value[i];
        memcpy((char *)&inst->model.v + info->offset, &v, sizeof v);
        mark_set(inst, info);
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[])
{
    Instance *inst = instance_of(c);
    size_t i;
    if (inst == NULL || !allowed(inst, "fmi2SetBoolean", SETUP | IN(STATE_STEP_COMPLETE)) ||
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
        const VarInfo *info = &VARIABLES[vr[i]];
        int v = value[i] ? 1 : 0;
        memcpy((char *)&inst->model.v + info->offset, &v, sizeof v);
        mark_set(inst, info);
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[])
{
    Instance *inst = instance_of(c);
    size_t i;
    if (inst == NULL || !allowed(inst, "fmi2SetString", SETUP | IN(STATE_STEP_COMPLETE)) ||
        !arrays_ok(inst, "fmi2SetString", vr, nvr, value)) {
        return fmi2Error;
    }
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = lookup(inst, "fmi2SetString", vr[i], TYPE_STRING);
        if (info == NULL || !settable(inst, "fmi2SetString", info)) {
            return fmi2Error;
        }
        if (value[i] == NULL) {
            log_formatted(inst, fmi2Error, "%s '%s': fmi2SetString: NULL value for %s", MODEL_NAME, inst->name,
                          info->name);
            return fmi2Error;
        }
        if (strlen(value[i]) >= MODEL_STRING_CAPACITY) {
            log_formatted(inst, fmi2Error, "%s '%s': fmi2SetString: the value of %s has %u bytes, at most %d are "
                          "allowed", MODEL_NAME, inst->name, info->name, (unsigned)strlen(value[i]),
                          MODEL_STRING_CAPACITY - 1);
            return fmi2Error;
        }
    }
    for (i = 0; i < nvr; i++) {
        const VarInfo *info = &VARIABLES[vr[i]];
        char *target = (char *)&inst->model.v + info->offset;
        memmove(target, value[i], strlen(value[i]) + 1);
        mark_set(inst, info);
    }
    return fmi2OK;
}

/* ---- stepping ------------------------------------------------------------------------------- */

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    Instance *inst = instance_of(c);
    double t = currentCommunicationPoint, h = communicationStepSize;
    ModelStatus status;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (inst == NULL) {
        return fmi2Error;
    }
    if (inst->state == STATE_FAILED && inst->failure[0] != '\0') {
        log_formatted(inst, fmi2Error, "cannot step: %s", inst->failure);
        return fmi2Error;
    }
    if (!allowed(inst, "fmi2DoStep", IN(STATE_STEP_COMPLETE))) {
        return fmi2Error;
    }
    if (!(isfinite(h) && h > 0.0)) {
        log_formatted(inst, fmi2Error, "%s '%s': communication step size %g s must be finite and > 0", MODEL_NAME,
                      inst->name, h);
        return fmi2Error;
    }
    /* the host's time must be the end of the previous step (rounding of t0 + n h tolerated) */
    if (!isfinite(t) || fabs(t - inst->time) > 1e-6 * h + 8.0 * DBL_EPSILON * fabs(inst->time)) {
        log_formatted(inst, fmi2Error, "%s '%s': fmi2DoStep at t = %.17g s, but the previous step ended at "
                      "t = %.17g s", MODEL_NAME, inst->name, t, inst->time);
        return fmi2Error;
    }
    status = model_do_step(&inst->model, t, h);
    if (status == MODEL_OK) {
        inst->time = t + h;
        inst->outputs_stale = 0; /* the step committed the outputs of this sample */
        inst->step_refused = 0;
        return fmi2OK;
    }
    if (status == MODEL_DISCARD) {
        /* state kept at t; the same step would be refused again (e.g. the platform left the
         * workspace), so fmi2GetBooleanStatus(fmi2Terminated) now answers true: without it a host
         * such as FMPy's simulate_fmu retries the same step forever (FMI 3 sets terminateSimulation) */
        inst->step_refused = 1;
        return fmi2Discard;
    }
    inst->state = STATE_FAILED;
    snprintf(inst->failure, sizeof inst->failure, "%s '%s': a step failed at t = %g s", MODEL_NAME, inst->name, t);
    return fmi2Error;
}

fmi2Status fmi2CancelStep(fmi2Component c)
{
    Instance *inst = instance_of(c);
    if (inst != NULL) {
        log_formatted(inst, fmi2Error, "%s '%s': fmi2CancelStep: steps are synchronous, nothing to cancel",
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
        log_formatted(inst, fmi2Error, "%s '%s': %s called with a NULL value pointer", MODEL_NAME, inst->name,
                      function);
        return fmi2Error;
    }
    if (!allowed(inst, function, READABLE)) {
        return fmi2Error;
    }
    return fmi2OK;
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    fmi2Status ok = status_query(c, "fmi2GetStatus", value);
    if (ok != fmi2OK) {
        return ok;
    }
    if (s != fmi2DoStepStatus) {
        log_formatted(instance_of(c), fmi2Error, "%s '%s': fmi2GetStatus: status kind %d is not provided",
                      MODEL_NAME, instance_of(c)->name, (int)s);
        return fmi2Discard;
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
        log_formatted(instance_of(c), fmi2Error, "%s '%s': fmi2GetRealStatus: status kind %d is not provided",
                      MODEL_NAME, instance_of(c)->name, (int)s);
        return fmi2Discard;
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
    log_formatted(instance_of(c), fmi2Error, "%s '%s': fmi2GetIntegerStatus: no integer status is provided",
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
        log_formatted(instance_of(c), fmi2Error, "%s '%s': fmi2GetBooleanStatus: status kind %d is not provided",
                      MODEL_NAME, instance_of(c)->name, (int)s);
        return fmi2Discard;
    }
    *value = instance_of(c)->step_refused ? fmi2True : fmi2False; /* see fmi2DoStep */
    return fmi2OK;
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value)
{
    fmi2Status ok = status_query(c, "fmi2GetStringStatus", value);
    (void)s;
    if (ok != fmi2OK) {
        return ok;
    }
    log_formatted(instance_of(c), fmi2Error, "%s '%s': fmi2GetStringStatus: no string status is provided",
                  MODEL_NAME, instance_of(c)->name);
    return fmi2Discard;
}

/* ---- capabilities this FMU does not have (declared false in its modelDescription) ----------- */

static fmi2Status unsupported(fmi2Component c, const char *function)
{
    Instance *inst = instance_of(c);
    if (inst != NULL) {
        log_formatted(inst, fmi2Error, "%s '%s': %s is not supported by this FMU", MODEL_NAME, inst->name,
                      function);
    }
    return fmi2Error;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)FMUstate;
    return unsupported(c, "fmi2GetFMUstate");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    (void)FMUstate;
    return unsupported(c, "fmi2SetFMUstate");
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    (void)FMUstate;
    return unsupported(c, "fmi2FreeFMUstate");
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size)
{
    (void)FMUstate;
    (void)size;
    return unsupported(c, "fmi2SerializedFMUstateSize");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serializedState[], size_t size)
{
    (void)FMUstate;
    (void)serializedState;
    (void)size;
    return unsupported(c, "fmi2SerializeFMUstate");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[], size_t size,
                                   fmi2FMUstate *FMUstate)
{
    (void)serializedState;
    (void)size;
    (void)FMUstate;
    return unsupported(c, "fmi2DeSerializeFMUstate");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                        const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                        const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    (void)vUnknown_ref;
    (void)nUnknown;
    (void)vKnown_ref;
    (void)nKnown;
    (void)dvKnown;
    (void)dvUnknown;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Integer order[], const fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2Integer order[], fmi2Real value[])
{
    (void)vr;
    (void)nvr;
    (void)order;
    (void)value;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}
