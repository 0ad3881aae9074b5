/* The NEON instantiation of the width-generic kernels against their scalar
 * references, built for AArch64 apart from the library (scripts/arm.sh:
 * aarch64-linux-gnu-gcc -static, run under qemu-aarch64). It links the
 * library's own objects for the kernels and their drivers (register_simd.c,
 * register_cpu.c, tps_simd.c, geodesic_sweep.c, ...; arm_stubs.c stands in
 * for the devices, LAPACK and cJSON), so the bodies are the ones the library
 * runs. The tolerances are test 013's. One line per kernel: PASS, FAIL or
 * SKIP with why; exit 0 when none failed. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench/reg_shapes.h"
#include "tests/cpd_fixture.h"
#include "geodesic/geodesic.h"
#include "register/register_impl.h"
#include "tps/tps_impl.h"

#define NM 403 /* not a multiple of the vector width: the tails run too */
#define NT 397

static int failed;

static void report(const char *kernel, int ok, const char *fmt, double err)
{
	printf("%s %s neon: ", ok ? "PASS" : "FAIL", kernel);
	printf(fmt, err);
	printf("\n");
	failed += !ok;
}

/* Test 013's gmm-sums: each sum within 1e-9 of its largest magnitude. */
static void check_sums(void)
{
	static double model[NM][2], target[NT][2], ref[NM * RX_GSUM_N], got[NM * RX_GSUM_N];
	const double sigmas[] = {0.5, 0.2, 0.1, 0.05, 0.02};
	double worst = 0;

	shirt_sample(NM, 0.0, model);
	shirt_sample(NT, 0.37, target);
	for (size_t j = 0; j < NT; j++)
		known_warp(target[j], target[j]);
	for (size_t s = 0; s < sizeof(sigmas) / sizeof(sigmas[0]); s++) {
		rx_register_cpu_sums(RX_SIMD_SCALAR, NULL, &model[0][0], NM, &target[0][0], NT,
		                     sigmas[s], ref);
		rx_register_cpu_sums(RX_SIMD_NEON, NULL, &model[0][0], NM, &target[0][0], NT,
		                     sigmas[s], got);
		for (int c = 0; c < RX_GSUM_N; c++) {
			double d = 0, sc = 0;
			for (size_t i = 0; i < NM; i++) {
				double e = fabs(got[i * RX_GSUM_N + c] - ref[i * RX_GSUM_N + c]);
				d = e <= d ? d : (isnan(e) ? INFINITY : e);
				sc = fmax(sc, fabs(ref[i * RX_GSUM_N + c]));
			}
			d = sc > 0 ? d / sc : INFINITY;
			worst = d <= worst ? worst : d;
		}
	}
	report("gmm-sums", worst <= 1e-9, "max error %.2g of each sum's max (tolerance 1e-9)",
	       worst);
}

/* Test 013's k-products: within 1e-13 of the largest |K v|. */
static void check_kmul(void)
{
	static double model[NM][2], kmat[NM * NM], vx[NM], vy[NM], rx[NM], ry[NM], ox[NM], oy[NM];
	const struct rx_gmm_kernels *k = rx_gmm_kernels(RX_SIMD_NEON);
	double d = 0, s = 0;

	if (!k) {
		printf("FAIL k-products neon: no NEON kernels in this build\n");
		failed++;
		return;
	}
	shirt_sample(NM, 0.0, model);
	for (size_t i = 0; i < NM; i++) {
		vx[i] = sin(0.3 * (double)i);
		vy[i] = cos(0.7 * (double)i) - 0.2;
		for (size_t j = 0; j < NM; j++) {
			double dx = model[i][0] - model[j][0], dy = model[i][1] - model[j][1];
			kmat[i * NM + j] = rx_register_tps_u(dx * dx + dy * dy);
		}
	}
	rx_register_kmul_plain(kmat, NM, 0, NM, vx, vy, rx, ry);
	k->kmul(kmat, NM, 0, 101, vx, vy, ox, oy); /* rows split in two ranges */
	k->kmul(kmat, NM, 101, NM, vx, vy, ox, oy);
	for (size_t i = 0; i < NM; i++) {
		d = fmax(d, fmax(fabs(ox[i] - rx[i]), fabs(oy[i] - ry[i])));
		s = fmax(s, fmax(fabs(rx[i]), fabs(ry[i])));
	}
	d = isfinite(d) && s > 0 ? d / s : INFINITY;
	report("k-products", d <= 1e-13, "max error %.2g of max |K v| (tolerance 1e-13)", d);
}

