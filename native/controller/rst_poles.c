/* See rst_poles.h. Roots by the Aberth-Ehrlich simultaneous iteration (complex arithmetic written
 * out on pairs of doubles, so that no C99 <complex.h> support is needed). */
#include "rst_poles.h"

#include <math.h>
#include <string.h>

#define MAX_DEGREE (3 * RST_MAX_COEFFS + 8)

typedef struct {
    double re, im;
} cpx;

static cpx cadd(cpx a, cpx b) { cpx r = {a.re + b.re, a.im + b.im}; return r; }
static cpx csub(cpx a, cpx b) { cpx r = {a.re - b.re, a.im - b.im}; return r; }
static cpx cmul(cpx a, cpx b) { cpx r = {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; return r; }
static cpx cdiv(cpx a, cpx b)
{
    double s = b.re * b.re + b.im * b.im;
    cpx r = {(a.re * b.re + a.im * b.im) / s, (a.im * b.re - a.re * b.im) / s};
    return r;
}

/* p(z) and p'(z) of p(z) = Σ c[k] z^(n-k) (descending powers, c[0] != 0) by Horner */
static void horner(const double *c, int n, cpx z, cpx *p, cpx *dp)
{
    cpx v = {c[0], 0.0}, d = {0.0, 0.0};
    int k;
    for (k = 1; k <= n; k++) {
        cpx ck = {c[k], 0.0};
        d = cadd(cmul(d, z), v);
        v = cadd(cmul(v, z), ck);
    }
    *p = v;
    *dp = d;
}

static int convolve(const double *a, int na, const double *b, int nb, double *out)
{
    int i, j;
    for (i = 0; i < na + nb - 1; i++)
        out[i] = 0.0;
    for (i = 0; i < na; i++)
        for (j = 0; j < nb; j++)
            out[i + j] += a[i] * b[j];
    return na + nb - 1;
}

double rst_largest_pole(const rst_design *d, int delay)
{
    static const double dA[4] = {1.0, -3.0, 3.0, -1.0};  /* Δ A = (1 - z⁻¹)(1 - 2z⁻¹ + z⁻²) */
    double das[MAX_DEGREE], zbr[MAX_DEGREE], pc[MAX_DEGREE], B[2];
    cpx z[MAX_DEGREE];
    int n_das, n_zbr, n, i, it, lead = 0;
    double worst = 0.0, radius = 0.0;
    B[0] = B[1] = d->Te * d->Te / 2.0;
    n_das = convolve(dA, 4, d->S, d->nS, das);
    memset(zbr, 0, sizeof zbr);
    n_zbr = 1 + delay + convolve(B, 2, d->R, d->nR, zbr + 1 + delay);
    n = n_das > n_zbr ? n_das : n_zbr;
    for (i = 0; i < n; i++)
        pc[i] = (i < n_das ? das[i] : 0.0) + (i < n_zbr ? zbr[i] : 0.0);
    while (n > 0 && pc[n - 1] == 0.0)  /* highest powers of z⁻¹ that vanish: no root */
        n--;
    while (lead < n && pc[lead] == 0.0)  /* vanishing leading z^n coefficients: infinite roots */
        lead++;
    /* z^(n-1) P_c(z⁻¹) = Σ pc[k] z^(n-1-k): descending coefficients pc[lead..n-1] */
    {
        const double *c = pc + lead;
        int degree = n - 1 - lead;
        if (degree <= 0)
            return 0.0;
        /* initial guesses on a circle of the Cauchy bound's order, off the real axis */
        for (i = 1; i <= degree; i++)
            radius = fmax(radius, pow(fabs(c[i] / c[0]), 1.0 / i));
        radius = radius > 0.0 ? 2.0 * radius : 1.0;
        for (i = 0; i < degree; i++) {
            double angle = 2.0 * 3.14159265358979323846 * (i + 0.25) / degree + 0.4;
            z[i].re = radius * cos(angle);
            z[i].im = radius * sin(angle);
        }
        for (it = 0; it < 500; it++) {
            double change = 0.0;
            for (i = 0; i < degree; i++) {
                cpx p, dp, ratio, sum = {0.0, 0.0}, one = {1.0, 0.0}, w;
                int j;
                horner(c, degree, z[i], &p, &dp);
                if (p.re == 0.0 && p.im == 0.0)
                    continue;
                ratio = cdiv(p, dp);  /* Newton correction p/p' */
                for (j = 0; j < degree; j++)
                    if (j != i)
                        sum = cadd(sum, cdiv(one, csub(z[i], z[j])));
                w = cdiv(ratio, csub(one, cmul(ratio, sum)));
                z[i] = csub(z[i], w);
                change = fmax(change, hypot(w.re, w.im) / fmax(1.0, hypot(z[i].re, z[i].im)));
            }
            if (change < 1e-15)
                break;
        }
        for (i = 0; i < degree; i++)
            worst = fmax(worst, hypot(z[i].re, z[i].im));
    }
    return worst;
}
