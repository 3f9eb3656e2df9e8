/* A C driver of orchestration/c/plan_loop.c over two small FMI-like instances, built by
 * tests/orchestration/test_c_loop.py under -fsanitize=address,undefined: a counter (FMI 2.0
 * signatures) whose output feeds an accumulator's input (ordered exchange), checked row by row,
 * with the accumulator on FMI 2.0 and on FMI 3.0 signatures; then a step that fails, and an FMI 3.0
 * step that asks to terminate.
 * Prints "ok" and exits 0, or names the first difference and exits 1. */
#include <stdio.h>

#include "plan_loop.c"

typedef struct {
    double value; /* output, value reference 0 */
    double input; /* input, value reference 1 */
    int fail_at;  /* the step count at which do_step returns fmi2Error (-1: never) */
    int steps;
} toy;

static int toy_get(void *instance, const unsigned int vr[], size_t nvr, double value[])
{
    const toy *t = instance;
    size_t i;
    for (i = 0; i < nvr; i++)
        value[i] = vr[i] == 0 ? t->value : t->input;
    return 0;
}

static int toy_set(void *instance, const unsigned int vr[], size_t nvr, const double value[])
{
    toy *t = instance;
    size_t i;
    for (i = 0; i < nvr; i++)
        if (vr[i] == 1)
            t->input = value[i];
    return 0;
}

static int toy_get3(void *instance, const unsigned int vr[], size_t nvr, double value[], size_t nvalues)
{
    return nvalues == nvr ? toy_get(instance, vr, nvr, value) : 3;
}

static int toy_set3(void *instance, const unsigned int vr[], size_t nvr, const double value[], size_t nvalues)
{
    return nvalues == nvr ? toy_set(instance, vr, nvr, value) : 3;
}

static int counter_step(void *instance, double time, double h, int no_prior)
{
    toy *t = instance;
    (void)time, (void)no_prior;
    t->value += h; /* the counter: its output is the time */
    return ++t->steps == t->fail_at ? 3 : 0;
}

static int accumulator_step(void *instance, double time, double h, int no_prior)
{
    toy *t = instance;
    (void)time, (void)no_prior;
    t->value += t->input * h; /* the accumulator: integral of the counter's output */
    return ++t->steps == t->fail_at ? 3 : 0;
}

/* FMI 3.0 accumulator: fail_at counts as a request to terminate (status OK, terminate = true) */
static int accumulator_step3(void *instance, double time, double h, bool no_prior, bool *event_needed,
                             bool *terminate, bool *early_return, double *last_time)
{
    toy *t = instance;
    int status = accumulator_step(instance, time, h, no_prior);
    *event_needed = *early_return = false;
    *last_time = time + h;
    *terminate = t->steps == t->fail_at;
    return status == 3 ? 0 : status;
}

#define STEPS 50
#define WIDTH 2

static int run(int fail_at, int accumulator_fmi, plan_result *result, double rows[][WIDTH + 1])
{
    toy counter = {0.0, 0.0, -1, 0}, accumulator = {0.0, 0.0, -1, 0};
    static const unsigned int out_vr[] = {0}, in_vr[] = {1};
    static const int counter_slot[] = {0}, accumulator_slot[] = {1};
    plan_op plan[3];
    fmi_function steps[2] = {(fmi_function)counter_step, (fmi_function)accumulator_step};
    const int versions[2] = {2, accumulator_fmi};
    fmi_function get = accumulator_fmi == 3 ? (fmi_function)toy_get3 : (fmi_function)toy_get;
    fmi_function set = accumulator_fmi == 3 ? (fmi_function)toy_set3 : (fmi_function)toy_set;
    void *instances[2];
    double cache[WIDTH] = {0.0, 0.0};
    int status;
    accumulator.fail_at = fail_at;
    if (accumulator_fmi == 3)
        steps[1] = (fmi_function)accumulator_step3;
    instances[0] = &counter;
    instances[1] = &accumulator;
    plan[0] = (plan_op){OP_READ, 2, (fmi_function)toy_get, &counter, 1, out_vr, counter_slot};
    plan[1] = (plan_op){OP_WRITE, accumulator_fmi, set, &accumulator, 1, in_vr, counter_slot};
    plan[2] = (plan_op){OP_READ, accumulator_fmi, get, &accumulator, 1, out_vr, accumulator_slot};
    /* two chunks, as the master calls it */
    status = plan_run(plan, 3, plan, 3, versions, steps, instances, 2, cache, WIDTH, &rows[0][0], 0.0, 0.1, 0, 19,
                      STEPS, 0, result);
    if (status)
        return status;
    return plan_run(plan, 3, plan, 3, versions, steps, instances, 2, cache, WIDTH, &rows[0][0], 0.0, 0.1, 20, STEPS,
                    STEPS, 0, result);
}

/* the rows of a clean run: row k holds t_k, the counter and the accumulator before step k */
static int check_rows(double rows[][WIDTH + 1], int fmi)
{
    double counter = 0.0, accumulated = 0.0;
    int k;
    for (k = 0; k <= STEPS; k++) {
        if (rows[k][0] != 0.0 + k * 0.1 || rows[k][1] != counter || rows[k][2] != accumulated) {
            printf("FMI %d, row %d: %.17g %.17g %.17g, expected %.17g %.17g %.17g\n", fmi, k, rows[k][0], rows[k][1],
                   rows[k][2], k * 0.1, counter, accumulated);
            return 1;
        }
        accumulated += counter * 0.1; /* the accumulator steps on the input set at t_k */
        counter += 0.1;
    }
    return 0;
}

static int check_failure(const plan_result *r, int status, int expected_status, int expected_kind)
{
    if (status != expected_status || r->failed_kind != expected_kind || r->failed_index != 1 || r->step != 29 ||
        r->rows != 30) {
        printf("failure: status %d kind %d index %d step %d rows %d\n", status, r->failed_kind, r->failed_index,
               r->step, r->rows);
        return 1;
    }
    return 0;
}

int main(void)
{
    static double rows[STEPS + 1][WIDTH + 1];
    plan_result result;
    int fmi;
    for (fmi = 2; fmi <= 3; fmi++) {
        if (run(-1, fmi, &result, rows) != 0 || result.rows != STEPS + 1 || result.failed_kind != -1) {
            printf("FMI %d: a clean run failed (rows %d, kind %d)\n", fmi, result.rows, result.failed_kind);
            return 1;
        }
        if (check_rows(rows, fmi))
            return 1;
    }
    if (check_failure(&result, run(30, 2, &result, rows), 3, FAILED_STEP) ||
        check_failure(&result, run(30, 3, &result, rows), -1, FAILED_TERMINATE))
        return 1;
    printf("ok\n");
    return 0;
}
