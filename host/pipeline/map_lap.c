/* The refinement's linear solves (map_refine.c): the graph Laplacian of a
 * triangle mesh plus per-vertex data weights on its diagonal, factored by
 * CHOLMOD (SuiteSparse), once: the weights do not change between the
 * refinement's rounds, so each round is two triangular solves. Plain
 * conjugate gradients took 60-400 iterations a solve on a 15k-vertex
 * garment (the scale is the slowest mode): seconds a frame. The fine mesh
 * of a two-level refinement is not factored (its factor was half the
 * scene's part of a frame): its solves are conjugate gradients
 * preconditioned by a two-grid cycle, Gauss-Seidel sweeps on it and the
 * coarse level's factor for the smooth modes, a few iterations each. */
#include <stdlib.h>
#include <string.h>

#include <suitesparse/cholmod.h>

#include "core/par.h"
#include "core/sort.h"
#include "pipeline/map_impl.h"

struct rx_map_lap {
	cholmod_common c;
	int started;
	cholmod_sparse *a; /* lower triangle, diagonal included */
	cholmod_factor *l;
	size_t n;
	double *degree; /* the Laplacian's own diagonal */
	/* the whole matrix by rows, for the iterative solves: off-diagonal
	 * entries (columns ci, values cv) of row i at rp[i]..rp[i+1], and the
	 * diagonal */
	uint32_t *rp, *ci, *mid; /* mid[i]: row i's first column above i */
	double *cv, *diag;
	double *idiag; /* 1 / diag: the sweeps multiply (a divide's latency was
	                * most of a sweep's time: each row waits for the last) */
};

struct half {
	uint32_t i, j;
};

void rx_map_lap_destroy(struct rx_map_lap *lp)
{
	if (!lp)
		return;
	if (lp->started) {
		cholmod_free_factor(&lp->l, &lp->c);
		cholmod_free_sparse(&lp->a, &lp->c);
		cholmod_finish(&lp->c);
	}
	free(lp->degree);
	free(lp->rp);
	free(lp->mid);
	free(lp->ci);
	free(lp->cv);
	free(lp->diag);
	free(lp->idiag);
	free(lp);
}

/* The rows of lp->a (its lower triangle by columns) for the iterative
 * solves. */
static int rows_make(struct rx_map_lap *lp)
{
	const int *cp = lp->a->p, *ri = lp->a->i;
	const double *ax = lp->a->x;
	size_t n = lp->n, nz = (size_t)cp[n];
	uint32_t *fill;

	if (!(lp->rp = rx_alloc_array(n + 1, sizeof(*lp->rp))) ||
	    !(lp->mid = rx_alloc_array(n + 1, sizeof(*lp->mid))) ||
	    !(lp->ci = rx_alloc_array(2 * nz + 1, sizeof(*lp->ci))) ||
	    !(lp->cv = rx_alloc_array(2 * nz + 1, sizeof(*lp->cv))) ||
	    !(lp->diag = rx_alloc_array(n + 1, sizeof(*lp->diag))) ||
	    !(lp->idiag = rx_alloc_array(n + 1, sizeof(*lp->idiag))) ||
	    !(fill = rx_alloc_array(n + 1, sizeof(*fill))))
		return -1;
	for (size_t j = 0; j < n; j++)
		for (int q = cp[j]; q < cp[j + 1]; q++)
			if ((size_t)ri[q] != j) {
				lp->rp[ri[q] + 1]++;
				lp->rp[j + 1]++;
			}
	for (size_t i = 0; i < n; i++)
		lp->rp[i + 1] += lp->rp[i];
	memcpy(fill, lp->rp, n * sizeof(*fill));
	/* by column j, rows ascending: each row's columns come out ascending,
	 * those below the diagonal first */
	for (size_t j = 0; j < n; j++)
		for (int q = cp[j]; q < cp[j + 1]; q++) {
			size_t i = (size_t)ri[q];
			if (i == j) {
				lp->diag[j] = ax[q];
				continue;
			}
			lp->ci[fill[i]] = (uint32_t)j;
			lp->cv[fill[i]++] = ax[q];
			lp->ci[fill[j]] = (uint32_t)i;
			lp->cv[fill[j]++] = ax[q];
		}
	free(fill);
	for (size_t i = 0; i < n; i++)
		lp->idiag[i] = 1 / lp->diag[i];
	for (size_t i = 0; i < n; i++) {
		uint32_t q = lp->rp[i];
		while (q < lp->rp[i + 1] && lp->ci[q] < i)
			q++;
		lp->mid[i] = q;
	}
	return 0;
}

