/* rng.c -- SplitMix64, xoshiro256** and Box-Muller as defined in src/orthoglide_model/rng.py. */
#include "rng.h"

#include <math.h>

#define TWO_PI 6.283185307179586         /* 2 pi, the double Python's 2.0 * math.pi gives */
#define TWO_M53 (1.0 / 9007199254740992.0) /* 2^-53 */

uint64_t og_splitmix64(uint64_t *state)
{
    uint64_t z;
    *state += UINT64_C(0x9E3779B97F4A7C15);
    z = *state;
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

void og_noise_seed(GaussianNoise *g, uint64_t seed)
{
    uint64_t mix = seed;
    int i;
    for (i = 0; i < 4; i++) {
        g->s[i] = og_splitmix64(&mix);
    }
    g->spare = 0.0;
    g->has_spare = 0;
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

uint64_t og_noise_next64(GaussianNoise *g)
{
    uint64_t *s = g->s;
    uint64_t result = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double og_noise_standard(GaussianNoise *g)
{
    double u, v, r, theta;
    if (g->has_spare) {
        g->has_spare = 0;
        return g->spare;
    }
    u = (double)((og_noise_next64(g) >> 11) + 1) * TWO_M53;
    v = (double)(og_noise_next64(g) >> 11) * TWO_M53;
    r = sqrt(-2.0 * log(u));
    theta = TWO_PI * v;
    g->spare = r * sin(theta);
    g->has_spare = 1;
    return r * cos(theta);
}

double og_noise_sample(GaussianNoise *g, double variance)
{
    return sqrt(variance) * og_noise_standard(g);
}
