/* The refinement's linear solves (map_refine.c): the graph Laplacian of a
 * triangle mesh plus per-vertex data weights on its diagonal, factored by
 * CHOLMOD (SuiteSparse), once: the weights do not change between the
 * refinement's rounds, so each round is two triangular solves. Conjugate
 * gradients took 60-400 iterations a solve on a 15k-vertex garment (the
 * scale is the slowest mode): seconds a frame. */
#include <stdlib.h>
#include <string.h>

#include <suitesparse/cholmod.h>

#include "core/par.h"
#include "pipeline/map_impl.h"

struct rx_map_lap {
	cholmod_common c;
	int started;
	cholmod_sparse *a; /* lower triangle, diagonal included */
	cholmod_factor *l;
	size_t n;
	double *degree; /* the Laplacian's own diagonal */
};

struct half {
	uint32_t i, j;
};

static int half_cmp(const void *a, const void *b)
{
	const struct half *x = a, *y = b;

	if (x->j != y->j) /* column-major: by column, then row */
		return x->j < y->j ? -1 : 1;
	return x->i < y->i ? -1 : x->i > y->i;
}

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
	free(lp);
}

enum rx_status rx_map_lap_create(struct rx_ctx *ctx, size_t nv, const uint32_t *tri,
                                 const unsigned char *keep, size_t nt, const double *w,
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
	qsort(h, nh, sizeof(*h), half_cmp);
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
	if (!(lp->l = cholmod_analyze(lp->a, &lp->c)) || lp->c.status < 0)
		goto nomem;
	free(h);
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
