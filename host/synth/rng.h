/* A small deterministic generator (splitmix64), so a seed gives the same
 * scene on every machine and libc. */
#ifndef RX_SYNTH_RNG_H
#define RX_SYNTH_RNG_H

#include <math.h>
#include <stdint.h>

struct rx_rng {
	uint64_t s;
};

static inline uint64_t rx_rng_next(struct rx_rng *r)
{
	uint64_t z = (r->s += 0x9e3779b97f4a7c15ull);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	return z ^ (z >> 31);
}

/* Uniform in [0, 1). */
static inline double rx_rng_unit(struct rx_rng *r)
{
	return (double)(rx_rng_next(r) >> 11) * (1.0 / 9007199254740992.0);
}

static inline double rx_rng_range(struct rx_rng *r, double lo, double hi)
{
	return lo + (hi - lo) * rx_rng_unit(r);
}

/* Standard normal (Box–Muller; one value per call keeps the stream simple). */
static inline double rx_rng_normal(struct rx_rng *r)
{
	double u1 = rx_rng_unit(r), u2 = rx_rng_unit(r);
	if (u1 < 1e-300)
		u1 = 1e-300;
	return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

/* An independent stream for a named purpose, so adding draws to one part
 * does not change the others. */
static inline struct rx_rng rx_rng_stream(uint64_t seed, uint64_t purpose)
{
	struct rx_rng r = {seed * 0x2545f4914f6cdd1dull ^ (purpose + 0x632be59bd9b4e019ull)};
	rx_rng_next(&r);
	return r;
}

#endif
