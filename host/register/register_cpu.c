/* The CPU Gaussian sums of the registration (register_impl.h) and its K
 * products, in double, on a persistent pool of the online CPUs. Two paths,
 * by the context's SIMD level (core/simd.h): at "scalar" the reference,
 * plain loops in index order with libm's exp (what kernels/gmm.cl mirrors
 * term for term); at every vector level the same algorithm, written once
 * (register_gmm_kern.h): the self term once per pair, whole blocks of 8
 * points skipped when beyond the cut-off, exp by a table. The vector paths
 * sum in another (fixed) order and round exp within ~2 ulp, so they differ
 * from the reference by ~1e-15 relative (tests/205 checks 1e-9 against an
 * exact sum, every level); each gives the same bits whatever the pool. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "register/register_impl.h"

void rx_gmm_point_scalar(double ax, double ay, const double *b, size_t n, double inv_s2,
                         double out[3])
{
	double sum = 0, sx = 0, sy = 0;

	for (size_t j = 0; j < n; j++) {
		double dx = ax - b[2 * j], dy = ay - b[2 * j + 1];
		double e = (dx * dx + dy * dy) * inv_s2, g;
		if (e > RX_GMM_CUTOFF)
			continue;
		g = exp(-e);
		sum += g;
		sx += dx * g;
		sy += dy * g;
	}
	out[0] = sum;
	out[1] = sx;
	out[2] = sy;
}

/* Tasks per call: more than threads, so a late worker costs little; the
 * split never changes a result. */
#define RX_GMM_TASKS 16

/* The reference: each point's sums in index order, tasks are ranges of
 * points. */
struct rows_job {
	const double *t, *y;
	size_t m, n;
	double inv_s2;
	double *out;
};

static void rows_task(void *arg, size_t task)
{
	const struct rows_job *j = arg;
	const size_t lo = j->m * task / RX_GMM_TASKS, hi = j->m * (task + 1) / RX_GMM_TASKS;

	for (size_t i = lo; i < hi; i++) {
		double *o = j->out + i * RX_GSUM_N;
		rx_gmm_point_scalar(j->t[2 * i], j->t[2 * i + 1], j->t, j->m, j->inv_s2,
		                    &o[RX_GSUM_SELF]);
		rx_gmm_point_scalar(j->t[2 * i], j->t[2 * i + 1], j->y, j->n, j->inv_s2,
		                    &o[RX_GSUM_CROSS]);
	}
}

/*
 * The vector path. The self term once per pair (kernels' self):
 * column sums go to the buffer of the row's slab, one of RX_GMM_TASKS slabs
 * of about equal work whoever runs them; the buffers are added in slab
 * order at the end, so the result does not depend on the threads.
 */
struct sym_job {
	const struct rx_gmm_kernels *k;
	struct rx_gmm_set t, y;
	size_t m;
	const size_t *slab_lo; /* RX_GMM_TASKS + 1 block boundaries */
	double inv_s2;
	const double *tbl;
	double *col; /* RX_GMM_TASKS × t.nb × 24 */
	double *out;
};

static void sym_task(void *arg, size_t s)
{
	const struct sym_job *j = arg;
	double *col = j->col + s * j->t.nb * 24;

	memset(col, 0, j->t.nb * 24 * sizeof(double));
	for (size_t bi = j->slab_lo[s]; bi < j->slab_lo[s + 1]; bi++)
		for (size_t i = 8 * bi; i < 8 * bi + 8 && i < j->m; i++) {
			double *o = j->out + i * RX_GSUM_N;
			j->k->self(j->t.x[i], j->t.y[i], &j->t, bi, j->inv_s2, j->tbl, col,
			           &o[RX_GSUM_SELF]);
			j->k->cross(j->t.x[i], j->t.y[i], &j->y, j->inv_s2, j->tbl,
			            &o[RX_GSUM_CROSS]);
		}
}

