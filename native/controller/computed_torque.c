/* See computed_torque.h. */
#include "computed_torque.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model.h"

void ctc_init(ctc_controller *c, const rst_design *design, const OgRobot *model, int preview_steps,
              double force_limit)
{
    int i;
    memset(c, 0, sizeof *c);
    c->design = *design;
    c->model = *model;
    og_inverse_init(&c->inverse, &c->model, 0.0);
    c->preview_steps = preview_steps;
    c->force_limit = force_limit;
    for (i = 0; i < 3; i++)
        rst_filter_init(&c->axes[i], &c->design, preview_steps);
}

int ctc_forces(const ctc_controller *c, const double q_meas[3], const double qd_meas[3], const double r_newest[3],
               double gamma[3], char *msg, size_t size)
{
    double w[3];
    int i;
    for (i = 0; i < 3; i++) {
        if (c->started) {
            w[i] = rst_output(&c->axes[i], q_meas[i], r_newest[i]);
        } else {  /* histories at rest at the current inputs, not kept */
            rst_filter at_rest = c->axes[i];
            rst_filter_reset(&at_rest, q_meas[i], r_newest[i]);
            w[i] = rst_output(&at_rest, q_meas[i], r_newest[i]);
        }
    }
    if (!og_inverse(&c->inverse, q_meas, qd_meas, w, NULL, gamma, msg, size))  /* Â(q) w + ĥ(q, q̇), eq. 1 */
        return -1;
    /* an overflow (an extreme design or model) is refused, never saturated into a force */
    if (!(isfinite(gamma[0]) && isfinite(gamma[1]) && isfinite(gamma[2]))) {
        char g[3][32], r[3][32], q[3][32], v[3][32];
        for (i = 0; i < 3; i++) {
            model_repr(gamma[i], g[i]);
            model_repr(r_newest[i], r[i]);
            model_repr(q_meas[i], q[i]);
            model_repr(qd_meas[i], v[i]);
        }
        snprintf(msg, size, "the forces (%s, %s, %s) N are not finite for the inputs q_ref_preview = (%s, %s, %s) m, "
                 "q_meas = (%s, %s, %s) m, qd_meas = (%s, %s, %s) m/s", g[0], g[1], g[2], r[0], r[1], r[2], q[0], q[1],
                 q[2], v[0], v[1], v[2]);
        return -1;
    }
    if (c->force_limit > 0.0)
        for (i = 0; i < 3; i++)  /* finite here: the comparisons cannot send a NaN to either bound */
            gamma[i] = gamma[i] > c->force_limit ? c->force_limit : gamma[i] < -c->force_limit ? -c->force_limit : gamma[i];
    return 0;
}

void ctc_commit(ctc_controller *c, const double q_meas[3], const double r_newest[3])
{
    int i;
    if (!c->started) {
        for (i = 0; i < 3; i++)
            rst_filter_reset(&c->axes[i], q_meas[i], r_newest[i]);
        c->started = 1;
    }
    for (i = 0; i < 3; i++)
        rst_commit(&c->axes[i], q_meas[i], r_newest[i]);
}
