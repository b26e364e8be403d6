/* stride simulator — seeded random draws for the world's imperfections.
 *
 * One stream per source (each drive, bus, the IMU, ...), each seeded from the world file's seed
 * and the source's own stream number, so that turning one imperfection on does not change the
 * draws of another, and the same seed gives the same run tick for tick. xoshiro256** seeded by
 * splitmix64; Gaussian draws by the Box-Muller transform (both values used).
 */
#ifndef STRIDE_SIM_RNG_H
#define STRIDE_SIM_RNG_H

#include <math.h>
#include <stdint.h>

typedef struct {
    uint64_t s[4];
    double spare;
    int has_spare;
} sim_rng_t;

static inline uint64_t sim_rng_splitmix(uint64_t *x)
{
    uint64_t z = (*x += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/* Stream `stream` of run seed `seed`. */
static inline void sim_rng_seed(sim_rng_t *r, uint64_t seed, uint64_t stream)
{
    uint64_t x = seed ^ (stream * 0xd1342543de82ef95ull);
    for (unsigned i = 0; i < 4u; i++) {
        r->s[i] = sim_rng_splitmix(&x);
    }
    r->has_spare = 0;
    r->spare = 0.0;
}

static inline uint64_t sim_rng_next(sim_rng_t *r)
{
    uint64_t *s = r->s;
    uint64_t x = s[1] * 5u;
    uint64_t out = ((x << 7) | (x >> 57)) * 9u;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = (s[3] << 45) | (s[3] >> 19);
    return out;
}

/* Uniform in [0, 1). */
static inline double sim_rng_uniform(sim_rng_t *r)
{
    return (double)(sim_rng_next(r) >> 11) * (1.0 / 9007199254740992.0);
}

/* 1 with probability p. */
static inline int sim_rng_chance(sim_rng_t *r, double p)
{
    return p > 0.0 && sim_rng_uniform(r) < p;
}

/* Standard normal. */
static inline double sim_rng_gauss(sim_rng_t *r)
{
    if (r->has_spare) {
        r->has_spare = 0;
        return r->spare;
    }
    double u = 1.0 - sim_rng_uniform(r); /* (0, 1] */
    double v = sim_rng_uniform(r);
    double m = sqrt(-2.0 * log(u));
    r->spare = m * sin(6.283185307179586 * v);
    r->has_spare = 1;
    return m * cos(6.283185307179586 * v);
}

#endif /* STRIDE_SIM_RNG_H */
