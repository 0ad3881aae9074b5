/* The CPU Gaussian sums (register_impl.h): the scalar reference against a
 * plain exact sum (every pair, libm's exp, long double accumulation, no
 * cut-off) to 1e-9 relative per sum, scaled by that sum's largest magnitude
 * over the points, as the issue asks of any two implementations; the K
 * products' reference likewise against a long double product, to 1e-13.
 * Each vector level (core/simd.h; a missing one is a printed SKIP line)
 * against the scalar reference is test 013's ("gmm-sums", "k-products");
 * here, at every level: bit for bit the same on a thread pool of any size,
 * and the fused vector levels (AVX-512, AVX2, NEON: the same operations on
 * 8 lane sums a block) bit for bit the same as each other. */
#include <stdio.h>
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

static void run_level(enum rx_simd lv, double (*mod)[2], double *keep)
{
	const double sigmas[] = {0.5, 0.2, 0.1, 0.05, 0.02};
	static double again[NM * RX_GSUM_N];
	char what[64];

	for (size_t s = 0; s < sizeof(sigmas) / sizeof(sigmas[0]); s++) {
		rx_register_cpu_sums(lv, NULL, &mod[0][0], NM, &target[0][0], NT, sigmas[s], got);
		if (lv == RX_SIMD_SCALAR) {
			exact_sums(&mod[0][0], NM, &target[0][0], NT, sigmas[s], want);
			snprintf(what, sizeof(what), "%s %s", rx_simd_name(lv),
			         mod == model ? "shirt" : "stretched");
			compare(what, sigmas[s]);
		}
		if (keep)
			memcpy(keep + s * NM * RX_GSUM_N, got, sizeof(got));
		/* The same inputs give the same bits, on one thread or a pool of
		 * any size (threads only take whole tasks). */
		for (size_t nt = 1; nt <= 3 && mod == model; nt++) {
			struct rx_register_pool *pool = rx_register_pool_create(nt);
			RXT_CHECK(nt == 1 ? !pool : pool && rx_register_pool_threads(pool) == nt,
			          "a pool of %zu threads", nt);
			memset(again, 0, sizeof(again));
			rx_register_cpu_sums(lv, pool, &mod[0][0], NM, &target[0][0], NT, sigmas[s],
			                     again);
			RXT_CHECK(!memcmp(got, again, sizeof(got)),
			          "%s sigma %.3f, %zu threads: not the same bits", rx_simd_name(lv),
			          sigmas[s], nt);
			rx_register_pool_destroy(pool);
		}
	}
}

/* K (NM × NM, the TPS kernel of the model) times two vectors, rows split
 * in two ranges; the scalar reference (plain loops) against a long double
 * product. */
static void check_kmul(enum rx_simd lv, double *keep)
{
	const struct rx_gmm_kernels *k = rx_gmm_kernels(lv);
	static double kmat[NM * NM], vx[NM], vy[NM], ox[NM], oy[NM];
	double d = 0, s = 0;

	for (size_t i = 0; i < NM; i++) {
		vx[i] = sin(0.3 * (double)i);
		vy[i] = cos(0.7 * (double)i) - 0.2;
		for (size_t j = 0; j < NM; j++) {
			double dx = model[i][0] - model[j][0], dy = model[i][1] - model[j][1];
			kmat[i * NM + j] = rx_register_tps_u(dx * dx + dy * dy);
		}
	}
	RXT_CHECK(!k == (lv == RX_SIMD_SCALAR), "%s: kernels", rx_simd_name(lv));
	if (!k && lv != RX_SIMD_SCALAR)
		return;
	(k ? k->kmul : rx_register_kmul_plain)(kmat, NM, 0, 101, vx, vy, ox, oy);
	(k ? k->kmul : rx_register_kmul_plain)(kmat, NM, 101, NM, vx, vy, ox, oy);
	for (size_t i = 0; lv == RX_SIMD_SCALAR && i < NM; i++) {
		long double x = 0, y = 0;
		for (size_t j = 0; j < NM; j++) {
			x += (long double)kmat[i * NM + j] * vx[j];
			y += (long double)kmat[i * NM + j] * vy[j];
		}
		d = fmax(d, fmax(fabs(ox[i] - (double)x), fabs(oy[i] - (double)y)));
		s = fmax(s, fmax(fabs((double)x), fabs((double)y)));
	}
	RXT_CHECK(lv != RX_SIMD_SCALAR || d <= 1e-13 * s, "%s kmul: max diff %g of %g",
	          rx_simd_name(lv), d, s);
	memcpy(keep, ox, sizeof(ox));
	memcpy(keep + NM, oy, sizeof(oy));
}

int main(void)
{
	static double stretched[NM][2];
	static double fused[5 * NM * RX_GSUM_N], mine[5 * NM * RX_GSUM_N];
	static double kfused[2 * NM], kmine[2 * NM];
	enum rx_simd first_fused = RX_SIMD_COUNT;

	shirt_sample(NM, 0.0, model);
	shirt_sample(NT, 0.37, target);
	for (size_t j = 0; j < NT; j++)
		known_warp(target[j], target[j]);
	/* Points off [0,1] and clumped (a diverging line search sees such). */
	for (size_t i = 0; i < NM; i++) {
		stretched[i][0] = 3.0 * model[i][0] - 1.0;
		stretched[i][1] = 0.01 * model[i][1] + 0.5;
	}
	for (int l = 0; l < RX_SIMD_COUNT; l++) {
		const enum rx_simd lv = (enum rx_simd)l;
		const int is_fused =
		        lv == RX_SIMD_AVX512 || lv == RX_SIMD_AVX2 || lv == RX_SIMD_NEON;
		if (!rx_simd_supported(lv)) {
			fprintf(stderr, "SKIP: simd level %s: not on this CPU or build\n",
			        rx_simd_name(lv));
			continue;
		}
		run_level(lv, model, is_fused ? mine : NULL);
		check_kmul(lv, kmine);
		run_level(lv, stretched, NULL);
		if (!is_fused)
			continue;
		if (first_fused == RX_SIMD_COUNT) {
			first_fused = lv;
			memcpy(fused, mine, sizeof(fused));
			memcpy(kfused, kmine, sizeof(kfused));
			continue;
		}
		RXT_CHECK(!memcmp(fused, mine, sizeof(fused)) &&
		                  !memcmp(kfused, kmine, sizeof(kfused)),
		          "%s and %s: not the same bits", rx_simd_name(first_fused),
		          rx_simd_name(lv));
	}
	return rxt_done();
}
