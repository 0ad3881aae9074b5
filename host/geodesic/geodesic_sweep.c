/* The CPU batched solver ("cpu-sweep"): Gauss–Seidel sweeps of the fast
 * marching triangle update over all vertices in four alternating orders (fast
 * sweeping), SW_LANES sources at a time as the lanes of one vector, until no
 * value drops by more than rel_tol times itself. It reaches the fixed point
 * fast marching computes (the same local update, in float like the OpenCL
 * solver's), and its cost per vertex is vector arithmetic over contiguous
 * lanes instead of a heap. */
#ifndef __clang__ /* clang has no optimize pragma; the fuzz build is the only clang one */
#pragma GCC optimize("O3", "no-math-errno", "no-trapping-math")
#endif
#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/par.h"
#include "core/simd.h"
#include "geodesic/geodesic_impl.h"

/* One chunk of sources: 16 floats, a 64-byte line a vertex; a chunk's field
 * (15K vertices: 0.9 MB) stays in the L2 cache while it is swept. */
#define SW_LANES 16

/* A vertex's key as bits that sort as the double does (−0 as +0: the key
 * comparison treats them as equal). */
static uint64_t sw_key_bits(double k)
{
	uint64_t u;

	if (k == 0)
		k = 0;
	memcpy(&u, &k, sizeof(u));
	return u >> 63 ? ~u : u | (1ull << 63);
}

void rx_geo_sweep_free(struct rx_geo_sweep *s)
{
	free(s->orig);
	free(s->rank);
	for (int k = 0; k < 2; k++) {
		free(s->ord[k].vert);
		free(s->ord[k].off);
		free(s->ord[k].ent);
	}
	memset(s, 0, sizeof(*s));
}

void rx_geo_corner(float g[10], const float *C, const float *A, const float *B)
{
	double e1[3], e2[3], g11 = 0, g12 = 0, g22 = 0, det, qa;

	for (int k = 0; k < 3; k++) {
		e1[k] = (double)A[k] - C[k];
		e2[k] = (double)B[k] - C[k];
		g11 += e1[k] * e1[k];
		g12 += e1[k] * e2[k];
		g22 += e2[k] * e2[k];
	}
	det = g11 * g22 - g12 * g12;
	qa = g11 + g22 - 2 * g12;
	g[0] = (float)sqrt(g11);
	g[1] = (float)sqrt(g22);
	g[2] = (float)g11;
	g[3] = (float)g12;
	g[4] = (float)g22;
	g[5] = (float)det;
	g[6] = (float)(g22 - g12);
	g[7] = (float)(g11 - g12);
	g[8] = (float)qa;
	/* rx_geo_update's degenerate cases take the edge updates only. */
	g[9] = det > 1e-12 * g11 * g22 && qa > 0 ? (float)(1.0 / qa) : NAN;
}

static void sw_entry_make(struct rx_geo_entry *e, const float *C, const float *A, const float *B)
{
	float g[10];

	rx_geo_corner(g, C, A, B);
	e->l1 = g[0], e->l2 = g[1], e->g11 = g[2], e->g12 = g[3], e->g22 = g[4];
	e->det = g[5], e->p = g[6], e->q = g[7], e->qa = g[8], e->inv_qa = g[9];
}

void rx_geo_plane_axes(const struct rx_mesh *m, int *ax, int *ay)
{
	float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
	int narrow = 2;

	for (uint32_t v = 0; v < m->n_vertices; v++)
		for (int k = 0; k < 3; k++) {
			lo[k] = fminf(lo[k], m->xyz[3 * (size_t)v + k]);
			hi[k] = fmaxf(hi[k], m->xyz[3 * (size_t)v + k]);
		}
	for (int k = 0; k < 3; k++)
		if (hi[k] - lo[k] < hi[narrow] - lo[narrow])
			narrow = k;
	*ax = narrow == 0 ? 1 : 0;
	*ay = narrow == 2 ? 1 : 2;
}

/* rx_geo_sweep_build's steps, each on two threads where the context has
 * them: 0, order k's sort by x + y (k 0) or x − y (k 1) in the mesh's plane
 * and its entries' offsets; 1, order 0's corner entries for positions
 * lo..hi; 2, order 1's entries for positions lo..hi, copied from order 0's
 * (a vertex's corners are the same in both orders: made once). */
