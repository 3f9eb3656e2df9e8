/* A C driver of orchestration/c/plan_loop.c over two small FMI 2.0-like instances, built by
 * tests/orchestration/test_c_loop.py under -fsanitize=address,undefined: a counter whose output
 * feeds an accumulator's input (ordered exchange), checked row by row; then a step that fails.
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

#define STEPS 50
#define WIDTH 2

static int run(int fail_at, plan_result *result, double rows[][WIDTH + 1])
{
    toy counter = {0.0, 0.0, -1, 0}, accumulator = {0.0, 0.0, -1, 0};
    static const unsigned int out_vr[] = {0}, in_vr[] = {1};
    static const int counter_slot[] = {0}, accumulator_slot[] = {1};
    plan_op plan[3];
    void *steps[2] = {(void *)counter_step, (void *)accumulator_step};
    void *instances[2];
    double cache[WIDTH] = {0.0, 0.0};
    accumulator.fail_at = fail_at;
    instances[0] = &counter;
    instances[1] = &accumulator;
    plan[0] = (plan_op){OP_READ, (void *)toy_get, &counter, 1, out_vr, counter_slot};
    plan[1] = (plan_op){OP_WRITE, (void *)toy_set, &accumulator, 1, in_vr, counter_slot};
    plan[2] = (plan_op){OP_READ, (void *)toy_get, &accumulator, 1, out_vr, accumulator_slot};
    /* two chunks, as the master calls it */
    if (plan_run(plan, 3, plan, 3, steps, instances, 2, cache, WIDTH, &rows[0][0], 0.0, 0.1, 0, 19, STEPS, result))
        return 1;
    return plan_run(plan, 3, plan, 3, steps, instances, 2, cache, WIDTH, &rows[0][0], 0.0, 0.1, 20, STEPS, STEPS,
                    result);
}

int main(void)
{
    static double rows[STEPS + 1][WIDTH + 1];
    plan_result result;
    int k;
    if (run(-1, &result, rows) != 0 || result.rows != STEPS + 1 || result.failed_kind != -1) {
        printf("a clean run failed: status, rows %d, kind %d\n", result.rows, result.failed_kind);
        return 1;
    }
    {
        double counter = 0.0, accumulated = 0.0;
        for (k = 0; k <= STEPS; k++) {
            if (rows[k][0] != 0.0 + k * 0.1 || rows[k][1] != counter || rows[k][2] != accumulated) {
                printf("row %d: %.17g %.17g %.17g, expected %.17g %.17g %.17g\n", k, rows[k][0], rows[k][1], rows[k][2],
                       k * 0.1, counter, accumulated);
                return 1;
            }
            accumulated += counter * 0.1; /* the accumulator steps on the input set at t_k */
            counter += 0.1;
        }
    }
    if (run(30, &result, rows) != 3 || result.failed_kind != 2 || result.failed_index != 1 || result.step != 29 ||
        result.rows != 30 || result.status != 3) {
        printf("the failing step: kind %d index %d step %d rows %d status %d\n", result.failed_kind,
               result.failed_index, result.step, result.rows, result.status);
        return 1;
    }
    printf("ok\n");
    return 0;
}
