/* See rst.h; the Python reference is orthoglide_control.rst.RstFilter. */
#include "rst.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model.h"


int rst_check(const rst_design *d, char *msg, size_t size)
{
    const char *names[3] = {"R", "S", "T"};
    const double *coeffs[3] = {d->R, d->S, d->T};
    int counts[3] = {d->nR, d->nS, d->nT}, k, i;
    for (k = 0; k < 3; k++) {
        if (counts[k] < 1) {
            snprintf(msg, size, "%s must have at least one coefficient, got an empty sequence", names[k]);
            return -1;
        }
        if (counts[k] > RST_MAX_COEFFS) {
            snprintf(msg, size, "%s has more than %d coefficients, the most the controller FMUs accept",
                     names[k], RST_MAX_COEFFS);
            return -1;
        }
        for (i = 0; i < counts[k]; i++)
            if (!isfinite(coeffs[k][i])) {
                char c[40];
                snprintf(msg, size, "%s[%d] must be finite, got %s", names[k], i, model_repr(coeffs[k][i], c));
                return -1;
            }
    }
    if (d->S[0] == 0.0) {
        snprintf(msg, size, "S[0] must be non-zero (the law divides by it), got 0.0");
        return -1;
    }
    if (d->T_lead < 0) {
        snprintf(msg, size, "T_lead must be an integer >= 0, got %d", d->T_lead);
        return -1;
    }
    if (!(isfinite(d->Te) && d->Te > 0.0)) {
        char te[40];
        snprintf(msg, size, "Te must be a finite sample period > 0 s, got %s", model_repr(d->Te, te));
        return -1;
    }
    return 0;
}

void rst_filter_init(rst_filter *f, const rst_design *d, int preview_steps)
{
    memset(f, 0, sizeof *f);
    f->design = d;
    f->preview_steps = preview_steps;
    f->t_offset = preview_steps - d->T_lead;
    f->n_y = d->nR - 1;
    f->n_du = d->nS - 1;
    f->n_r = f->t_offset + d->nT - 1;
    rst_filter_reset(f, 0.0, 0.0);
}

void rst_filter_reset(rst_filter *f, double y0, double r0)
{
    int i;
    for (i = 0; i < f->n_y; i++)
        f->y_hist[i] = y0;
    for (i = 0; i < f->n_du; i++)
        f->du_hist[i] = 0.0;
    for (i = 0; i < f->n_r; i++)
        f->r_hist[i] = r0;
    f->u = 0.0;
}

/* Δu(t) = (-Σ R[i] y(t-i) + Σ T[i] r(t+T_lead-i) - Σ_{i>=1} S[i] Δu(t-i)) / S[0] */
static double delta_u(const rst_filter *f, double y, double r_newest)
{
    const rst_design *d = f->design;
    double acc = -d->R[0] * y;
    int i;
    for (i = 0; i < f->n_y; i++)
        acc -= d->R[i + 1] * f->y_hist[i];
    for (i = 0; i < d->nT; i++) {
        int k = f->t_offset + i;  /* index in [r(t+P), r(t+P-1), ...] */
        acc += d->T[i] * (k == 0 ? r_newest : f->r_hist[k - 1]);
    }
    for (i = 0; i < f->n_du; i++)
        acc -= d->S[i + 1] * f->du_hist[i];
    return acc / d->S[0];
}

double rst_output(const rst_filter *f, double y, double r_newest)
{
    return f->u + delta_u(f, y, r_newest);
}

static void push(double *hist, int n, double value)
{
    if (n > 0) {
        memmove(hist + 1, hist, (size_t)(n - 1) * sizeof *hist);
        hist[0] = value;
    }
}

double rst_commit(rst_filter *f, double y, double r_newest)
{
    double du = delta_u(f, y, r_newest);
    f->u += du;
    push(f->y_hist, f->n_y, y);
    push(f->du_hist, f->n_du, du);
    push(f->r_hist, f->n_r, r_newest);
    return f->u;
}
