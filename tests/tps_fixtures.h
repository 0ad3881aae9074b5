/* Scenes with known answers for the TPS tests: a cylinder patch whose
 * geodesics are known in closed form, unrolled isometrically onto a flat
 * garment image (the paper's Figure 3 situation). */
#ifndef RX_TESTS_TPS_FIXTURES_H
#define RX_TESTS_TPS_FIXTURES_H

#include <math.h>
#include <stdlib.h>

/* Points on the cylinder x = r cos θ, y = r sin θ, z; the garment pixel of
 * (θ, z) is (u0 + s·rθ, v0 + s·z): arc length is kept, so the map is an
 * isometry and the geodesic distance is sqrt((rΔθ)² + Δz²) (|Δθ| < π). */
struct cyl {
	double r, theta_max, height, px_per_m, u0, v0;
	int n, n_x;             /* contour points, interior vertices */
	double *c_r, *c_f;      /* n×3, n×2 */
	double *x, *truth;      /* n_x×3, n_x×2 */
	double *th_c, *z_c;     /* (θ, z) of the contour */
	double *th_x, *z_x;     /* (θ, z) of the vertices */
	float *geo_nn, *geo_xn; /* n×n, n_x×n */
};

static inline void cyl_point(const struct cyl *c, double th, double z, double *p, double *uv)
{
	p[0] = c->r * cos(th);
	p[1] = c->r * sin(th);
	p[2] = z;
	uv[0] = c->u0 + c->px_per_m * c->r * th;
	uv[1] = c->v0 + c->px_per_m * z;
}

static inline float cyl_geo(const struct cyl *c, double th1, double z1, double th2, double z2)
{
	double a = c->r * (th1 - th2), b = z1 - z2;
	return (float)sqrt(a * a + b * b);
}

/* The contour: n points evenly along the rectangle's border in (rθ, z); the
 * vertices: an nx_u × nx_v grid strictly inside it. Returns 0 on success. */
static inline int cyl_make(struct cyl *c, int n, int nx_u, int nx_v)
{
	const double w = 2 * c->r * c->theta_max, h = c->height, per = 2 * (w + h);

	c->n = n;
	c->n_x = nx_u * nx_v;
	c->c_r = calloc((size_t)n * 3, sizeof(double));
	c->c_f = calloc((size_t)n * 2, sizeof(double));
	c->th_c = calloc((size_t)n, sizeof(double));
	c->z_c = calloc((size_t)n, sizeof(double));
	c->x = calloc((size_t)c->n_x * 3, sizeof(double));
	c->truth = calloc((size_t)c->n_x * 2, sizeof(double));
	c->th_x = calloc((size_t)c->n_x, sizeof(double));
	c->z_x = calloc((size_t)c->n_x, sizeof(double));
	c->geo_nn = calloc((size_t)n * n, sizeof(float));
	c->geo_xn = calloc((size_t)c->n_x * n, sizeof(float));
	if (!c->c_r || !c->c_f || !c->th_c || !c->z_c || !c->x || !c->truth || !c->th_x ||
	    !c->z_x || !c->geo_nn || !c->geo_xn)
		return 1;
	for (int i = 0; i < n; i++) {
		double s = per * (i + 0.5) / n, a, z;
		if (s < w) {
			a = s, z = 0;
		} else if (s < w + h) {
			a = w, z = s - w;
		} else if (s < 2 * w + h) {
			a = 2 * w + h - s, z = h;
		} else {
			a = 0, z = per - s;
		}
		c->th_c[i] = a / c->r - c->theta_max;
		c->z_c[i] = z;
		cyl_point(c, c->th_c[i], z, c->c_r + 3 * i, c->c_f + 2 * i);
	}
	for (int b = 0; b < nx_v; b++)
		for (int a = 0; a < nx_u; a++) {
			int i = b * nx_u + a;
			c->th_x[i] = -c->theta_max + 2 * c->theta_max * (a + 0.5) / nx_u;
			c->z_x[i] = h * (b + 0.5) / nx_v;
			cyl_point(c, c->th_x[i], c->z_x[i], c->x + 3 * i, c->truth + 2 * i);
		}
	for (int i = 0; i < n; i++)
		for (int j = 0; j < n; j++)
			c->geo_nn[i * n + j] =
			        cyl_geo(c, c->th_c[i], c->z_c[i], c->th_c[j], c->z_c[j]);
	for (int i = 0; i < c->n_x; i++)
		for (int j = 0; j < n; j++)
			c->geo_xn[(size_t)i * n + j] =
			        cyl_geo(c, c->th_x[i], c->z_x[i], c->th_c[j], c->z_c[j]);
	return 0;
}

static inline void cyl_free(struct cyl *c)
{
	free(c->c_r);
	free(c->c_f);
	free(c->th_c);
	free(c->z_c);
	free(c->x);
	free(c->truth);
	free(c->th_x);
	free(c->z_x);
	free(c->geo_nn);
	free(c->geo_xn);
}

/* Mean and max distance (pixels) between uv and the truth. */
static inline void uv_error(size_t n, const double *uv, const double *truth, double *mean,
                            double *max)
{
	double s = 0, m = 0;

	for (size_t i = 0; i < n; i++) {
		double e = hypot(uv[2 * i] - truth[2 * i], uv[2 * i + 1] - truth[2 * i + 1]);
		s += e;
		if (!(e <= m))
			m = isnan(e) ? INFINITY : e;
	}
	*mean = n ? s / n : 0;
	*max = m;
}

#endif
