/* plan_loop.c: the master's communication-step loop over FMI 2.0 and FMI 3.0 co-simulation
 * instances, in C.
 *
 * orchestration/master.py builds the exchange of one communication point as a plan: a list of
 * operations "read these outputs of instance i into these slots of the value cache" and "set these
 * inputs of instance i from these slots". This file executes that plan over steps k_from..k_to of
 * the grid t_k = t0 + k*h exactly as Master._loop does (same FMI calls, same order, same values):
 *
 *     for k: plan (the first plan at k = 0), record [t_k, cache] as row k - row_step, then, unless
 *            k is the last step, fmi2DoStep(t_k, h) of every instance in order.
 *
 * The time is computed from the step index, never accumulated: a run continued from a checkpoint
 * at step n (row_step = n, its rows start there) steps on the same grid as the uninterrupted run.
 *
 * Nothing is allocated and nothing is printed; the caller (orchestration/c_loop.py) owns every
 * buffer. On a status worse than fmi2Warning the loop stops and reports where (see plan_result). */
#include <stdbool.h>
#include <stddef.h>

/* Any FMI function, as the caller's ctypes hands it over; cast back to its own signature below
 * (ISO C allows a cast between function pointer types, not between void * and one). */
typedef void (*fmi_function)(void);

/* FMI 2.0: fmi2GetReal, fmi2SetReal, fmi2DoStep (fmi2Boolean is an int) */
typedef int (*get_real_fn)(void *instance, const unsigned int vr[], size_t nvr, double value[]);
typedef int (*set_real_fn)(void *instance, const unsigned int vr[], size_t nvr, const double value[]);
typedef int (*do_step_fn)(void *instance, double t, double h, int no_set_fmu_state_prior);
/* FMI 3.0: fmi3GetFloat64, fmi3SetFloat64 (with nValues), fmi3DoStep (fmi3Boolean is a bool) */
typedef int (*get_float64_fn)(void *instance, const unsigned int vr[], size_t nvr, double value[], size_t nvalues);
typedef int (*set_float64_fn)(void *instance, const unsigned int vr[], size_t nvr, const double value[],
                              size_t nvalues);
typedef int (*do_step3_fn)(void *instance, double t, double h, bool no_set_fmu_state_prior, bool *event_needed,
                           bool *terminate, bool *early_return, double *last_time);

#define OP_READ 0
#define OP_WRITE 1
#define FAILED_STEP 2      /* a do-step returned a status worse than warning */
#define FAILED_TERMINATE 3 /* an FMI 3.0 do-step asked to terminate the simulation */
#define STATUS_WARNING 1
#define MAX_VALUES 256 /* values of one operation; the Python side checks before calling */

typedef struct {
    int kind;                 /* OP_READ: get the values into cache slots; OP_WRITE: set them from there */
    int fmi_major;            /* 2 or 3: which signature `function` has */
    fmi_function function;    /* the instance's fmi2GetReal / fmi2SetReal or fmi3GetFloat64 / fmi3SetFloat64 */
    void *instance;           /* fmi2Component */
    int count;                /* number of value references */
    const unsigned int *vrs;  /* count value references */
    const int *slots;         /* count cache indices */
} plan_op;

typedef struct {
    int rows;          /* rows recorded (k_to + 1 - row_step on success) */
    int failed_kind;   /* -1 none, OP_READ / OP_WRITE: failed_index is an operation; FAILED_STEP,
                          FAILED_TERMINATE: failed_index is an instance */
    int failed_index;  /* the operation (in its plan) or the instance (in the step order) */
    int status;        /* its fmi2Status */
    int step;          /* k at which it failed */
} plan_result;

static int run_op(const plan_op *op, double *cache)
{
    double values[MAX_VALUES];
    int j, status;
    const size_t n = (size_t)op->count;
    if (op->kind == OP_READ) {
        status = op->fmi_major == 3 ? ((get_float64_fn)op->function)(op->instance, op->vrs, n, values, n)
                                    : ((get_real_fn)op->function)(op->instance, op->vrs, n, values);
        if (status <= STATUS_WARNING)
            for (j = 0; j < op->count; j++)
                cache[op->slots[j]] = values[j];
        return status;
    }
    for (j = 0; j < op->count; j++)
        values[j] = cache[op->slots[j]];
    return op->fmi_major == 3 ? ((set_float64_fn)op->function)(op->instance, op->vrs, n, values, n)
                              : ((set_real_fn)op->function)(op->instance, op->vrs, n, values);
}

/* one do-step; FAILED_TERMINATE in *failed_kind if an FMI 3.0 instance asks to terminate */
static int do_step(int fmi_major, fmi_function function, void *instance, double t, double h, int *failed_kind)
{
    bool event_needed = false, terminate = false, early_return = false;
    double last_time = t;
    int status;
    if (fmi_major != 3)
        return ((do_step_fn)function)(instance, t, h, 1);
    status = ((do_step3_fn)function)(instance, t, h, true, &event_needed, &terminate, &early_return, &last_time);
    if (status <= STATUS_WARNING && terminate) {
        *failed_kind = FAILED_TERMINATE;
        return -1;
    }
    *failed_kind = FAILED_STEP;
    return status;
}

static int run_plan(const plan_op *ops, int n_ops, double *cache, int *failed)
{
    int i, status;
    for (i = 0; i < n_ops; i++) {
        status = run_op(&ops[i], cache);
        if (status > STATUS_WARNING) {
            *failed = i;
            return status;
        }
    }
    return 0;
}

/* Steps k_from..k_to (row_step <= k_from, k_to <= steps) of a run of `steps` steps whose rows
 * start at step row_step; `rows` holds (steps - row_step + 1) rows of (1 + width) doubles (time,
 * then the cache); instance i is FMI step_versions[i]. Returns 0, the failing status, or -1 when an
 * FMI 3.0 instance asked to terminate. */
int plan_run(const plan_op *first, int n_first, const plan_op *plan, int n_plan, const int *step_versions,
             const fmi_function *step_functions, void *const *instances, int n_instances, double *cache, int width,
             double *rows, double t0, double h, int k_from, int k_to, int steps, int row_step,
             plan_result *result)
{
    int k, i, j, status, failed = 0, failed_kind = FAILED_STEP;
    result->failed_kind = -1;
    result->rows = k_from - row_step;
    for (k = k_from; k <= k_to; k++) {
        const double t = t0 + k * h;
        const plan_op *ops = k ? plan : first;
        double *row = rows + (size_t)(k - row_step) * (size_t)(width + 1);
        status = run_plan(ops, k ? n_plan : n_first, cache, &failed);
        if (status) {
            result->failed_kind = ops[failed].kind;
            result->failed_index = failed;
            result->status = status;
            result->step = k;
            return status;
        }
        row[0] = t;
        for (j = 0; j < width; j++)
            row[j + 1] = cache[j];
        result->rows = k - row_step + 1;
        if (k == steps)
            break;
        for (i = 0; i < n_instances; i++) {
            status = do_step(step_versions[i], step_functions[i], instances[i], t, h, &failed_kind);
            if (status > STATUS_WARNING || status < 0) {
                result->failed_kind = failed_kind;
                result->failed_index = i;
                result->status = status;
                result->step = k;
                return status;
            }
        }
    }
    return 0;
}
