/* A trivial pass-through model with the interface of any twin: Real output j := Real input
 * (j mod number of inputs), or its start value when the model has no input. No equations.
 *
 * Built with the same FMI layer and the twin's generated variables.h, it is the floor of a master:
 * bench/run.py compares the master's loop over the real native FMUs with its loop over these
 * (same variables, same FMI calls, no work behind them). Never part of `orthoglide build`. */
#include "model.h"

static void pass(Model *m)
{
    double *inputs[MODEL_N_VARIABLES], *outputs[MODEL_N_VARIABLES];
    int n_in = 0, n_out = 0, j;
#define PASS_REAL(vr, name, causality, ...)        \
    if ((causality) == MODEL_INPUT)                \
        inputs[n_in++] = &m->v.name;               \
    else if ((causality) == MODEL_OUTPUT)          \
        outputs[n_out++] = &m->v.name;
    MODEL_REALS(PASS_REAL)
#undef PASS_REAL
    for (j = 0; j < n_out && n_in > 0; j++)
        *outputs[j] = *inputs[j % n_in];
    m->s.evaluations++;
}

void model_reset(Model *m)
{
    m->s.evaluations = 0;
}

ModelStatus model_initialize(Model *m)
{
    pass(m);
    return MODEL_OK;
}

void model_evaluate(Model *m)
{
    pass(m);
}

ModelStatus model_do_step(Model *m, double time, double step_size)
{
    (void)time;
    (void)step_size;
    pass(m);
    return MODEL_OK;
}