/* Splits n interleaved points into x and y arrays of nb blocks (zeros
 * beyond n) and their block boxes (rx_gmm_set); buf holds 24 nb + 32
 * doubles. */
struct rx_gmm_set rx_gmm_split_set(const double *p, size_t n, double *buf)
{
	const size_t nb = (n + 7) / 8, nbp = (nb + 7) / 8 * 8;
	double *x = buf, *y = x + 8 * nb, *bx0 = y + 8 * nb, *bx1 = bx0 + nbp, *by0 = bx1 + nbp,
	       *by1 = by0 + nbp;

	memset(x, 0, 16 * nb * sizeof(double));
	for (size_t i = 0; i < n; i++) {
		x[i] = p[2 * i];
		y[i] = p[2 * i + 1];
	}
	/* Contour points come in contour order, so a block is a short arc and
	 * at small sigma most blocks are beyond the cut-off of a given point. */
	for (size_t b = 0; b < nbp; b++) {
		bx0[b] = by0[b] = INFINITY;
		bx1[b] = by1[b] = -INFINITY;
		for (size_t k = 8 * b; k < 8 * b + 8 && k < n; k++) {
			bx0[b] = fmin(bx0[b], x[k]);
			bx1[b] = fmax(bx1[b], x[k]);
			by0[b] = fmin(by0[b], y[k]);
			by1[b] = fmax(by1[b], y[k]);
		}
	}
	return (struct rx_gmm_set){x, y, bx0, bx1, by0, by1, nb, 0xffu >> (8 * nb - n)};
}

/* 0 when done, −1 when out of memory (the caller then takes another path,
 * the same sums to rounding). */
static int sums_sym(const struct rx_gmm_kernels *k, struct rx_register_pool *pool, const double *t,
                    size_t m, const double *y, size_t n, double inv_s2, double *out)
{
	double tbl[RX_GMM_TABLE]; /* 2^(i/16), for the exp of the kernels */
	const size_t nb = (m + 7) / 8, nyb = (n + 7) / 8;
	size_t slab_lo[RX_GMM_TASKS + 1], total = 0, acc = 0, s = 1;
	double *buf =
	        rx_malloc_array(24 * nb + 24 * nyb + 64 + RX_GMM_TASKS * nb * 24, sizeof(double));
	struct sym_job job;

	if (!buf)
		return -1;
	rx_gmm_table(tbl);
	job.t = rx_gmm_split_set(t, m, buf);
	job.y = rx_gmm_split_set(y, n, buf + 24 * nb + 32);
	job.col = buf + 24 * nb + 24 * nyb + 64;
	/* Slabs of equal work: block I has 8 rows of n cross pairs and
	 * 8 (nb − I) self pairs. */
	for (size_t b = 0; b < nb; b++)
		total += n + 8 * (nb - b);
	slab_lo[0] = 0;
	for (size_t b = 0; b < nb && s < RX_GMM_TASKS; b++) {
		acc += n + 8 * (nb - b);
		while (s < RX_GMM_TASKS && acc * RX_GMM_TASKS >= total * s)
			slab_lo[s++] = b + 1;
	}
	while (s <= RX_GMM_TASKS)
		slab_lo[s++] = nb;
	job.k = k;
	job.m = m;
	job.slab_lo = slab_lo;
	job.inv_s2 = inv_s2;
	job.tbl = tbl;
	job.out = out;
	rx_register_pool_run(pool, sym_task, &job, RX_GMM_TASKS);
	for (size_t i = 0; i < m; i++) {
		double *o = out + i * RX_GSUM_N;
		for (size_t sl = 0; sl < RX_GMM_TASKS; sl++) {
			const double *c = job.col + (sl * nb + i / 8) * 24 + i % 8;
			o[RX_GSUM_SELF] += c[0];
			o[RX_GSUM_SELF_X] += c[8];
			o[RX_GSUM_SELF_Y] += c[16];
		}
	}
	free(buf);
	return 0;
}