enum rx_status rx_map_lap_create(struct rx_ctx *ctx, size_t nv, const uint32_t *tri,
                                 const unsigned char *keep, size_t nt, const double *w, int factor,
                                 struct rx_map_lap **out)
{
	struct rx_map_lap *lp = NULL;
	struct half *h = NULL;
	size_t nh = 0, k = 0;
	int *cp, *ri;
	double *x;

	*out = NULL;
	if (!(lp = rx_alloc_array(1, sizeof(*lp))) ||
	    !(h = rx_alloc_array(nt * 3 + nv + 1, sizeof(*h))) ||
	    !(lp->degree = rx_alloc_array(nv + 1, sizeof(double))))
		goto nomem;
	lp->n = nv;
	for (size_t t = 0; t < nt; t++) {
		const uint32_t *v = tri + 3 * t;
		if (!keep[t])
			continue;
		for (int e = 0; e < 3; e++) {
			uint32_t a = v[e], b = v[(e + 1) % 3];
			h[nh++] = a > b ? (struct half){a, b} : (struct half){b, a};
			lp->degree[a] += 1;
			lp->degree[b] += 1;
		}
	}
	for (uint32_t i = 0; i < nv; i++)
		h[nh++] = (struct half){i, i};
	/* column-major: by column, then row */
	_Static_assert(sizeof(struct half) == 2 * sizeof(uint32_t), "a half is two indices");
	if (rx_sort_pairs_u32(&h->i, nh, (uint32_t)nv, 1))
		goto nomem;
	cholmod_start(&lp->c);
	lp->started = 1;
	lp->c.print = 0;
	lp->c.supernodal = CHOLMOD_SIMPLICIAL; /* no BLAS threads under the caller's pool */
	lp->c.nmethods = 1;
	lp->c.method[0].ordering = CHOLMOD_AMD;
	lp->c.postorder = 1;
	if (!(lp->a = cholmod_allocate_sparse(nv, nv, nh, 1, 1, -1, CHOLMOD_REAL, &lp->c)))
		goto nomem;
	cp = lp->a->p;
	ri = lp->a->i;
	x = lp->a->x;
	for (size_t col = 0, q = 0; col < nv; col++) {
		cp[col] = (int)k;
		while (q < nh && h[q].j == col) {
			size_t r = q;
			while (r < nh && h[r].j == col && h[r].i == h[q].i)
				r++;
			ri[k] = (int)h[q].i;
			x[k] = h[q].i == col ? lp->degree[col] + w[col] : -(double)(r - q);
			k++;
			q = r;
		}
	}
	cp[nv] = (int)k;
	free(h);
	h = NULL;
	/* the rows only for the iterative solves: a factored level has no use
	 * for them */
	if (!factor) {
		if (rows_make(lp))
			goto nomem;
		*out = lp;
		return RX_OK;
	}
	if (!(lp->l = cholmod_analyze(lp->a, &lp->c)) || lp->c.status < 0)
		goto nomem;
	if (!cholmod_factorize(lp->a, lp->l, &lp->c) || lp->c.status != CHOLMOD_OK) {
		enum rx_status st =
		        rx_error(ctx, RX_ERR_SINGULAR,
		                 "map refine: the Laplacian is not positive definite (status %d)",
		                 lp->c.status);
		rx_map_lap_destroy(lp);
		return st;
	}
	*out = lp;
	return RX_OK;
nomem:
	free(h);
	rx_map_lap_destroy(lp);
	return rx_error(ctx, RX_ERR_NOMEM, "map refine: sparse factor: out of memory");
}

/* One slice of the columns, on a cholmod_common of its own (the caller's
 * threads may solve on one factor at once). */
