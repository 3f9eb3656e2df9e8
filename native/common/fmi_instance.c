/*
 * fmi_instance.c -- the version-independent part of the FMI layers (see fmi_instance.h).
 *
 * Messages are the same byte for byte in both layers (and as the pythonfmu twins write them):
 * the function name is passed in by the layer where a message names one.
 */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "fmi_instance.h"

/* ---- the variable table, indexed by value reference ----------------------------------------- */

#define REAL_INFO(vr, name_, caus, var, start, lo, hi, lo_text, hi_text, unit) \
    [vr] = {#name_, TYPE_REAL, caus, var, offsetof(ModelVariables, name_), lo, hi, lo_text, hi_text, unit},
#define INTEGER_INFO(vr, name_, caus, var, start, lo, hi, lo_text, hi_text, unit) \
    [vr] = {#name_, TYPE_INTEGER, caus, var, offsetof(ModelVariables, name_), lo, hi, lo_text, hi_text, unit},
#define BOOLEAN_INFO(vr, name_, caus, var, start) \
    [vr] = {#name_, TYPE_BOOLEAN, caus, var, offsetof(ModelVariables, name_), 0, 1, "0", "1", ""},
#define STRING_INFO(vr, name_, caus, var, start) \
    [vr] = {#name_, TYPE_STRING, caus, var, offsetof(ModelVariables, name_), 0, 0, "", "", ""},

const VarInfo VARIABLES[MODEL_N_VARIABLES] = {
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

char *slot_of(Instance *inst, const VarInfo *info)
{
    return (char *)&inst->model.v + info->offset;
}

double real_of(Instance *inst, const VarInfo *info)
{
    double value;
    memcpy(&value, slot_of(inst, info), sizeof value);
    return value;
}

int int_of(Instance *inst, const VarInfo *info)
{
    int value;
    memcpy(&value, slot_of(inst, info), sizeof value);
    return value;
}

int read_real(Instance *inst, const char *function, const VarInfo *info, double *value)
{
    char text[32];
    *value = real_of(inst, info);
    if (info->causality != MODEL_OUTPUT || isfinite(*value)) {
        return 1;
    }
    log_formatted(inst, MODEL_ERROR, "%s '%s': %s: output %s = %s%s is not finite: refused", MODEL_NAME, inst->name,
                  function, info->name, model_repr(*value, text), info->unit_text);
    return 0;
}

/* The inputs a model computes with (native/include/model.h): each finite and inside its declared
 * [min, max], the first violation in value-reference order described as the Python flavour does. */
int model_inputs_valid(const Model *m, char *msg, size_t size)
{
    Instance *inst = (Instance *)m->layer;
    size_t i;
    char text[32];
    for (i = 0; i < MODEL_N_VARIABLES; i++) {
        const VarInfo *info = &VARIABLES[i];
        double value;
        if (info->causality != MODEL_INPUT || info->type != TYPE_REAL) {
            continue;
        }
        value = real_of(inst, info);
        if (!isfinite(value)) {
            snprintf(msg, size, "input %s = %s%s must be finite", info->name, model_repr(value, text), info->unit_text);
            return 0;
        }
        if (!(info->min <= value && value <= info->max)) {
            snprintf(msg, size, "input %s = %s%s is outside the allowed range [%s, %s]%s", info->name,
                     model_repr(value, text), info->unit_text, info->min_text, info->max_text, info->unit_text);
            return 0;
        }
    }
    return 1;
}

void set_real(Instance *inst, const VarInfo *info, double value)
{
    memcpy(slot_of(inst, info), &value, sizeof value);
    mark_set(inst, info);
}

void set_int(Instance *inst, const VarInfo *info, int value)
{
    memcpy(slot_of(inst, info), &value, sizeof value);
    mark_set(inst, info);
}

void set_string(Instance *inst, const VarInfo *info, const char *value)
{
    memmove(slot_of(inst, info), value, strlen(value) + 1);
    mark_set(inst, info);
}

/* ---- life cycle ----------------------------------------------------------------------------- */

void instance_start(Instance *inst, EmitFunction emit, const char *name, int logging_on)
{
    inst->emit = emit;
    strncpy(inst->name, name, sizeof inst->name - 1);
    inst->logging_on = logging_on;
    inst->model.instance_name = inst->name;
    inst->model.resource_dir = inst->resources;
    inst->model.layer = inst;
    set_start_values(&inst->model.v);
    model_reset(&inst->model);
    inst->state = STATE_INSTANTIATED;
    inst->parameters_changed = 1;
}

void instance_reset(Instance *inst)
{
    set_start_values(&inst->model.v);
    model_reset(&inst->model);
    inst->state = STATE_INSTANTIATED;
    inst->built = 0;
    inst->parameters_changed = 1;
    inst->outputs_stale = 0;
    inst->failure[0] = '\0';
    inst->start_time = inst->time = 0.0;
}

/* ---- logging -------------------------------------------------------------------------------- */

static const char *category_of(ModelStatus status)
{
    switch (status) {
    case MODEL_DISCARD: return "logStatusDiscard";
    case MODEL_ERROR: return "logStatusError";
    default: return "logAll";
    }
}

void instance_emit(Instance *inst, ModelStatus status, const char *text)
{
    if (status == MODEL_OK && !inst->logging_on) {
        return; /* errors are always reported; information only when logging is on */
    }
    inst->emit(inst, status, category_of(status), text);
}

void log_formatted(Instance *inst, ModelStatus status, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vsnprintf(inst->message, sizeof inst->message, format, args);
    va_end(args);
    instance_emit(inst, status, inst->message);
}

void model_log(const Model *m, ModelStatus status, const char *format, ...)
{
    Instance *inst = (Instance *)m->layer;
    va_list args;
    va_start(args, format);
    vsnprintf(inst->message, sizeof inst->message, format, args);
    va_end(args);
    instance_emit(inst, status == MODEL_OK ? MODEL_OK : status == MODEL_DISCARD ? MODEL_DISCARD : MODEL_ERROR,
                  inst->message);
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

const char *state_name(State state)
{
    switch (state) {
    case STATE_INSTANTIATED: return "Instantiated";
    case STATE_INITIALIZATION: return "Initialization Mode";
    case STATE_STEP_MODE: return "Step Mode";
    case STATE_FAILED: return "Error (a failed initialisation or step)";
    default: return "Terminated";
    }
}

int allowed(Instance *inst, const char *function, unsigned states)
{
    if (states & IN(inst->state)) {
        return 1;
    }
    log_formatted(inst, MODEL_ERROR, "%s '%s': %s is not allowed in state %s", MODEL_NAME, inst->name, function,
                  state_name(inst->state));
    return 0;
}

int arrays_ok(Instance *inst, const char *function, const void *vr, size_t nvr, const void *values)
{
    if (nvr > 0 && (vr == NULL || values == NULL)) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s called with a NULL %s for %u variables", MODEL_NAME,
                      inst->name, function, vr == NULL ? "value-reference array" : "value array",
                      (unsigned)nvr);
        return 0;
    }
    return 1;
}

int settable(Instance *inst, const char *function, const VarInfo *info)
{
    int ok;
    if (info->causality == MODEL_OUTPUT || info->causality == MODEL_LOCAL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: %s is an output and cannot be set", MODEL_NAME, inst->name,
                      function, info->name);
        return 0;
    }
    if (inst->state == STATE_INSTANTIATED || inst->state == STATE_INITIALIZATION) {
        return 1;
    }
    ok = inst->state == STATE_STEP_MODE && (info->causality == MODEL_INPUT || info->variability == MODEL_TUNABLE);
    if (!ok) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: %s cannot be set in state %s%s", MODEL_NAME, inst->name,
                      function, info->name, state_name(inst->state),
                      info->causality == MODEL_PARAMETER ? " (a fixed parameter is set before initialisation)" : "");
    }
    return ok;
}

int string_ok(Instance *inst, const char *function, const VarInfo *info, const char *value)
{
    if (value == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: NULL value for %s", MODEL_NAME, inst->name, function,
                      info->name);
        return 0;
    }
    if (strlen(value) >= MODEL_STRING_CAPACITY) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: the value of %s has %u bytes, at most %d are allowed",
                      MODEL_NAME, inst->name, function, info->name, (unsigned)strlen(value),
                      MODEL_STRING_CAPACITY - 1);
        return 0;
    }
    return 1;
}

