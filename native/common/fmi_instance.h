/*
 * fmi_instance.h -- the part of an FMU instance that does not depend on the FMI version.
 *
 * native/fmi2/fmi2_layer.c and native/fmi3/fmi3_layer.c both embed an Instance as the first
 * member of their own instance struct and keep only the version's entry points, argument types
 * and logger call. Shared here: the state machine's states and their names, the variable table
 * (generated variables.h) with its start values, the set permission, the declared-range check of
 * parameters, the (re)build and output refresh of the model, the stepping checks, the logging
 * glue behind model_log / model_fail (native/include/model.h).
 *
 * Nothing here allocates, and only the host's logger callback (through Instance.emit) does I/O.
 */
#ifndef FMI_INSTANCE_H
#define FMI_INSTANCE_H

#include <stddef.h>

#include "model.h"

#define LOG_CAPACITY 2048
#define PATH_CAPACITY 4096
#define NAME_CAPACITY 256

typedef enum {
    STATE_INSTANTIATED,
    STATE_INITIALIZATION,
    STATE_STEP_MODE,  /* includes a step that was discarded (state kept) */
    STATE_FAILED,     /* initialisation or a step failed: only reads, reset and free */
    STATE_TERMINATED
} State;

/* States as bit masks, for "allowed in" tests. */
#define IN(state) (1u << (state))
#define SETUP (IN(STATE_INSTANTIATED) | IN(STATE_INITIALIZATION))
#define SETTABLE_STATES (SETUP | IN(STATE_STEP_MODE))
#define READABLE (IN(STATE_INITIALIZATION) | IN(STATE_STEP_MODE) | IN(STATE_FAILED) | IN(STATE_TERMINATED))

/* The variable types; each layer names them in its own words (Real / Float64, ...). TYPE_OTHER
 * is a type no variable has (FMI 3's Float32, Int8, ...). */
typedef enum { TYPE_REAL, TYPE_INTEGER, TYPE_BOOLEAN, TYPE_STRING, TYPE_OTHER } VarType;

typedef struct {
    const char *name;
    VarType type;
    int causality;
    int variability;
    size_t offset; /* of the member in ModelVariables */
    double min, max;
    const char *min_text, *max_text, *unit_text;
} VarInfo;

/* indexed by value reference */
extern const VarInfo VARIABLES[MODEL_N_VARIABLES];

typedef struct Instance Instance;

/* Hand a finished message to the host's logger, in the version's status type and text rules. */
typedef void (*EmitFunction)(Instance *inst, ModelStatus status, const char *category, const char *text);

struct Instance {
    Model model;
    EmitFunction emit;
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
};

/* After the layer allocated (zeroed) the instance and filled inst->resources: name, logging,
 * start values, model_reset, state Instantiated. */
void instance_start(Instance *inst, EmitFunction emit, const char *name, int logging_on);

/* fmiXReset: start values, model_reset, state Instantiated, time 0. */
void instance_reset(Instance *inst);

/* Log a message (MODEL_OK: only when logging is on; errors always). */
void instance_emit(Instance *inst, ModelStatus status, const char *text);
void log_formatted(Instance *inst, ModelStatus status, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Whether `function` may be called in the current state (logged if not). */
int allowed(Instance *inst, const char *function, unsigned states);
const char *state_name(State state);

/* nvr > 0 needs both arrays (logged if one is NULL). */
int arrays_ok(Instance *inst, const char *function, const void *vr, size_t nvr, const void *values);

/* Whether the host may set this variable now (the co-simulation state machine of FMI 2.0 §4.2.4 and
 * FMI 3.0 §4.2.4 agree on it). */
int settable(Instance *inst, const char *function, const VarInfo *info);

/* The storage of a variable inside the model. */
char *slot_of(Instance *inst, const VarInfo *info);

/* The value of a Real or of an Integer / Boolean variable (Booleans are stored as int 0 or 1). */
double real_of(Instance *inst, const VarInfo *info);
int int_of(Instance *inst, const VarInfo *info);

/* A Real read by the host (fmi2GetReal, fmi3GetFloat64): 1 with *value set, or 0 (logged) for an
 * output that is not finite. No output leaves the FMU with OK unless it is finite: a model that
 * cannot compute an output (a bad input, an overflow) logs why and leaves NaN there, and the read
 * is refused with Error (FMI 2.0 §2.1.3 allows fmi2Discard from fmi2GetReal only in Model
 * Exchange; FMI 3.0 §2.2.3: the output values are then undefined). The instance stays usable: a
 * host may set other inputs and read again. */
int read_real(Instance *inst, const char *function, const VarInfo *info, double *value);

/* Store a value the host set (after settable and, for a String, string_ok) and mark_set it. */
void set_real(Instance *inst, const VarInfo *info, double value);
void set_int(Instance *inst, const VarInfo *info, int value);
void set_string(Instance *inst, const VarInfo *info, const char *value);

/* A String value the host wants to set: not NULL and short enough (logged if not). */
int string_ok(Instance *inst, const char *function, const VarInfo *info, const char *value);

/* Record that a variable was set (an input makes the outputs stale, a parameter the build). */
void mark_set(Instance *inst, const VarInfo *info);

/* Before an output is read: rebuild after a parameter change in Initialization Mode, then
 * evaluate the feed-through outputs on the inputs set since the last evaluation. */
void refresh_outputs(Instance *inst);

/* fmiXSetDebugLogging: every category known (else logged, 0), then logging on or off. */
int set_debug_logging(Instance *inst, const char *function, int logging_on, size_t n,
                      const char *const categories[]);

/* The start time [s] of the experiment, checked against the stop time [s] when defined (logged
 * if not finite or stop < start); the time of the instance starts there. */
int set_experiment(Instance *inst, const char *function, double start_time, int stop_time_defined, double stop_time);

/* Check the parameters and build the model (model_initialize); 0 with the reason in inst->failure. */
int instance_build(Instance *inst);

/* Enter Initialization Mode at inst->start_time and build the model (a failure is reported when
 * initialisation ends: parameters may still change). */
void instance_enter_initialization(Instance *inst);

/* Leave Initialization Mode for Step Mode; 0 (logged) if not in Initialization Mode, or if the
 * model cannot be built (then state Failed). */
int instance_exit_initialization(Instance *inst, const char *function);

/* Step Mode or Failed -> Terminated; 0 (logged) in another state. */
int instance_terminate(Instance *inst, const char *function);

/* Check and do one step [t, t + h] s: MODEL_OK (time advanced), MODEL_DISCARD (state kept at t)
 * or MODEL_ERROR (logged misuse, or a failed step: state Failed). */
ModelStatus instance_do_step(Instance *inst, const char *function, double t, double h);

#endif