void rx_register_cpu_sums(enum rx_simd simd, struct rx_register_pool *pool, const double *t,
                          size_t m, const double *y, size_t n, double sigma, double *out)
{
	const double inv_s2 = 1.0 / (sigma * sigma);
	const struct rx_gmm_kernels *k = rx_gmm_kernels(simd);
	struct rows_job job;

	if (k && sums_sym(k, pool, t, m, y, n, inv_s2, out) == 0)
		return;
	job = (struct rows_job){t, y, m, n, inv_s2, out};
	rx_register_pool_run(pool, rows_task, &job, RX_GMM_TASKS);
}

struct reg_cpu {
	const double *y; /* r->target, borrowed */
	size_t n;
	struct rx_register_pool *pool; /* NULL: one CPU, or no thread could start */
};

static enum rx_status cpu_init(struct rx_register *r)
{
	struct reg_cpu *p = rx_alloc_array(1, sizeof(struct reg_cpu));
	long cpus = rx_ctx_threads(r->ctx);
	const char *cap = getenv("RETEX_REGISTER_THREADS"); /* for measurements */

	if (cap && atol(cap) >= 1 && atol(cap) < cpus)
		cpus = atol(cap);
	r->priv = p;
	if (!p)
		return rx_error(r->ctx, RX_ERR_NOMEM, "register cpu: out of memory");
	p->pool = rx_register_pool_create(cpus > 1 ? (size_t)cpus : 1);
	return RX_OK;
}

static enum rx_status cpu_set_target(struct rx_register *r, const double *y, size_t n)
{
	struct reg_cpu *p = r->priv;

	p->y = y;
	p->n = n;
	return RX_OK;
}

static enum rx_status cpu_set_kernel(struct rx_register *r, const double *k, size_t m)
{
	(void)r, (void)k, (void)m; /* rx_register_kmul_rows reads r->kmat */
	return RX_OK;
}

struct kmul_job {
	const struct rx_register *r;
	const double *vx, *vy;
	double *ox, *oy;
};

static void kmul_task(void *arg, size_t task)
{
	const struct kmul_job *j = arg;
	const size_t m = j->r->m;

	rx_register_kmul_rows(j->r, m * task / RX_GMM_TASKS, m * (task + 1) / RX_GMM_TASKS, j->vx,
	                      j->vy, j->ox, j->oy);
}

static enum rx_status cpu_kmul(struct rx_register *r, const double *vx, const double *vy,
                               double *ox, double *oy)
{
	struct reg_cpu *p = r->priv;
	struct kmul_job job = {r, vx, vy, ox, oy};

	/* Small products are not worth waking a worker for. */
	rx_register_pool_run(r->m >= 128 ? p->pool : NULL, kmul_task, &job, RX_GMM_TASKS);
	return RX_OK;
}

static enum rx_status cpu_sums(struct rx_register *r, const double *t, size_t m, double sigma,
                               double *out)
{
	struct reg_cpu *p = r->priv;

	rx_register_cpu_sums(rx_ctx_simd(r->ctx), m * (m + p->n) >= 20000 ? p->pool : NULL, t, m,
	                     p->y, p->n, sigma, out);
	return RX_OK;
}

static void cpu_fini(struct rx_register *r)
{
	struct reg_cpu *p = r->priv;

	if (p)
		rx_register_pool_destroy(p->pool);
	free(p);
	r->priv = NULL;
}

struct rx_register_pool *rx_register_cpu_pool(const struct rx_register *r)
{
	const struct reg_cpu *p = r->ops == &rx_register_cpu_ops ? r->priv : NULL;

	return p ? p->pool : NULL;
}

const struct rx_register_ops rx_register_cpu_ops = {
        "cpu", cpu_init, cpu_set_target, cpu_set_kernel, cpu_kmul, cpu_sums, cpu_fini};