struct sw_build_job {
	const struct rx_mesh *m;
	const struct rx_geo_topo *t;
	struct rx_geo_sweep *s;
	uint32_t *pos0; /* rank → position in order 0 (step 0 of order 0 fills it) */
	int ax, ay, k, step;
	uint32_t lo, hi;
	enum rx_status st;
};

static void sw_build_sort(struct sw_build_job *j)
{
	const struct rx_mesh *m = j->m;
	const struct rx_geo_topo *t = j->t;
	struct rx_geo_sweep *s = j->s;
	struct rx_geo_order *o = &s->ord[j->k];
	const uint32_t nv = m->n_vertices;
	uint64_t *key = rx_alloc_array(2 * ((size_t)nv + 1), sizeof(*key));
	uint32_t *tv = rx_alloc_array((size_t)nv + 1, sizeof(*tv));

	if (!key || !tv) {
		free(key);
		free(tv);
		j->st = RX_ERR_NOMEM;
		return;
	}
	for (uint32_t r = 0; r < nv; r++) {
		const float *p = m->xyz + 3 * (size_t)s->orig[r];
		key[r] = sw_key_bits(j->k ? (double)p[j->ax] - p[j->ay]
		                          : (double)p[j->ax] + p[j->ay]);
		o->vert[r] = r;
	}
	rx_geo_radix(key, o->vert, key + nv + 1, tv, nv);
	free(key);
	free(tv);
	o->off[0] = 0;
	for (uint32_t i = 0; i < nv; i++) {
		uint32_t v = s->orig[o->vert[i]];
		o->off[i + 1] = o->off[i] + (t->off[v + 1] - t->off[v]);
		if (j->pos0)
			j->pos0[o->vert[i]] = i;
	}
}

static void sw_build_pass(void *arg)
{
	struct sw_build_job *j = arg;
	const struct rx_mesh *m = j->m;
	const struct rx_geo_topo *t = j->t;
	struct rx_geo_sweep *s = j->s;
	const struct rx_geo_order *o0 = &s->ord[0];
	struct rx_geo_order *o1 = &s->ord[1];

	if (j->step == 0) {
		sw_build_sort(j);
		return;
	}
	for (uint32_t i = j->lo; i < j->hi; i++) {
		if (j->step == 2) {
			const uint32_t p = j->pos0[o1->vert[i]];
			memcpy(o1->ent + o1->off[i], o0->ent + o0->off[p],
			       (o0->off[p + 1] - o0->off[p]) * sizeof(*o1->ent));
			continue;
		}
		uint32_t v = s->orig[o0->vert[i]], n = 0;
		const float *C = m->xyz + 3 * (size_t)v;
		for (uint32_t e = t->off[v]; e < t->off[v + 1]; e++, n++) {
			uint32_t a = t->opp[2 * e], b = t->opp[2 * e + 1];
			struct rx_geo_entry *x = &o0->ent[o0->off[i] + n];
			sw_entry_make(x, C, m->xyz + 3 * (size_t)a, m->xyz + 3 * (size_t)b);
			x->a = s->rank[a];
			x->b = s->rank[b];
		}
	}
}

