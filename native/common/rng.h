/* rng.h -- the project's sensor-noise generator, defined in src/orthoglide_model/rng.py.
 *
 * xoshiro256** (Blackman & Vigna 2018) seeded by four SplitMix64 outputs of the seed, and the
 * Box-Muller transform: u = ((x >> 11) + 1) 2^-53 in (0, 1] from the first draw, v = (x >> 11)
 * 2^-53 in [0, 1) from the second, r = sqrt(-2 ln u), theta = 2 pi v; the pair (r cos theta,
 * r sin theta) is handed out cosine first. The Python flavour draws the same doubles for the same
 * seed (tests/native/twins/test_noise.py). */
#ifndef ORTHOGLIDE_RNG_H
#define ORTHOGLIDE_RNG_H

#include <stdint.h>

typedef struct GaussianNoise {
    uint64_t s[4];   /* xoshiro256** state */
    double spare;    /* the sine member of the last Box-Muller pair */
    int has_spare;
} GaussianNoise;

/* One SplitMix64 step on *state; returns the output. */
uint64_t og_splitmix64(uint64_t *state);

void og_noise_seed(GaussianNoise *g, uint64_t seed);
uint64_t og_noise_next64(GaussianNoise *g);
/* One N(0, 1) draw. */
double og_noise_standard(GaussianNoise *g);
/* One N(0, variance) draw: sqrt(variance) * og_noise_standard(g). */
double og_noise_sample(GaussianNoise *g, double variance);

#endif
