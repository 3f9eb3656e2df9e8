/* plan_loop.c: the master's communication-step loop over FMI 2.0 co-simulation instances, in C.
 *
 * orchestration/master.py builds the exchange of one communication point as a plan: a list of
 * operations "read these outputs of instance i into these slots of the value cache" and "set these
 * inputs of instance i from these slots". This file executes that plan over steps k_from..k_to of
 * the grid t_k = t0 + k*h exactly as Master._loop does (same FMI calls, same order, same values):
 *
 *     for k: plan (the first plan at k = 0), record [t_k, cache] as row k, then, unless k is the
 *            last step, fmi2DoStep(t_k, h) of every instance in order.
 *
 * Nothing is allocated and nothing is printed; the caller (orchestration/c_loop.py) owns every
 * buffer. On a status worse than fmi2Warning the loop stops and reports where (see plan_result). */
#include <stddef.h>

typedef int (*get_real_fn)(void *instance, const unsigned int vr[], size_t nvr, double value[]);
typedef int (*set_real_fn)(void *instance, const unsigned int vr[], size_t nvr, const double value[]);
typedef int (*do_step_fn)(void *instance, double t, double h, int no_set_fmu_state_prior);

#define OP_READ 0
#define OP_WRITE 1
#define STATUS_WARNING 1
#define MAX_VALUES 256 /* values of one operation; the Python side checks before calling */

typedef struct {
    int kind;                 /* OP_READ: fmi2GetReal into cache slots; OP_WRITE: fmi2SetReal from them */
    void *function;           /* the instance's fmi2GetReal or fmi2SetReal */
    void *instance;           /* fmi2Component */
    int count;                /* number of value references */
    const unsigned int *vrs;  /* count value references */
    const int *slots;         /* count cache indices */
} plan_op;

typedef struct {
    int rows;          /* rows recorded (k_to + 1 on success) */
    int failed_kind;   /* -1 none, OP_READ / OP_WRITE: failed_index is an operation; 2: a step */
    int failed_index;  /* the operation (in its plan) or the instance (in the step order) */
    int status;        /* its fmi2Status */
    int step;          /* k at which it failed */
} plan_result;

static int run_op(const plan_op *op, double *cache)
{
    double values[MAX_VALUES];
    int j, status;
    if (op->kind == OP_READ) {
        status = ((get_real_fn)op->function)(op->instance, op->vrs, (size_t)op->count, values);
        if (status <= STATUS_WARNING)
            for (j = 0; j < op->count; j++)
                cache[op->slots[j]] = values[j];
        return status;
    }
    for (j = 0; j < op->count; j++)
        values[j] = cache[op->slots[j]];
    return ((set_real_fn)op->function)(op->instance, op->vrs, (size_t)op->count, values);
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

/* Steps k_from..k_to (k_to <= steps) of a run of `steps` steps; `rows` holds (steps + 1) rows of
 * (1 + width) doubles (time, then the cache). Returns 0, or the failing fmi2Status. */
int plan_run(const plan_op *first, int n_first, const plan_op *plan, int n_plan, void *const *step_functions,
             void *const *instances, int n_instances, double *cache, int width, double *rows, double t0, double h,
             int k_from, int k_to, int steps, plan_result *result)
{
    int k, i, j, status, failed = 0;
    result->failed_kind = -1;
    result->rows = k_from;
    for (k = k_from; k <= k_to; k++) {
        const double t = t0 + k * h;
        const plan_op *ops = k ? plan : first;
        double *row = rows + (size_t)k * (size_t)(width + 1);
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
        result->rows = k + 1;
        if (k == steps)
            break;
        for (i = 0; i < n_instances; i++) {
            status = ((do_step_fn)step_functions[i])(instances[i], t, h, 1);
            if (status > STATUS_WARNING) {
                result->failed_kind = 2;
                result->failed_index = i;
                result->status = status;
                result->step = k;
                return status;
            }
        }
    }
    return 0;
}