void mark_set(Instance *inst, const VarInfo *info)
{
    if (info->causality == MODEL_INPUT) {
        inst->outputs_stale = 1;
    } else {
        inst->parameters_changed = 1;
    }
}

int set_debug_logging(Instance *inst, const char *function, int logging_on, size_t n,
                      const char *const categories[])
{
    static const char *const KNOWN[] = {"logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal",
                                        "logAll"};
    size_t i, k;
    if (n > 0 && categories == NULL) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s called with a NULL category array", MODEL_NAME, inst->name,
                      function);
        return 0;
    }
    for (i = 0; i < n; i++) {
        int known = 0;
        for (k = 0; k < sizeof KNOWN / sizeof KNOWN[0]; k++) {
            known |= categories[i] != NULL && strcmp(categories[i], KNOWN[k]) == 0;
        }
        if (!known) {
            log_formatted(inst, MODEL_ERROR, "%s '%s': %s: unknown log category %s", MODEL_NAME, inst->name,
                          function, categories[i] != NULL ? categories[i] : "(NULL)");
            return 0;
        }
    }
    inst->logging_on = logging_on ? 1 : 0;
    return 1;
}

int set_experiment(Instance *inst, const char *function, double start_time, int stop_time_defined, double stop_time)
{
    if (!isfinite(start_time) || (stop_time_defined && !(stop_time >= start_time))) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s: start time %g s and stop time %g s must be finite with "
                      "stop >= start", MODEL_NAME, inst->name, function, start_time, stop_time);
        return 0;
    }
    inst->start_time = inst->time = start_time;
    return 1;
}

