/* Two-degree-of-freedom RST law on one decoupled double-integrator axis (paper eq. 5, 8, 9):
 *
 *     S(z⁻¹) Δu(t) = -R(z⁻¹) y(t) + T(z) r(t),     Δ = 1 - z⁻¹,
 *
 * u the outer-loop acceleration command w [m/s²], y the measured joint position [m], r the joint
 * reference [m]. Polynomials in ascending powers of z⁻¹; S is the paper's S' (no Δ);
 * T(z) = z^T_lead Σ T[i] z⁻ⁱ may be anticipative (GPC: T_lead = N2).
 *
 * C port of orthoglide_control.rst (RstController, RstFilter), same operations in the same order.
 * Fixed-size storage: no allocation anywhere. */
#ifndef ORTHOGLIDE_RST_H
#define ORTHOGLIDE_RST_H

#include <stddef.h>

#define RST_MAX_COEFFS 128         /* largest len(R), len(S), len(T) accepted (= orthoglide_control.rst.MAX_COEFFICIENTS) */
#define RST_MAX_PREVIEW 100        /* largest preview_steps (the FMU parameter's max) */
#define RST_MAX_REF (RST_MAX_PREVIEW + RST_MAX_COEFFS)

typedef struct {
    int nR, nS, nT;
    double R[RST_MAX_COEFFS];  /* [m/s² per m] */
    double S[RST_MAX_COEFFS];  /* S[0] != 0 */
    double T[RST_MAX_COEFFS];  /* [m/s² per m] */
    int T_lead;                /* anticipation of T [samples], >= 0 */
    double Te;                 /* sample period [s] */
} rst_design;

/* Run-time filter of one axis. At sample t the caller gives y(t) [m] and the newest previewed
 * reference r(t+P) [m]; rst_output() is pure, rst_commit() advances one sample. */
typedef struct {
    const rst_design *design;
    int preview_steps;             /* P */
    int t_offset;                  /* P - T_lead: index of r(t+T_lead) in [r(t+P), r(t+P-1), ...] */
    int n_y, n_du, n_r;            /* history lengths */
    double y_hist[RST_MAX_COEFFS];  /* y(t-1), y(t-2), ... */
    double du_hist[RST_MAX_COEFFS]; /* Δu(t-1), ... */
    double r_hist[RST_MAX_REF];     /* r(t+P-1), r(t+P-2), ... */
    double u;                       /* u(t-1) [m/s²] */
} rst_filter;

/* Check a design as RstController does; 0, or -1 with the Python flavour's message in msg. */
int rst_check(const rst_design *d, char *msg, size_t size);

/* Bind a checked design (the filter keeps the pointer) with preview P >= T_lead, at rest. */
void rst_filter_init(rst_filter *f, const rst_design *d, int preview_steps);

/* Fill every history slot with rest values: y = y0 [m], r = r0 [m], Δu = u = 0. */
void rst_filter_reset(rst_filter *f, double y0, double r0);

/* u(t) [m/s²] for y(t) [m] and r(t+P) [m]; no state change. */
double rst_output(const rst_filter *f, double y, double r_newest);

/* Advance one sample with y(t), r(t+P); returns the committed u(t) [m/s²]. */
double rst_commit(rst_filter *f, double y, double r_newest);

#endif