/* Test 013's cpd-mstep: the reference loops' bits. */
static void check_cpd_mstep(void)
{
	static struct bc_state s;
	static double ref[BC_N], got[BC_N];
	const struct rx_gmm_kernels *k = rx_gmm_kernels(RX_SIMD_NEON);

	if (!k) {
		printf("FAIL cpd-mstep neon: no NEON kernels in this build\n");
		failed++;
		return;
	}
	bc_fill(&s);
	bc_compute(NULL, &s, ref);
	bc_compute(k, &s, got);
	report("cpd-mstep", bc_differ(ref, got, BC_N) == 0,
	       "%.0f values differ from the reference loops (tolerance 0)",
	       (double)bc_differ(ref, got, BC_N));
}

/* Test 013's tps-eval on the rows alone: a model with fixed weights (the
 * rows do not care how they were solved), within 1e-13 of max |W|. */
static void check_tps_rows(void)
{
	enum { N = 117, NX = 500 }; /* N: a tail of 5 past the blocks of 8 */
	const rx_tps_rows_fn rows = rx_tps_rows(RX_SIMD_NEON);
	static double w[2 * N], wu[N], wv[N], c[3 * N], x[3 * NX], ref[2 * NX], got[2 * NX];
	static double ln_tab[2 * RX_TPS_LN_TAB];
	static float g[NX * N];
	struct rx_tps_model m = {
	        N, 1.0 / 0.6, {0.1, 0.0, 1.5}, {300, 200}, {{900, 40, 5}, {-30, 800, 7}},
	        w, ln_tab};
	double sc = 1, e = 0;

	if (!rows) {
		printf("SKIP tps-rows neon: no NEON instantiation of tps_simd_kern.h yet "
		       "(rx_tps_rows(neon) runs the reference)\n");
		return;
	}
	for (int k = 0; k < RX_TPS_LN_TAB; k++) {
		ln_tab[2 * k] = log(1.0 + (double)k / RX_TPS_LN_TAB);
		ln_tab[2 * k + 1] = 1.0 / (1.0 + (double)k / RX_TPS_LN_TAB);
	}
	for (int j = 0; j < N; j++) {
		double a = 2 * M_PI * j / N;
		c[3 * j] = 0.3 * cos(a), c[3 * j + 1] = 0.2 * sin(a), c[3 * j + 2] = 1.5;
		wu[j] = w[2 * j] = 40 * sin(1.7 * j);
		wv[j] = w[2 * j + 1] = 30 * cos(0.9 * j);
	}
	for (int i = 0; i < NX; i++) {
		double a = 0.37 * i, r = 0.95 * (i + 0.5) / NX;
		x[3 * i] = 0.3 * r * cos(a), x[3 * i + 1] = 0.2 * r * sin(a), x[3 * i + 2] = 1.5;
		for (int j = 0; j < N; j++)
			g[(size_t)i * N + j] =
			        (float)hypot(x[3 * i] - c[3 * j], x[3 * i + 1] - c[3 * j + 1]);
	}
	g[7] = 0.0f; /* a vertex on a control point: κ(0) = 0 */
	{
		struct rx_tps_job job = {NX, x, g, ref};
		rx_tps_eval_ref(&m, &job);
		job.out = got;
		rows(&m, &job, wu, wv);
	}
	for (int i = 0; i < 2 * NX; i++)
		sc = fmax(sc, fabs(ref[i]));
	for (int i = 0; i < 2 * NX; i++) {
		double d = fabs(got[i] - ref[i]) / sc;
		e = d <= e ? e : (isnan(d) ? INFINITY : d);
	}
	report("tps-rows", e <= 1e-13, "max error %.2g of max |W| (tolerance 1e-13)", e);
}