enum rx_status rx_geo_sweep_build(struct rx_ctx *ctx, const struct rx_mesh *m,
                                  const struct rx_geo_topo *t, struct rx_geo_sweep *s)
{
	uint32_t nv = m->n_vertices, ne = t->off[nv];
	struct sw_build_job jobs[2];
	uint64_t *code;
	uint32_t *pos0;
	const int par = rx_par_threads(ctx, 2) > 1;
	int ax, ay;

	memset(s, 0, sizeof(*s));
	s->nv = nv;
	s->orig = rx_alloc_array((size_t)nv + 1, sizeof(*s->orig));
	s->rank = rx_alloc_array((size_t)nv + 1, sizeof(*s->rank));
	code = rx_alloc_array((size_t)nv + 1, sizeof(*code));
	for (int k = 0; k < 2; k++) {
		s->ord[k].vert = rx_alloc_array((size_t)nv + 1, sizeof(uint32_t));
		s->ord[k].off = rx_alloc_array((size_t)nv + 1, sizeof(uint32_t));
		s->ord[k].ent = rx_alloc_array((size_t)ne + 1, sizeof(struct rx_geo_entry));
		if (!s->ord[k].vert || !s->ord[k].off || !s->ord[k].ent)
			code = (free(code), NULL);
	}
	if (!code || !s->orig || !s->rank) {
		free(code);
		rx_geo_sweep_free(s);
		return rx_error(ctx, RX_ERR_NOMEM, "geodesic sweep: out of memory");
	}
	rx_geo_plane_axes(m, &ax, &ay);
	rx_geo_morton(m, code);
	for (uint32_t i = 0; i < nv; i++) {
		s->orig[i] = (uint32_t)code[i];
		s->rank[s->orig[i]] = i;
	}
	free(code);
	pos0 = rx_alloc_array((size_t)nv + 1, sizeof(*pos0));
	if (!pos0) {
		rx_geo_sweep_free(s);
		return rx_error(ctx, RX_ERR_NOMEM, "geodesic sweep: out of memory");
	}
	for (int step = 0; step < 3; step++) {
		for (int k = 0; k < 2; k++) {
			jobs[k] = (struct sw_build_job){m,
			                                t,
			                                s,
			                                k == 0 || step ? pos0 : NULL,
			                                ax,
			                                ay,
			                                k,
			                                step,
			                                k ? nv / 2 : 0,
			                                k ? nv : nv / 2,
			                                RX_OK};
		}
		if (par)
			rx_par_run(2, sw_build_pass, jobs, sizeof(jobs[0]));
		else
			for (int k = 0; k < 2; k++)
				sw_build_pass(&jobs[k]);
		if (jobs[0].st != RX_OK || jobs[1].st != RX_OK) {
			free(pos0);
			rx_geo_sweep_free(s);
			return rx_error(ctx, RX_ERR_NOMEM, "geodesic sweep: out of memory");
		}
	}
	free(pos0);
	return RX_OK;
}

#ifdef __clang__
/* Every target must give the same bits: no fused multiply-adds (GCC's
 * default for this code is checked by test 302). */
#pragma STDC FP_CONTRACT OFF
#endif

/* Each SIMD level (core/simd.h) its instantiation of the one pass; the
 * scalar level one lane a vector, the reference the others are tested
 * against (test 302: the same bits on every level). */
#if defined(__x86_64__) && SW_LANES == 16
#include <immintrin.h>

/* The target as a function attribute (GCC and clang both honour it; clang
 * ignores GCC's target pragma). */
#define SW_TARGET    __attribute__((target("avx512f")))
#define SW_PASS      sw_pass_avx512
#define SW_W         16
#define SW_SQRT(p)   _mm512_storeu_ps((float *)(p), _mm512_sqrt_ps(_mm512_loadu_ps((float *)(p))))
#define SW_MIN(a, b) ((wf)_mm512_min_ps((__m512)(a), (__m512)(b)))
#define SW_ANY(c)    _mm512_test_epi32_mask((__m512i)(c), (__m512i)(c))
#include "geodesic/geodesic_sweep_pass.h"

#define SW_TARGET    __attribute__((target("avx2")))
#define SW_PASS      sw_pass_avx2
#define SW_W         8
#define SW_SQRT(p)   _mm256_storeu_ps((float *)(p), _mm256_sqrt_ps(_mm256_loadu_ps((float *)(p))))
#define SW_MIN(a, b) ((wf)_mm256_min_ps((__m256)(a), (__m256)(b)))
#define SW_ANY(c)    _mm256_movemask_ps((__m256)(c))
#include "geodesic/geodesic_sweep_pass.h"

#define SW_TARGET
#define SW_PASS      sw_pass_w4
#define SW_W         4
#define SW_SQRT(p)   _mm_storeu_ps((float *)(p), _mm_sqrt_ps(_mm_loadu_ps((float *)(p))))
#define SW_MIN(a, b) ((wf)_mm_min_ps((__m128)(a), (__m128)(b)))
#define SW_ANY(c)    _mm_movemask_ps((__m128)(c))
#include "geodesic/geodesic_sweep_pass.h"
#else
/* AArch64: four floats a vector are NEON's width. */
#define SW_TARGET
#define SW_PASS sw_pass_w4
#define SW_W    4
#define SW_SQRT(p)                                                                                 \
	do {                                                                                       \
		for (int l_ = 0; l_ < SW_W; l_++)                                                  \
			(*(p))[l_] = sqrtf((*(p))[l_]);                                            \
	} while (0)
