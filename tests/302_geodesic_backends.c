/* Geodesic fields on every implementation against the CPU reference: the
 * batched CPU sweep and the batched OpenCL solver on the analytic shapes' depth meshes (mean
 * relative difference <= 0.1%, the same bits when run twice, the iteration cap reported), and
 * degenerate meshes on every implementation. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geodesic/geodesic.h"
#include "geodesic/shapes.h"
#include "core/simd.h"
#include "rxtest.h"

/* More than one chunk of the CPU sweep (16 lanes), the second one partial. */
#define N_SOURCES 20

static enum rx_status shape_mesh(struct rx_ctx *ctx, enum rx_geodesic_shape s, struct rx_mesh *m)
{
	struct rx_scene sc;
	struct rx_smooth *sm = NULL;
	struct rx_mesh_params p;
	enum rx_status st;

	if ((st = rx_geodesic_shape_scene(ctx, s, 1, 0.001, &sc)) != RX_OK)
		return st;
	rx_mesh_params_default(&p);
	if ((st = rx_smooth_create(ctx, RX_IMPL_CPU, &sm)) == RX_OK)
		st = rx_mesh_from_depth(ctx, sm, &sc, NULL, &p, m);
	rx_smooth_destroy(sm);
	rx_scene_free(&sc);
	return st;
}

/* Mean relative difference over finite reference values away from 0. */
static double mean_rel_diff(const float *got, const float *ref, size_t n, long *bad)
{
	double sum = 0;
	long k = 0;

	*bad = 0;
	for (size_t i = 0; i < n; i++) {
		if (isinf(ref[i]) || isinf(got[i])) {
			*bad += isinf(ref[i]) != isinf(got[i]);
			continue;
		}
		if (!(ref[i] > 1e-3f)) {
			*bad += !(fabsf(got[i] - ref[i]) <= 1e-4f);
			continue;
		}
		sum += fabs((double)got[i] - ref[i]) / ref[i];
		k++;
	}
	return k ? sum / k : INFINITY;
}

static void compare_shapes(struct rx_ctx *ctx, struct rx_geodesic *cpu, struct rx_geodesic *dev)
{
	for (int s = RX_SHAPE_PLANE; s <= RX_SHAPE_CYLINDER; s++) {
		const char *name = rx_geodesic_shape_name((enum rx_geodesic_shape)s);
		struct rx_mesh m = {0};
		uint32_t src[N_SOURCES];
		float *ref = NULL, *got = NULL, *again = NULL;
		double d;
		long bad;

		RXT_OK(ctx, shape_mesh(ctx, (enum rx_geodesic_shape)s, &m));
		if (!m.n_vertices)
			continue;
		/* Spread over the mesh, boundary vertices included. */
		for (int j = 0; j < N_SOURCES; j++)
			src[j] = (uint32_t)(((uint64_t)m.n_vertices * (2 * j + 1)) /
			                    (2 * N_SOURCES));
		src[N_SOURCES - 1] = 0;
		ref = calloc((size_t)m.n_vertices * N_SOURCES, sizeof(float));
		got = calloc((size_t)m.n_vertices * N_SOURCES, sizeof(float));
		again = calloc((size_t)m.n_vertices * N_SOURCES, sizeof(float));
		RXT_CHECK(ref && got && again, "memory");
		if (!ref || !got || !again)
			break;
		RXT_OK(ctx, rx_geodesic_fields(cpu, &m, src, N_SOURCES, ref));
		RXT_OK(ctx, rx_geodesic_fields(dev, &m, src, N_SOURCES, got));
		int sweeps = rx_geodesic_iterations(dev);
		d = mean_rel_diff(got, ref, (size_t)m.n_vertices * N_SOURCES, &bad);
		fprintf(stderr,
		        "%s %s: %u vertices × %d sources, %d sweeps: mean rel diff %.5f%%\n",
		        rx_geodesic_name(dev), name, m.n_vertices, N_SOURCES, sweeps, 100 * d);
		RXT_CHECK(d <= 0.001, "%s: mean relative difference %.4f%% > 0.1%%", name, 100 * d);
		RXT_CHECK(bad == 0, "%s: %ld values disagree on reachability or near 0", name, bad);
		RXT_OK(ctx, rx_geodesic_fields(dev, &m, src, N_SOURCES, again));
		RXT_CHECK(!memcmp(got, again, (size_t)m.n_vertices * N_SOURCES * sizeof(float)),
		          "%s: two runs differ", name);
		if (s == RX_SHAPE_PLANE) {
			enum rx_status st;
			RXT_OK(ctx, rx_geodesic_set_tolerance(dev, 1e-5, 2));
			st = rx_geodesic_fields(dev, &m, src, N_SOURCES, again);
			RXT_CHECK(st == RX_ERR_NOT_CONVERGED &&
			                  strstr(rx_ctx_errmsg(ctx), "sweeps"),
			          "cap of 2 sweeps: %s: %s", rx_status_str(st), rx_ctx_errmsg(ctx));
			RXT_OK(ctx, rx_geodesic_set_tolerance(dev, 1e-5, 0));
		}
		free(ref);
		free(got);
		free(again);
		rx_mesh_free(&m);
	}
}