/* A curved 60 × 50 grid patch (a cylinder of radius 0.3 m), 1 cm steps. */
static int grid_mesh(struct rx_mesh *m)
{
	enum { GW = 60, GH = 50 };
	uint32_t t = 0;

	memset(m, 0, sizeof(*m));
	m->n_vertices = GW * GH;
	m->n_triangles = 2 * (GW - 1) * (GH - 1);
	m->xyz = malloc(3 * sizeof(float) * m->n_vertices);
	m->tri = malloc(3 * sizeof(uint32_t) * m->n_triangles);
	if (!m->xyz || !m->tri)
		return -1;
	for (uint32_t y = 0; y < GH; y++)
		for (uint32_t xx = 0; xx < GW; xx++) {
			float *p = m->xyz + 3 * (y * GW + xx), a = 0.01f * (float)xx / 0.3f;
			p[0] = 0.3f * sinf(a);
			p[1] = 0.01f * (float)y;
			p[2] = 1.5f - 0.3f * cosf(a);
		}
	for (uint32_t y = 0; y + 1 < GH; y++)
		for (uint32_t xx = 0; xx + 1 < GW; xx++) {
			uint32_t a = y * GW + xx,
			         q[6] = {a, a + GW, a + GW + 1, a, a + GW + 1, a + 1};
			memcpy(m->tri + 3 * t, q, sizeof(q));
			t += 2;
		}
	return 0;
}

/* Test 013's sweep-bits: the NEON pass gives the scalar pass's bits; and
 * both within test 013's geodesic-fields tolerance of fast marching. */
static void check_sweep(void)
{
	enum { NS = 20 }; /* more than one chunk of 16 lanes, the second partial */
	struct rx_ctx *ctx = NULL;
	struct rx_geodesic *sw = NULL, *fmm = NULL;
	struct rx_mesh m;
	uint32_t src[NS];
	float *ref = NULL, *got = NULL, *fm = NULL;
	size_t cells = 0, differ = 0;
	double sum = 0;
	long k = 0;

	if (grid_mesh(&m) || rx_ctx_create(&ctx) != RX_OK ||
	    rx_geodesic_create_named(ctx, "cpu-sweep", &sw) != RX_OK ||
	    rx_geodesic_create(ctx, RX_IMPL_CPU, &fmm) != RX_OK)
		goto fail;
	cells = (size_t)m.n_vertices * NS;
	ref = malloc(cells * sizeof(float));
	got = malloc(cells * sizeof(float));
	fm = malloc(cells * sizeof(float));
	if (!ref || !got || !fm)
		goto fail;
	for (int j = 0; j < NS; j++)
		src[j] = (uint32_t)(((uint64_t)m.n_vertices * (2 * j + 1)) / (2 * NS));
	if (rx_ctx_set_simd(ctx, RX_SIMD_SCALAR) != RX_OK ||
	    rx_geodesic_fields(sw, &m, src, NS, ref) != RX_OK ||
	    rx_ctx_set_simd(ctx, RX_SIMD_NEON) != RX_OK ||
	    rx_geodesic_fields(sw, &m, src, NS, got) != RX_OK ||
	    rx_geodesic_fields(fmm, &m, src, NS, fm) != RX_OK)
		goto fail;
	for (size_t i = 0; i < cells; i++) {
		differ += memcmp(&ref[i], &got[i], sizeof(float)) != 0;
		if (fm[i] > 1e-3f && isfinite(fm[i])) {
			sum += fabs((double)got[i] - fm[i]) / fm[i];
			k++;
		}
	}
	report("sweep-bits", differ == 0, "%.0f values differ from the scalar pass (tolerance 0)",
	       (double)differ);
	sum = k ? sum / (double)k : INFINITY;
	report("sweep-fields", sum <= 1e-3, "mean rel %.2g against fast marching (tolerance 1e-3)",
	       sum);
	goto done;
fail:
	printf("FAIL sweep neon: %s\n", ctx ? rx_ctx_errmsg(ctx) : "setup");
	failed++;
done:
	free(ref);
	free(got);
	free(fm);
	free(m.xyz);
	free(m.tri);
	rx_geodesic_destroy(sw);
	rx_geodesic_destroy(fmm);
	rx_ctx_destroy(ctx);
}

int main(void)
{
	if (!rx_simd_supported(RX_SIMD_NEON)) {
		printf("SKIP: this build or CPU has no NEON level (built for AArch64?)\n");
		return 77;
	}
	check_sums();
	check_kmul();
	check_cpd_mstep();
	check_tps_rows();
	check_sweep();
	printf("%d failed\n", failed);
	return failed ? 1 : 0;
}
