/* The CPU Gaussian sums (register_impl.h) against a plain exact sum: every
 * pair, libm's exp, long double accumulation, no cut-off. The fast paths
 * (vector exp, skipped far pairs) must agree to 1e-9 relative per sum,
 * scaled by that sum's largest magnitude over the points, as the issue asks
 * of any two implementations; and bit for bit the same on a thread pool of
 * any size. */
#include <string.h>

#include "bench/reg_shapes.h"
#include "register/register_impl.h"
#include "rxtest.h"

#define NM 403 /* not a multiple of the vector width: the tails run too */
#define NT 397

static double model[NM][2], target[NT][2];
static double got[NM * RX_GSUM_N], want[NM * RX_GSUM_N];

static void exact_sums(const double *t, size_t m, const double *y, size_t n, double sigma,
                       double *out)
{
	for (size_t i = 0; i < m; i++) {
		const double *b[2] = {t, y};
		const size_t nb[2] = {m, n};
		for (int s = 0; s < 2; s++) {
			long double sum = 0, sx = 0, sy = 0;
			for (size_t j = 0; j < nb[s]; j++) {
				double dx = t[2 * i] - b[s][2 * j],
				       dy = t[2 * i + 1] - b[s][2 * j + 1];
				long double g =
				        expl(-((long double)dx * dx + (long double)dy * dy) /
				             ((long double)sigma * sigma));
				sum += g;
				sx += dx * g;
				sy += dy * g;
			}
			out[i * RX_GSUM_N + 3 * s] = (double)sum;
			out[i * RX_GSUM_N + 3 * s + 1] = (double)sx;
			out[i * RX_GSUM_N + 3 * s + 2] = (double)sy;
		}
	}
}

static void compare(const char *what, double sigma)
{
	for (int c = 0; c < RX_GSUM_N; c++) {
		double d = 0, s = 0;
		for (size_t i = 0; i < NM; i++) {
			d = fmax(d, fabs(got[i * RX_GSUM_N + c] - want[i * RX_GSUM_N + c]));
			s = fmax(s, fabs(want[i * RX_GSUM_N + c]));
		}
		RXT_CHECK(s > 0 && d <= 1e-9 * s, "%s sigma %.3f sum %d: max diff %g of %g", what,
		          sigma, c, d, s);
	}
}

int main(void)
{
	const double sigmas[] = {0.5, 0.2, 0.1, 0.05, 0.02};
	static double again[NM * RX_GSUM_N];

	shirt_sample(NM, 0.0, model);
	shirt_sample(NT, 0.37, target);
	for (size_t j = 0; j < NT; j++)
		known_warp(target[j], target[j]);
	for (size_t s = 0; s < sizeof(sigmas) / sizeof(sigmas[0]); s++) {
		rx_register_cpu_sums(NULL, &model[0][0], NM, &target[0][0], NT, sigmas[s], got);
		exact_sums(&model[0][0], NM, &target[0][0], NT, sigmas[s], want);
		compare("shirt", sigmas[s]);
		/* The same inputs give the same bits, on one thread or a pool of
		 * any size (threads only take whole tasks). */
		for (size_t nt = 1; nt <= 3; nt++) {
			struct rx_register_pool *pool = rx_register_pool_create(nt);
			RXT_CHECK(nt == 1 ? !pool : pool && rx_register_pool_threads(pool) == nt,
			          "a pool of %zu threads", nt);
			memset(again, 0, sizeof(again));
			rx_register_cpu_sums(pool, &model[0][0], NM, &target[0][0], NT, sigmas[s],
			                     again);
			RXT_CHECK(!memcmp(got, again, sizeof(got)),
			          "sigma %.3f, %zu threads: not the same bits", sigmas[s], nt);
			rx_register_pool_destroy(pool);
		}
	}
	/* Points off [0,1] and clumped (a diverging line search sees such). */
	for (size_t i = 0; i < NM; i++) {
		model[i][0] = 3.0 * model[i][0] - 1.0;
		model[i][1] = 0.01 * model[i][1] + 0.5;
	}
	for (size_t s = 0; s < sizeof(sigmas) / sizeof(sigmas[0]); s++) {
		rx_register_cpu_sums(NULL, &model[0][0], NM, &target[0][0], NT, sigmas[s], got);
		exact_sums(&model[0][0], NM, &target[0][0], NT, sigmas[s], want);
		compare("stretched", sigmas[s]);
	}
	return rxt_done();
}
