/* Geodesic fields on every implementation: the batched CPU sweep and the batched OpenCL
 * solvers on the analytic shapes' depth meshes (the same bits when run twice, the iteration cap
 * reported), and degenerate meshes. Each against the CPU reference (fast marching), and the
 * sweep's SIMD levels against its scalar bits: test 013, ops "geodesic-fields",
 * "geodesic-tiles", "sweep-bits". The orders' radix sort against qsort. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geodesic/geodesic.h"
#include "geodesic/geodesic_impl.h"
#include "geodesic/shapes.h"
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

static void repeat_shapes(struct rx_ctx *ctx, struct rx_geodesic *dev)
{
	for (int s = RX_SHAPE_PLANE; s <= RX_SHAPE_CYLINDER; s++) {
		const char *name = rx_geodesic_shape_name((enum rx_geodesic_shape)s);
		struct rx_mesh m = {0};
		uint32_t src[N_SOURCES];
		float *got = NULL, *again = NULL;

		RXT_OK(ctx, shape_mesh(ctx, (enum rx_geodesic_shape)s, &m));
		if (!m.n_vertices)
			continue;
		/* Spread over the mesh, boundary vertices included. */
		for (int j = 0; j < N_SOURCES; j++)
			src[j] = (uint32_t)(((uint64_t)m.n_vertices * (2 * j + 1)) /
			                    (2 * N_SOURCES));
		src[N_SOURCES - 1] = 0;
		got = calloc((size_t)m.n_vertices * N_SOURCES, sizeof(float));
		again = calloc((size_t)m.n_vertices * N_SOURCES, sizeof(float));
		RXT_CHECK(got && again, "memory");
		if (!got || !again)
			break;
		RXT_OK(ctx, rx_geodesic_fields(dev, &m, src, N_SOURCES, got));
		fprintf(stderr, "%s %s: %u vertices × %d sources, %d sweeps\n",
		        rx_geodesic_name(dev), name, m.n_vertices, N_SOURCES,
		        rx_geodesic_iterations(dev));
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

static uint64_t lcg(uint64_t *x)
{
	*x = *x * 6364136223846793005ull + 1442695040888963407ull;
	return *x >> 11;
}

static int by_pair(const void *x, const void *y)
{
	const uint64_t *p = x, *q = y;
	return p[0] != q[0] ? (p[0] < q[0] ? -1 : 1) : (p[1] > q[1]) - (p[1] < q[1]);
}

static int by_key(const void *x, const void *y)
{
	uint64_t p = *(const uint64_t *)x, q = *(const uint64_t *)y;
	return (p > q) - (p < q);
}

/* rx_geo_radix: pairs with many equal keys (spread over several bytes) keep
 * their rank order, as qsort by (key, rank) gives; keys alone, every byte
 * varying; 0 and 1 keys; the Morton order of a depth mesh ascends and holds
 * every vertex once. */