/* A 6×5 grid (0.01 m) with a zero-area triangle, a separate quad, and an
 * isolated vertex; the source sits on the boundary. */
static void degenerate(struct rx_ctx *ctx, struct rx_geodesic *g)
{
	enum { GW = 6, GH = 5, NG = GW * GH };
	struct rx_mesh m;
	uint32_t t = 0, src[2] = {0, NG};
	float d[(NG + 5) * 2];

	RXT_OK(ctx, rx_mesh_alloc(ctx, &m, NG + 5, 2 * (GW - 1) * (GH - 1) + 3));
	if (!m.xyz)
		return;
	for (uint32_t y = 0; y < GH; y++)
		for (uint32_t x = 0; x < GW; x++) {
			float *p = m.xyz + 3 * (y * GW + x);
			p[0] = 0.01f * x;
			p[1] = 0.01f * y;
			p[2] = 1.0f;
		}
	for (uint32_t y = 0; y + 1 < GH; y++)
		for (uint32_t x = 0; x + 1 < GW; x++) {
			uint32_t a = y * GW + x,
			         q[6] = {a, a + GW, a + GW + 1, a, a + GW + 1, a + 1};
			memcpy(m.tri + 3 * t, q, sizeof(q));
			t += 2;
		}
	/* zero area: three collinear grid vertices on the first row */
	m.tri[3 * t] = 0, m.tri[3 * t + 1] = 1, m.tri[3 * t + 2] = 2, t++;
	/* a second component: vertices NG..NG+3, a unit square far away */
	for (int k = 0; k < 4; k++) {
		float *p = m.xyz + 3 * (NG + k);
		p[0] = 5.0f + 0.01f * (k & 1);
		p[1] = 0.01f * (k >> 1);
		p[2] = 1.0f;
	}
	m.tri[3 * t] = NG, m.tri[3 * t + 1] = NG + 2, m.tri[3 * t + 2] = NG + 3, t++;
	m.tri[3 * t] = NG, m.tri[3 * t + 1] = NG + 3, m.tri[3 * t + 2] = NG + 1, t++;
	/* NG + 4 is isolated at the origin of nothing */
	RXT_OK(ctx, rx_geodesic_fields(g, &m, src, 2, d));
	int finite_ok = 1, inf_ok = 1;
	for (uint32_t v = 0; v < NG + 5; v++) {
		float a = d[2 * v], b = d[2 * v + 1];
		if (v < NG) {
			float ex = hypotf(m.xyz[3 * v], m.xyz[3 * v + 1]);
			finite_ok &= isfinite(a) && fabsf(a - ex) <= 0.05f * ex + 1e-6f;
			inf_ok &= isinf(b);
		} else if (v < NG + 4) {
			finite_ok &= isfinite(b) && b <= 0.03f;
			inf_ok &= isinf(a);
		} else {
			inf_ok &= isinf(a) && isinf(b);
		}
	}
	RXT_CHECK(finite_ok, "%s: finite fields on the source's component", rx_geodesic_name(g));
	RXT_CHECK(inf_ok, "%s: infinity off the source's component", rx_geodesic_name(g));
	RXT_CHECK(d[0] == 0.0f && d[2 * NG + 1] == 0.0f, "%s: zero at the sources",
	          rx_geodesic_name(g));
	src[0] = NG + 4;
	RXT_OK(ctx, rx_geodesic_fields(g, &m, src, 1, d));
	RXT_CHECK(d[NG + 4] == 0.0f && isinf(d[0]), "%s: isolated source", rx_geodesic_name(g));
	src[0] = NG + 5;
	RXT_CHECK(rx_geodesic_fields(g, &m, src, 1, d) == RX_ERR_INVALID_ARG,
	          "source out of range");
	m.tri[0] = NG + 9;
	RXT_CHECK(rx_geodesic_fields(g, &m, src, 1, d) == RX_ERR_FORMAT, "bad triangle: %s",
	          rx_ctx_errmsg(ctx));
	rx_mesh_free(&m);
}

/* The sweep at every SIMD level this machine has (others: a printed skip)
 * gives the bits of its one-lane scalar instantiation: no level fuses or
 * reorders an operation (the pass is one source, written once). */