struct slice {
	struct rx_map_lap *lp;
	const double *b;
	double *x;
	size_t ncol;
	int ok;
};

static void slice_run(void *arg)
{
	struct slice *j = arg;
	cholmod_common c;
	cholmod_dense bd, *xd;

	cholmod_start(&c);
	c.print = 0;
	memset(&bd, 0, sizeof(bd));
	bd.nrow = j->lp->n;
	bd.ncol = j->ncol;
	bd.nzmax = j->lp->n * j->ncol;
	bd.d = j->lp->n;
	bd.x = (void *)j->b;
	bd.xtype = CHOLMOD_REAL;
	bd.dtype = CHOLMOD_DOUBLE;
	if ((xd = cholmod_solve(CHOLMOD_A, j->lp->l, &bd, &c)) != NULL) {
		memcpy(j->x, xd->x, j->lp->n * j->ncol * sizeof(double));
		cholmod_free_dense(&xd, &c);
		j->ok = 1;
	}
	cholmod_finish(&c);
}

/* The columns split over the context's threads: the two triangular solves
 * are most of a refinement round, and a frame's refinement runs alone. */
enum rx_status rx_map_lap_solve(struct rx_ctx *ctx, struct rx_map_lap *lp, const double *b,
                                int nrhs, double *x)
{
	struct slice jobs[RX_PAR_MAX_THREADS];
	size_t nt = nrhs > 0 ? rx_par_threads(ctx, (size_t)nrhs) : 1, done = 0;

	if (!lp->l)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "map refine: a direct solve on a matrix not factored");
	for (size_t k = 0; k < nt; k++) {
		size_t n = ((size_t)nrhs - done) / (nt - k);
		jobs[k] = (struct slice){lp, b + done * lp->n, x + done * lp->n, n, 0};
		done += n;
	}
	rx_par_run(nt, slice_run, jobs, sizeof(jobs[0]));
	for (size_t k = 0; k < nt; k++)
		if (!jobs[k].ok)
			return rx_error(ctx, RX_ERR_NOMEM,
			                "map refine: sparse solve: out of memory");
	return RX_OK;
}

/* The two-grid solves: conjugate gradients on two columns at once (the u
 * and v of one right-hand side: one pass over the matrix for both), each
 * pair on a thread with its own vectors and cholmod_common, so that the
 * result does not depend on the threads. The tolerance is a column's
 * relative residual: retex eval's table came out as with the fine
 * factor's solves to about 0.01 px at 1e-5 and 1e-6 (docs/eval.md);
 * 1e-10 was three times the iterations of 1e-5. */
#define TWOGRID_TOL      1e-5
#define TWOGRID_MAX_ITER 200

struct tg_slice {
	const struct rx_map_lap *f, *c;
	const uint32_t (*pv)[3];
	const float (*pw)[3];
	const double *b; /* column-major, n x npair*2 */
	double *x;
	size_t npair;
	int ok;
};

/* Two columns interleaved: a row's two sums in one register (SSE2, NEON). */
typedef double v2d __attribute__((vector_size(16)));

static inline v2d ld2(const double *p)
{
	v2d v;

	memcpy(&v, p, sizeof(v));
	return v;
}

static inline void st2(double *p, v2d v)
{
	memcpy(p, &v, sizeof(v));
}

/* s + the sums of row i's entries in [q0, q1) times z (two columns). */
static inline v2d row_sum2(const struct rx_map_lap *lp, uint32_t q0, uint32_t q1, const double *z,
                           v2d s)
{
	for (uint32_t q = q0; q < q1; q++)
		s += lp->cv[q] * ld2(z + 2 * (size_t)lp->ci[q]);
	return s;
}

/* y = A x, x and y two columns interleaved */
static void lap_mul2(const struct rx_map_lap *lp, const double *x, double *y)
{
	for (size_t i = 0; i < lp->n; i++)
		st2(y + 2 * i,
		    row_sum2(lp, lp->rp[i], lp->rp[i + 1], x, lp->diag[i] * ld2(x + 2 * i)));
}