static void radix(struct rx_ctx *ctx)
{
	enum { N = 3000 };
	uint64_t *key = malloc(N * sizeof(*key)), *tk = malloc(N * sizeof(*tk));
	uint64_t *pair = malloc(2 * N * sizeof(*pair)), x = 7;
	uint32_t *val = malloc(N * sizeof(*val)), *tv = malloc(N * sizeof(*tv));
	struct rx_mesh m = {0};
	int bad = 0;

	RXT_CHECK(key && tk && pair && val && tv, "memory");
	if (!key || !tk || !pair || !val || !tv)
		goto out;
	for (uint32_t i = 0; i < N; i++) {
		key[i] = (lcg(&x) % 40) << 44 | (lcg(&x) % 3) << 9 | (lcg(&x) % 2);
		val[i] = i;
		pair[2 * i] = key[i];
		pair[2 * i + 1] = i;
	}
	rx_geo_radix(key, val, tk, tv, N);
	qsort(pair, N, 2 * sizeof(*pair), by_pair);
	for (uint32_t i = 0; i < N; i++)
		bad += key[i] != pair[2 * i] || val[i] != pair[2 * i + 1];
	RXT_CHECK(!bad, "radix pairs: %d of %d differ from qsort", bad, N);
	for (uint32_t i = 0; i < N; i++)
		pair[i] = key[i] = lcg(&x) << 11 ^ lcg(&x);
	rx_geo_radix(key, NULL, tk, NULL, N);
	qsort(pair, N, sizeof(*pair), by_key);
	bad = 0;
	for (uint32_t i = 0; i < N; i++)
		bad += key[i] != pair[i];
	RXT_CHECK(!bad, "radix keys: %d of %d differ from qsort", bad, N);
	key[0] = 5;
	rx_geo_radix(key, NULL, tk, NULL, 1);
	rx_geo_radix(key, NULL, tk, NULL, 0);
	RXT_CHECK(key[0] == 5, "one key");
	RXT_OK(ctx, shape_mesh(ctx, RX_SHAPE_SPHERE_CAP, &m));
	free(key);
	free(tk);
	key = malloc(((size_t)m.n_vertices + 1) * sizeof(*key));
	tk = calloc((size_t)m.n_vertices + 1, sizeof(*tk));
	RXT_CHECK(key && tk && m.n_vertices > 1000, "memory, mesh");
	if (!key || !tk)
		goto out;
	rx_geo_morton(&m, key);
	bad = 0;
	for (uint32_t i = 0; i < m.n_vertices; i++) {
		bad += i && key[i] <= key[i - 1];
		bad += (uint32_t)key[i] >= m.n_vertices || tk[(uint32_t)key[i]]++;
	}
	RXT_CHECK(!bad, "morton order: %d faults in %u vertices", bad, m.n_vertices);
out:
	rx_mesh_free(&m);
	free(key);
	free(tk);
	free(pair);
	free(val);
	free(tv);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_geodesic *cpu = NULL, *dev = NULL, *sweep = NULL;
	enum rx_status st;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_REQUIRE(rx_geodesic_create(ctx, RX_IMPL_CPU, &cpu) == RX_OK, "cpu");
	RXT_CHECK(rx_geodesic_create(ctx, RX_IMPL_VULKAN, &dev) == RX_ERR_INVALID_ARG,
	          "no vulkan geodesic");
	degenerate(ctx, cpu);
	radix(ctx);
	RXT_REQUIRE(rx_geodesic_create_named(ctx, "cpu-sweep", &dev) == RX_OK, "cpu-sweep: %s",
	            rx_ctx_errmsg(ctx));
	RXT_CHECK(!strcmp(rx_geodesic_name(dev), "cpu-sweep"), "name");
	RXT_CHECK(rx_geodesic_create_named(ctx, "gpu", &sweep) == RX_ERR_INVALID_ARG && !sweep &&
	                  !strcmp(rx_ctx_errmsg(ctx),
	                          "unknown geodesic implementation 'gpu' (have: "
	                          "cpu, cpu-sweep, opencl, opencl-tiles)"),
	          "unknown name");
	degenerate(ctx, dev);
	repeat_shapes(ctx, dev);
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
			repeat_shapes(ctx, dev);
		}
		/* The GPU's tile solver, whatever the device. */
		rx_geodesic_destroy(dev);
		dev = NULL;
		RXT_CHECK(rx_geodesic_create_named(ctx, "opencl-tiles", &dev) == RX_OK,
		          "opencl-tiles: %s", rx_ctx_errmsg(ctx));
		if (dev) {
			degenerate(ctx, dev);
			repeat_shapes(ctx, dev);
		}
	}
	rx_geodesic_destroy(dev);
	rx_geodesic_destroy(cpu);
	rx_ctx_destroy(ctx);
	if (!rxt_failures && st == RX_ERR_NO_DEVICE)
		RXT_SKIP("no OpenCL device: only the CPU ran");
	return rxt_done();
}