#include "geodesic/geodesic_sweep_pass.h"
#endif

#define SW_TARGET
#define SW_PASS    sw_pass_scalar
#define SW_W       1
#define SW_SQRT(p) ((*(p))[0] = sqrtf((*(p))[0]))
#include "geodesic/geodesic_sweep_pass.h"

typedef uint32_t (*sw_pass_fn)(const struct rx_geo_order *o, uint32_t nv, int backward,
                               float *restrict uc, uint8_t *restrict dirty,
                               const uint16_t *restrict fixed, float tol);

static sw_pass_fn sw_pass_for(enum rx_simd s)
{
	switch (s) {
#if defined(__x86_64__) && SW_LANES == 16
	case RX_SIMD_AVX512: return sw_pass_avx512;
	case RX_SIMD_AVX2: return sw_pass_avx2;
	case RX_SIMD_SSE2: return sw_pass_w4;
#else
	case RX_SIMD_NEON: return sw_pass_w4;
#endif
	default: return sw_pass_scalar;
	}
}

struct sw_shared {
	sw_pass_fn pass;
	const struct rx_mesh *m;
	const struct rx_geo_topo *t;
	const struct rx_geo_sweep *s;
	const uint32_t *sources;
	size_t n, n_chunks;
	float *dist;
	float tol;
	int max_iter;
	atomic_size_t next; /* the next chunk to take */
};

struct sw_worker {
	struct sw_shared *sh;
	enum rx_status st;
	int sweeps;    /* the most any of its chunks needed */
	size_t failed; /* a chunk that hit the cap */
	uint32_t left; /* vertices still changing in it */
};

/* Chunk c: its sources' balls, sweeps until nothing changes, its columns of
 * the table. The result depends only on the chunk, not on the thread. */
static int sw_chunk(struct sw_shared *sh, struct rx_geo_fmm *f, size_t c, float *uc, uint8_t *dirty,
                    uint16_t *fixed, uint32_t *left)
{
	const struct rx_geo_sweep *s = sh->s;
	size_t j0 = c * SW_LANES, nl = sh->n - j0 < SW_LANES ? sh->n - j0 : SW_LANES;
	uint32_t nv = s->nv, changed = 1;
	int sweeps = 0;

	for (size_t i = 0; i < (size_t)nv * SW_LANES; i++)
		uc[i] = INFINITY;
	/* Dirty at first: the balls and their neighbours, the only vertices
	 * with a finite value or a finite neighbour; any other vertex is
	 * reached by the marks of a changed neighbour, and a visit before
	 * that (all neighbours infinite) changes nothing. The same fields and
	 * sweeps as all dirty, without the first sweep's visits upstream of
	 * the chunk's sources. */
	memset(dirty, 0, nv);
	memset(fixed, 0, (size_t)nv * sizeof(*fixed));
	for (size_t l = 0; l < nl; l++) {
		uint32_t src = sh->sources[j0 + l];
		uint32_t nb = rx_geo_ball(f, sh->t, src, RX_GEODESIC_INIT_RINGS);
		const uint32_t *ball = rx_geo_ball_list(f);
		const float *q = sh->m->xyz + 3 * (size_t)src;
		for (uint32_t b = 0; b < nb; b++) {
			const float *p = sh->m->xyz + 3 * (size_t)ball[b];
			double dx = (double)p[0] - q[0], dy = (double)p[1] - q[1],
			       dz = (double)p[2] - q[2];
			uint32_t k = s->rank[ball[b]];
			uc[(size_t)k * SW_LANES + l] = (float)sqrt(dx * dx + dy * dy + dz * dz);
			fixed[k] |= (uint16_t)(1u << l);
			dirty[k] = 1;
			for (uint32_t e = sh->t->off[ball[b]]; e < sh->t->off[ball[b] + 1]; e++) {
				dirty[s->rank[sh->t->opp[2 * e]]] = 1;
				dirty[s->rank[sh->t->opp[2 * e + 1]]] = 1;
			}
		}
	}
	while (changed) {
		if (sweeps >= sh->max_iter) {
			*left = changed;
			return -1;
		}
		/* s1 up, s2 up, s1 down, s2 down */
		changed = sh->pass(&s->ord[sweeps & 1], nv, sweeps >> 1 & 1, uc, dirty, fixed,
		                   sh->tol);
		sweeps++;
	}
	/* In the table's row order: its writes stream, the field's reads
	 * (in cache) jump. */
	for (uint32_t v = 0; v < nv; v++)
		memcpy(sh->dist + (size_t)v * sh->n + j0, uc + (size_t)s->rank[v] * SW_LANES,
		       nl * sizeof(float));
	return sweeps;
}