static void dot2(const double *a, const double *b, size_t n, double d[2])
{
	double s0 = 0, s1 = 0;

	for (size_t i = 0; i < n; i++) {
		s0 += a[2 * i] * b[2 * i];
		s1 += a[2 * i + 1] * b[2 * i + 1];
	}
	d[0] = s0;
	d[1] = s1;
}

/* z = M^-1 r, symmetric: a Gauss-Seidel sweep forward from 0, the
 * residual's smooth part solved on the coarse level (restricted and
 * prolonged by the coarse triangles' weights), a sweep backward. t: n x 2 scratch; rc the coarse
 * right-hand sides (n_coarse x 2, column-major), ec etc. CHOLMOD's reused workspace. */
static int tg_precond(const struct tg_slice *j, const double *r, double *z, double *t,
                      cholmod_dense *rc, cholmod_dense **ec, cholmod_dense **y, cholmod_dense **e,
                      cholmod_common *cc)
{
	const struct rx_map_lap *lp = j->f;
	const size_t n = lp->n, nc = j->c->n;
	double *rcx = rc->x, *ecx;

	/* Gauss-Seidel forward from z = 0: only the columns below the diagonal
	 * count, and the residual r - A z left is -U z */
	for (size_t i = 0; i < n; i++)
		st2(z + 2 * i,
		    (ld2(r + 2 * i) - row_sum2(lp, lp->rp[i], lp->mid[i], z, (v2d){0, 0})) *
		            lp->idiag[i]);
	for (size_t i = 0; i < n; i++)
		st2(t + 2 * i, -row_sum2(lp, lp->mid[i], lp->rp[i + 1], z, (v2d){0, 0}));
	memset(rcx, 0, 2 * nc * sizeof(*rcx));
	for (size_t i = 0; i < n; i++)
		for (int k = 0; k < 3; k++) {
			const double w = j->pw[i][k];
			rcx[j->pv[i][k]] += w * t[2 * i];
			rcx[nc + j->pv[i][k]] += w * t[2 * i + 1];
		}
	if (!cholmod_solve2(CHOLMOD_A, j->c->l, rc, NULL, ec, NULL, y, e, cc))
		return -1;
	ecx = (*ec)->x;
	for (size_t i = 0; i < n; i++)
		for (int k = 0; k < 3; k++) {
			const double w = j->pw[i][k];
			z[2 * i] += w * ecx[j->pv[i][k]];
			z[2 * i + 1] += w * ecx[nc + j->pv[i][k]];
		}
	/* and backward, from there */
	for (size_t k = n; k-- > 0;)
		st2(z + 2 * k,
		    (ld2(r + 2 * k) - row_sum2(lp, lp->rp[k], lp->rp[k + 1], z, (v2d){0, 0})) *
		            lp->idiag[k]);
	return 0;
}

/* One pair of columns: b, x interleaved in v[0..4n); 0 when converged. */
static int tg_pair(struct tg_slice *j, double *v, cholmod_dense *rc, cholmod_dense **ec,
                   cholmod_dense **y, cholmod_dense **e, cholmod_common *cc)
{
	const size_t n = j->f->n;
	double *b = v, *x = v + 2 * n, *r = v + 4 * n, *z = v + 6 * n, *p = v + 8 * n,
	       *q = v + 10 * n, *t = v + 12 * n;
	double bb[2], rz[2], rr[2];
	int live[2];

	dot2(b, b, n, bb);
	lap_mul2(j->f, x, q);
	for (size_t i = 0; i < 2 * n; i++)
		r[i] = b[i] - q[i];
	dot2(r, r, n, rr);
	for (int c = 0; c < 2; c++)
		live[c] = rr[c] > TWOGRID_TOL * TWOGRID_TOL * bb[c];
	if (!live[0] && !live[1])
		return 0;
	if (tg_precond(j, r, z, t, rc, ec, y, e, cc))
		return -1;
	memcpy(p, z, 2 * n * sizeof(*p));
	dot2(r, z, n, rz);
	for (int it = 0; live[0] || live[1]; it++) {
		double pq[2], a[2], rz1[2], be[2];
		if (it == TWOGRID_MAX_ITER)
			return -1; /* not converging: not a matrix of the refinement's */
		lap_mul2(j->f, p, q);
		dot2(p, q, n, pq);
		for (int c = 0; c < 2; c++) {
			if (live[c] && !(pq[c] > 0))
				return -1;
			a[c] = live[c] ? rz[c] / pq[c] : 0; /* a converged column stays */
		}
		for (size_t i = 0; i < n; i++)
			for (int c = 0; c < 2; c++) {
				x[2 * i + c] += a[c] * p[2 * i + c];
				r[2 * i + c] -= a[c] * q[2 * i + c];
			}
		dot2(r, r, n, rr);
		for (int c = 0; c < 2; c++)
			live[c] = live[c] && rr[c] > TWOGRID_TOL * TWOGRID_TOL * bb[c];
		if (!live[0] && !live[1])
			break;
		if (tg_precond(j, r, z, t, rc, ec, y, e, cc))
			return -1;
		dot2(r, z, n, rz1);
		for (int c = 0; c < 2; c++) {
			be[c] = live[c] ? rz1[c] / rz[c] : 0;
			rz[c] = rz1[c];
		}
		for (size_t i = 0; i < n; i++)
			for (int c = 0; c < 2; c++)
				p[2 * i + c] = z[2 * i + c] + be[c] * p[2 * i + c];
	}
	return 0;
}

