/* The CPU reference of the registration's Gaussian sums
 * (register_impl.h): double loops in index order, which the OpenCL kernel
 * (kernels/gmm.cl) mirrors term for term, split over the CPUs by point. */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>

#include "register/register_impl.h"

/* Pairs with |a − b|²/σ² beyond this contribute exp(−40) ≈ 4e-18 of a
 * self term (≥ 1): skipped, which changes no sum by more than its last bits
 * but saves half the exps at small sigma. kernels/gmm.cl skips the same. */
#define RX_GMM_CUTOFF 40.0

/* Σ_j G(a, b_j) and Σ_j (a − b_j) G(a, b_j) for one point a. */
static void one_point(double ax, double ay, const double *b, size_t n, double inv_s2, double *s,
                      double *gx, double *gy)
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
	*s = sum;
	*gx = sx;
	*gy = sy;
}

struct sums_job {
	const double *t, *y;
	size_t m, n, lo, hi; /* moving points lo..hi-1 */
	double inv_s2;
	double *out;
};

static void *sums_range(void *arg)
{
	const struct sums_job *j = arg;

	for (size_t i = j->lo; i < j->hi; i++) {
		double *o = j->out + i * RX_GSUM_N;
		one_point(j->t[2 * i], j->t[2 * i + 1], j->t, j->m, j->inv_s2, &o[RX_GSUM_SELF],
		          &o[RX_GSUM_SELF_X], &o[RX_GSUM_SELF_Y]);
		one_point(j->t[2 * i], j->t[2 * i + 1], j->y, j->n, j->inv_s2, &o[RX_GSUM_CROSS],
		          &o[RX_GSUM_CROSS_X], &o[RX_GSUM_CROSS_Y]);
	}
	return NULL;
}

/* Each point's sums are one thread's, in index order: the result does not
 * depend on the thread count. Threads are started per call (tens of µs
 * against milliseconds of exps) and only for enough work. */
void rx_register_cpu_sums(const double *t, size_t m, const double *y, size_t n, double sigma,
                          double *out)
{
	struct sums_job jobs[RX_REGISTER_MAX_THREADS];
	pthread_t tid[RX_REGISTER_MAX_THREADS];
	int started[RX_REGISTER_MAX_THREADS] = {0};
	long cpus = sysconf(_SC_NPROCESSORS_ONLN);
	size_t nt = cpus > 1 ? (size_t)cpus : 1;

	if (nt > RX_REGISTER_MAX_THREADS)
		nt = RX_REGISTER_MAX_THREADS;
	if (m * (m + n) < 20000 || nt > m)
		nt = 1;
	for (size_t k = 0; k < nt; k++) {
		jobs[k] = (struct sums_job){
		        t, y, m, n, m * k / nt, m * (k + 1) / nt, 1.0 / (sigma * sigma), out};
		/* A thread that cannot start leaves its share to this one. */
		if (k > 0)
			started[k] = pthread_create(&tid[k], NULL, sums_range, &jobs[k]) == 0;
	}
	sums_range(&jobs[0]);
	for (size_t k = 1; k < nt; k++) {
		if (started[k])
			pthread_join(tid[k], NULL);
		else
			sums_range(&jobs[k]);
	}
}

struct reg_cpu {
	const double *y; /* r->target, borrowed */
	size_t n;
};

static enum rx_status cpu_init(struct rx_register *r)
{
	r->priv = calloc(1, sizeof(struct reg_cpu));
	if (!r->priv)
		return rx_error(r->ctx, RX_ERR_NOMEM, "register cpu: out of memory");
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
	(void)r, (void)k, (void)m; /* rx_register_kmul reads r->kmat */
	return RX_OK;
}

static enum rx_status cpu_kmul(struct rx_register *r, const double *vx, const double *vy,
                               double *ox, double *oy)
{
	rx_register_kmul(r, vx, vy, ox, oy);
	return RX_OK;
}

static enum rx_status cpu_sums(struct rx_register *r, const double *t, size_t m, double sigma,
                               double *out)
{
	struct reg_cpu *p = r->priv;

	rx_register_cpu_sums(t, m, p->y, p->n, sigma, out);
	return RX_OK;
}

static void cpu_fini(struct rx_register *r)
{
	free(r->priv);
	r->priv = NULL;
}

const struct rx_register_ops rx_register_cpu_ops = {
        "cpu", cpu_init, cpu_set_target, cpu_set_kernel, cpu_kmul, cpu_sums, cpu_fini};