static void sweep_levels(struct rx_ctx *ctx, struct rx_geodesic *sw)
{
	struct rx_mesh m = {0};
	uint32_t src[N_SOURCES];
	float *ref = NULL, *got = NULL;
	const enum rx_simd saved = rx_ctx_simd(ctx);

	RXT_OK(ctx, shape_mesh(ctx, RX_SHAPE_SPHERE_CAP, &m));
	for (int j = 0; j < N_SOURCES; j++)
		src[j] = (uint32_t)(((uint64_t)m.n_vertices * (2 * j + 1)) / (2 * N_SOURCES));
	ref = calloc((size_t)m.n_vertices * N_SOURCES, sizeof(float));
	got = calloc((size_t)m.n_vertices * N_SOURCES, sizeof(float));
	RXT_CHECK(m.n_vertices && ref && got, "memory");
	if (m.n_vertices && ref && got) {
		RXT_OK(ctx, rx_ctx_set_simd(ctx, RX_SIMD_SCALAR));
		RXT_OK(ctx, rx_geodesic_fields(sw, &m, src, N_SOURCES, ref));
		for (int l = 1; l < RX_SIMD_COUNT; l++) {
			const enum rx_simd lv = (enum rx_simd)l;
			if (!rx_simd_supported(lv)) {
				fprintf(stderr, "SKIP cpu-sweep %s: not on this CPU or build\n",
				        rx_simd_name(lv));
				continue;
			}
			RXT_OK(ctx, rx_ctx_set_simd(ctx, lv));
			memset(got, 0, (size_t)m.n_vertices * N_SOURCES * sizeof(float));
			RXT_OK(ctx, rx_geodesic_fields(sw, &m, src, N_SOURCES, got));
			RXT_CHECK(
			        !memcmp(ref, got, (size_t)m.n_vertices * N_SOURCES * sizeof(float)),
			        "cpu-sweep %s: not the bits of scalar", rx_simd_name(lv));
			fprintf(stderr, "cpu-sweep %s: the bits of scalar\n", rx_simd_name(lv));
		}
	}
	rx_ctx_set_simd(ctx, saved);
	free(ref);
	free(got);
	rx_mesh_free(&m);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_geodesic *cpu = NULL, *dev = NULL, *sweep = NULL;
	enum rx_status st;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_REQUIRE(rx_geodesic_create(ctx, RX_IMPL_CPU, &cpu) == RX_OK, "cpu");
	RXT_CHECK(rx_geodesic_create(ctx, RX_IMPL_VULKAN, &dev) == RX_ERR_UNSUPPORTED,
	          "no vulkan geodesic");
	degenerate(ctx, cpu);
	RXT_REQUIRE(rx_geodesic_create_named(ctx, "cpu-sweep", &dev) == RX_OK, "cpu-sweep: %s",
	            rx_ctx_errmsg(ctx));
	RXT_CHECK(!strcmp(rx_geodesic_name(dev), "cpu-sweep"), "name");
	RXT_CHECK(rx_geodesic_create_named(ctx, "gpu", &sweep) == RX_ERR_UNSUPPORTED && !sweep,
	          "unknown name");
	degenerate(ctx, dev);
	compare_shapes(ctx, cpu, dev);
	sweep_levels(ctx, dev);
	rx_geodesic_destroy(dev);
	dev = NULL;
	st = rx_geodesic_create(ctx, RX_IMPL_OPENCL, &dev);
	if (st == RX_ERR_NO_DEVICE) {
		fprintf(stderr, "SKIP opencl: %s\n", rx_ctx_errmsg(ctx));
	} else {
		RXT_CHECK(st == RX_OK, "opencl: %s", rx_ctx_errmsg(ctx));
		if (st == RX_OK) {
			RXT_CHECK(!strcmp(rx_geodesic_name(dev), "opencl"), "name");
			degenerate(ctx, dev);
			compare_shapes(ctx, cpu, dev);
		}
		/* The GPU's tile solver, whatever the device. */
		rx_geodesic_destroy(dev);
		dev = NULL;
		RXT_CHECK(rx_geodesic_create_named(ctx, "opencl-tiles", &dev) == RX_OK,
		          "opencl-tiles: %s", rx_ctx_errmsg(ctx));
		if (dev) {
			degenerate(ctx, dev);
			compare_shapes(ctx, cpu, dev);
		}
	}
	rx_geodesic_destroy(dev);
	rx_geodesic_destroy(cpu);
	rx_ctx_destroy(ctx);
	if (!rxt_failures && st == RX_ERR_NO_DEVICE)
		RXT_SKIP("no OpenCL device: only the CPU ran");
	return rxt_done();
}