static void tg_run(void *arg)
{
	struct tg_slice *j = arg;
	const size_t n = j->f->n;
	cholmod_common cc;
	cholmod_dense *rc, *ec = NULL, *y = NULL, *e = NULL;
	double *v = rx_malloc_array(14 * n + 1, sizeof(double));

	cholmod_start(&cc);
	cc.print = 0;
	rc = cholmod_zeros(j->c->n, 2, CHOLMOD_REAL, &cc);
	j->ok = v && rc;
	for (size_t k = 0; j->ok && k < j->npair; k++) {
		const double *b = j->b + 2 * k * n;
		double *x = j->x + 2 * k * n;
		for (size_t i = 0; i < n; i++) {
			v[2 * i] = b[i];
			v[2 * i + 1] = b[n + i];
			v[2 * n + 2 * i] = x[i];
			v[2 * n + 2 * i + 1] = x[n + i];
		}
		if (tg_pair(j, v, rc, &ec, &y, &e, &cc)) {
			j->ok = 0;
			break;
		}
		for (size_t i = 0; i < n; i++) {
			x[i] = v[2 * n + 2 * i];
			x[n + i] = v[2 * n + 2 * i + 1];
		}
	}
	cholmod_free_dense(&rc, &cc);
	cholmod_free_dense(&ec, &cc);
	cholmod_free_dense(&y, &cc);
	cholmod_free_dense(&e, &cc);
	cholmod_finish(&cc);
	free(v);
}

enum rx_status rx_map_lap_solve_2grid(struct rx_ctx *ctx, const struct rx_map_lap *fine,
                                      const struct rx_map_lap *coarse, const uint32_t (*pv)[3],
                                      const float (*pw)[3], const double *b, int nrhs, double *x)
{
	struct tg_slice jobs[RX_PAR_MAX_THREADS];
	size_t np = nrhs > 0 ? (size_t)nrhs / 2 : 0, nt = rx_par_threads(ctx, np ? np : 1),
	       done = 0;

	if (!coarse->l || !fine->rp || nrhs % 2)
		return rx_error(
		        ctx, RX_ERR_INVALID_ARG,
		        "map refine: two-grid solve without a coarse factor, the fine rows or "
		        "of %d columns",
		        nrhs);
	for (size_t k = 0; k < nt; k++) {
		size_t n = (np - done) / (nt - k);
		jobs[k] = (struct tg_slice){
		        fine, coarse, pv, pw, b + 2 * done * fine->n, x + 2 * done * fine->n, n, 0};
		done += n;
	}
	rx_par_run(nt, tg_run, jobs, sizeof(jobs[0]));
	for (size_t k = 0; k < nt; k++) {
		if (!jobs[k].ok)
			return rx_error(
			        ctx, RX_ERR_SINGULAR,
			        "map refine: two-grid solve did not converge (or out of memory)");
	}
	return RX_OK;
}