static void sw_work(void *arg)
{
	struct sw_worker *w = arg;
	struct sw_shared *sh = w->sh;
	uint32_t nv = sh->s->nv;
	struct rx_geo_fmm *f = NULL;
	/* Aligned for the vector loads; nv + 1 lines, a multiple of 64 bytes. */
	float *uc = aligned_alloc(64, ((size_t)nv + 1) * SW_LANES * sizeof(*uc));
	uint8_t *dirty = rx_alloc_array((size_t)nv + 1, 1);
	uint16_t *fixed = rx_alloc_array((size_t)nv + 1, sizeof(*fixed));
	size_t c;

	/* No rx_error here: the context is not the thread's; the caller reports. */
	if (!uc || !dirty || !fixed || rx_geo_fmm_create(NULL, nv, &f) != RX_OK)
		w->st = RX_ERR_NOMEM;
	else
		while (w->st == RX_OK && (c = atomic_fetch_add(&sh->next, 1)) < sh->n_chunks) {
			int k = sw_chunk(sh, f, c, uc, dirty, fixed, &w->left);
			if (k < 0) {
				w->st = RX_ERR_NOT_CONVERGED;
				w->failed = c;
			} else if (k > w->sweeps) {
				w->sweeps = k;
			}
		}
	rx_geo_fmm_destroy(f);
	free(uc);
	free(dirty);
	free(fixed);
}

static enum rx_status sw_init(struct rx_geodesic *g)
{
	(void)g;
	return RX_OK;
}

static void sw_fini(struct rx_geodesic *g)
{
	(void)g;
}

/* Chunks of SW_LANES sources go to the online CPUs (at most
 * RX_PAR_MAX_THREADS) one at a time as threads come free. */
static enum rx_status sw_fields(struct rx_geodesic *g, const struct rx_mesh *m,
                                const struct rx_geo_topo *t, const uint32_t *sources, size_t n,
                                float *dist)
{
	struct rx_geo_sweep s;
	struct sw_shared sh;
	struct sw_worker w[RX_PAR_MAX_THREADS];
	size_t nt;
	enum rx_status st;

	if ((st = rx_geo_sweep_build(g->ctx, m, t, &s)) != RX_OK)
		return st;
	sh = (struct sw_shared){sw_pass_for(rx_ctx_simd(g->ctx)),
	                        m,
	                        t,
	                        &s,
	                        sources,
	                        n,
	                        (n + SW_LANES - 1) / SW_LANES,
	                        dist,
	                        (float)g->rel_tol,
	                        g->max_iter ? g->max_iter : 4 * (int)m->n_vertices + 64,
	                        0};
	atomic_init(&sh.next, 0);
	nt = rx_par_threads(g->ctx, sh.n_chunks);
	/* A thread that cannot start leaves the chunks to the others. */
	for (size_t k = 0; k < nt; k++)
		w[k] = (struct sw_worker){&sh, RX_OK, 0, 0, 0};
	rx_par_run(nt, sw_work, w, sizeof(w[0]));
	rx_geo_sweep_free(&s);
	for (size_t k = 0; k < nt; k++) {
		if (w[k].sweeps > g->iterations)
			g->iterations = w[k].sweeps;
		if (w[k].st == RX_ERR_NOT_CONVERGED)
			return rx_error(g->ctx, RX_ERR_NOT_CONVERGED,
			                "geodesic cpu-sweep: %d sweeps and %u vertices still "
			                "changing in sources %zu.. (tolerance %g)",
			                sh.max_iter, w[k].left, w[k].failed * SW_LANES, g->rel_tol);
		if (w[k].st != RX_OK)
			return rx_error(g->ctx, w[k].st, "geodesic cpu-sweep: out of memory");
	}
	return RX_OK;
}

const struct rx_geodesic_ops rx_geodesic_sweep_ops = {"cpu-sweep", sw_init, sw_fields, sw_fini};
