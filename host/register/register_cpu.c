/* The CPU reference of the registration's Gaussian sums
 * (register_impl.h): plain double loops in index order, which the OpenCL
 * kernel (kernels/gmm.cl) mirrors term for term. */
#include <math.h>
#include <stdlib.h>

#include "register/register_impl.h"

/* Σ_j G(a, b_j) and Σ_j (a − b_j) G(a, b_j) for one point a. */
static void one_point(double ax, double ay, const double *b, size_t n, double inv_s2, double *s,
                      double *gx, double *gy)
{
	double sum = 0, sx = 0, sy = 0;

	for (size_t j = 0; j < n; j++) {
		double dx = ax - b[2 * j], dy = ay - b[2 * j + 1];
		double g = exp(-(dx * dx + dy * dy) * inv_s2);
		sum += g;
		sx += dx * g;
		sy += dy * g;
	}
	*s = sum;
	*gx = sx;
	*gy = sy;
}

void rx_register_cpu_sums(const double *t, size_t m, const double *y, size_t n, double sigma,
                          double *out)
{
	const double inv_s2 = 1.0 / (sigma * sigma);

	for (size_t i = 0; i < m; i++) {
		double *o = out + i * RX_GSUM_N;
		one_point(t[2 * i], t[2 * i + 1], t, m, inv_s2, &o[RX_GSUM_SELF],
		          &o[RX_GSUM_SELF_X], &o[RX_GSUM_SELF_Y]);
		one_point(t[2 * i], t[2 * i + 1], y, n, inv_s2, &o[RX_GSUM_CROSS],
		          &o[RX_GSUM_CROSS_X], &o[RX_GSUM_CROSS_Y]);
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

const struct rx_register_ops rx_register_cpu_ops = {"cpu", cpu_init, cpu_set_target, cpu_sums,
                                                    cpu_fini};