/* ---- building the model --------------------------------------------------------------------- */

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

/* The declared [min, max] check of every Real (Float64) and Integer (Int32) parameter
 * (fmu_support.slave's declared_range_violation): the first violation, in value-reference order,
 * fails the build. */
static int parameters_in_range(Instance *inst)
{
    size_t i;
    char text[32];
    for (i = 0; i < MODEL_N_VARIABLES; i++) {
        const VarInfo *info = &VARIABLES[i];
        const char *base = slot_of(inst, info);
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

int instance_build(Instance *inst)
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

void refresh_outputs(Instance *inst)
{
    if (inst->state == STATE_INITIALIZATION && inst->parameters_changed) {
        instance_build(inst);
    }
    if (inst->outputs_stale && inst->built &&
        (inst->state == STATE_INITIALIZATION || inst->state == STATE_STEP_MODE)) {
        model_evaluate(&inst->model);
        inst->outputs_stale = 0;
    }
}

void instance_enter_initialization(Instance *inst)
{
    inst->state = STATE_INITIALIZATION;
    inst->time = inst->start_time;
    /* build now, so that outputs read in Initialization Mode are the initial values */
    instance_build(inst);
}

int instance_exit_initialization(Instance *inst, const char *function)
{
    if (!allowed(inst, function, IN(STATE_INITIALIZATION))) {
        return 0;
    }
    if (!inst->built || inst->parameters_changed) {
        instance_build(inst);
    }
    if (!inst->built) {
        inst->state = STATE_FAILED;
        instance_emit(inst, MODEL_ERROR, inst->failure);
        return 0;
    }
    refresh_outputs(inst);
    inst->state = STATE_STEP_MODE; /* FMI 3: no Event Mode (eventModeUsed is false) */
    return 1;
}

int instance_terminate(Instance *inst, const char *function)
{
    if (!allowed(inst, function, IN(STATE_STEP_MODE) | IN(STATE_FAILED))) {
        return 0;
    }
    inst->state = STATE_TERMINATED;
    return 1;
}

/* ---- stepping ------------------------------------------------------------------------------- */

ModelStatus instance_do_step(Instance *inst, const char *function, double t, double h)
{
    ModelStatus status;
    if (inst->state == STATE_FAILED && inst->failure[0] != '\0') {
        log_formatted(inst, MODEL_ERROR, "cannot step: %s", inst->failure);
        return MODEL_ERROR;
    }
    if (!allowed(inst, function, IN(STATE_STEP_MODE))) {
        return MODEL_ERROR;
    }
    if (!(isfinite(h) && h > 0.0)) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': communication step size %g s must be finite and > 0", MODEL_NAME,
                      inst->name, h);
        return MODEL_ERROR;
    }
    /* the host's time must be the end of the previous step (rounding of t0 + n h tolerated) */
    if (!isfinite(t) || fabs(t - inst->time) > 1e-6 * h + 8.0 * DBL_EPSILON * fabs(inst->time)) {
        log_formatted(inst, MODEL_ERROR, "%s '%s': %s at t = %.17g s, but the previous step ended at t = %.17g s",
                      MODEL_NAME, inst->name, function, t, inst->time);
        return MODEL_ERROR;
    }
    status = model_do_step(&inst->model, t, h);
    if (status == MODEL_OK) {
        inst->time = t + h;
        inst->outputs_stale = 0; /* the step committed the outputs of this sample */
        return MODEL_OK;
    }
    if (status == MODEL_DISCARD) {
        return MODEL_DISCARD; /* state kept at t */
    }
    inst->state = STATE_FAILED;
    snprintf(inst->failure, sizeof inst->failure, "%s '%s': a step failed at t = %g s", MODEL_NAME, inst->name, t);
    return MODEL_ERROR;
}
