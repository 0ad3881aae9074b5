/* The depth mesh: smoothing inside the mask, back-projection, two triangles
 * per valid 2×2 block, unreferenced vertices dropped. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mesh/mesh.h"

void rx_mesh_params_default(struct rx_mesh_params *p)
{
	p->sigma_px = 1.5f;
	p->max_rel_spread = 0.03;
}

double rx_mesh_triangle_quality(const float *a, const float *b, const float *c)
{
	double u[3], v[3], w[3], n[3], s;

	for (int k = 0; k < 3; k++) {
		u[k] = (double)b[k] - a[k];
		v[k] = (double)c[k] - a[k];
		w[k] = (double)c[k] - b[k];
	}
	n[0] = u[1] * v[2] - u[2] * v[1];
	n[1] = u[2] * v[0] - u[0] * v[2];
	n[2] = u[0] * v[1] - u[1] * v[0];
	s = u[0] * u[0] + u[1] * u[1] + u[2] * u[2] + v[0] * v[0] + v[1] * v[1] + v[2] * v[2] +
	    w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
	return s > 0 ? 2.0 * sqrt(3.0) * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) / s : 0.0;
}

static double min2(double a, double b)
{
	return a < b ? a : b;
}

static enum rx_status check_inputs(struct rx_ctx *ctx, const struct rx_scene *s,
                                   const struct rx_image *mask, const struct rx_mesh_params *p)
{
	if (!s || !s->depth.data || !mask || !mask->data || !p)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "mesh: no depth, mask or parameters");
	if (s->depth.type != RX_PIX_U16 || s->depth.channels != 1)
		return rx_error(ctx, RX_ERR_UNSUPPORTED, "mesh: depth must be U16 × 1");
	if (mask->type != RX_PIX_U8 || mask->channels != 1 || mask->width != s->depth.width ||
	    mask->height != s->depth.height)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "mesh: mask must be U8 × 1 of the depth's size %dx%d",
		                s->depth.width, s->depth.height);
	if (!(s->intrinsics.fx > 0) || !(s->intrinsics.fy > 0) || !(s->depth_unit_m > 0))
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "mesh: focal lengths and depth unit must be > 0");
	if (!(p->max_rel_spread > 0) || !(p->sigma_px >= 0))
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "mesh: spread threshold must be > 0 and sigma >= 0");
	return RX_OK;
}

/* Local-linear masked smoothing. The masked Gaussian is a weighted mean of
 * the valid neighbours; where they lie on one side of the pixel (the mask's
 * edge, a hole) and the surface slopes, that mean is biased toward the
 * inside: at a garment's sides, which turn away from the camera, the depth
 * came out up to 9 mm too near and the surface a few percent short
 * (docs/tps.md). So a plane is fitted instead, z(q) ≈ z̄ + g·(q − q̄) by
 * weighted least squares over the same neighbourhood, and evaluated at the
 * pixel: z(p) = z̄ − g·(q̄ − p). With valid neighbours all round, q̄ = p and
 * this is the plain mean; on a plane it is exact at any edge. The moments
 * come from the same smoother (any backend), coordinates taken about the
 * image centre and depths about their mean against cancellation.
 * Moments: 0 z, 1 x, 2 y, 3 xx, 4 xy, 5 yy, 6 xz, 7 yz. */
#define N_MOM 8
static enum rx_status smooth_linear(struct rx_ctx *ctx, struct rx_smooth *smoother,
                                    const struct rx_scene *s, const struct rx_image *mask,
                                    float sigma, double *zs)
{
	const int w = s->depth.width, h = s->depth.height;
	const uint16_t *d = s->depth.data;
	const uint8_t *m = mask->data;
	struct rx_image valid = {0}, src = {0}, mom[N_MOM] = {{0}};
	int x0 = w, x1 = -1, y0 = h, y1 = -1, cw, ch;
	double z0 = 0;
	size_t nv = 0;
	enum rx_status st = RX_OK;

	/* Only the valid pixels' box is smoothed: outside it every sample is
	 * invalid and has no weight, so the moments inside are the same (the
	 * garment is ~7 % of a Kinect frame; 8 passes over the frame were most
	 * of the mesh stage's time). */
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++) {
			size_t i = (size_t)y * (size_t)w + (size_t)x;
			if (!(m[i] && d[i]))
				continue;
			z0 += d[i];
			nv++;
			x0 = x < x0 ? x : x0;
			x1 = x > x1 ? x : x1;
			y0 = y < y0 ? y : y0;
			y1 = y > y1 ? y : y1;
		}
	if (!nv)
		return RX_OK; /* zs stays 0: nothing valid */
	z0 /= (double)nv;
	cw = x1 - x0 + 1;
	ch = y1 - y0 + 1;
	if ((st = rx_image_alloc(ctx, &valid, cw, ch, 1, RX_PIX_U8)) != RX_OK ||
	    (st = rx_image_alloc(ctx, &src, cw, ch, 1, RX_PIX_F32)) != RX_OK)
		goto done;
	for (int y = 0; y < ch; y++)
		for (int x = 0; x < cw; x++) {
			size_t i = (size_t)(y + y0) * (size_t)w + (size_t)(x + x0);
			((uint8_t *)valid.data)[(size_t)y * (size_t)cw + (size_t)x] = m[i] && d[i];
		}
	for (int k = 0; k < N_MOM; k++) {
		float *f = src.data;
		for (int y = 0; y < ch; y++)
			for (int x = 0; x < cw; x++) {
				double X = (double)(x + x0) - 0.5 * w,
				       Y = (double)(y + y0) - 0.5 * h,
				       z = (double)d[(size_t)(y + y0) * (size_t)w +
				                     (size_t)(x + x0)] -
				           z0;
				const double v[N_MOM] = {z,     X,     Y,     X * X,
				                         X * Y, Y * Y, X * z, Y * z};
				f[(size_t)y * (size_t)cw + (size_t)x] = (float)v[k];
			}
		if ((st = rx_smooth_masked(smoother, &src, &valid, sigma, &mom[k])) != RX_OK)
			goto done;
	}
	for (int y = 0; y < ch; y++)
		for (int x = 0; x < cw; x++) {
			const size_t c = (size_t)y * (size_t)cw + (size_t)x,
			             i = (size_t)(y + y0) * (size_t)w + (size_t)(x + x0);
			double e[N_MOM], mx, my, cxx, cxy, cyy, det;
			if (!((const uint8_t *)valid.data)[c])
				continue;
			for (int k = 0; k < N_MOM; k++)
				e[k] = ((const float *)mom[k].data)[c];
			zs[i] = e[0] + z0;
			cxx = e[3] - e[1] * e[1];
			cxy = e[4] - e[1] * e[2];
			cyy = e[5] - e[2] * e[2];
			det = cxx * cyy - cxy * cxy;
			/* Neighbours (nearly) on a line fix no plane: keep the mean. */
			if (!(det > 1e-3 * (cxx + cyy) * (cxx + cyy)))
				continue;
			mx = e[1] - ((double)(x + x0) - 0.5 * w);
			my = e[2] - ((double)(y + y0) - 0.5 * h);
			{
				double sxz = e[6] - e[1] * e[0], syz = e[7] - e[2] * e[0];
				double gx = (cyy * sxz - cxy * syz) / det,
				       gy = (cxx * syz - cxy * sxz) / det;
				zs[i] -= gx * mx + gy * my;
			}
		}
done:
	for (int k = 0; k < N_MOM; k++)
		rx_image_free(&mom[k]);
	rx_image_free(&src);
	rx_image_free(&valid);
	return st;
}

/* Depth in metres per pixel, 0 where invalid: smoothed, or the raw readings. */
static enum rx_status depth_metres(struct rx_ctx *ctx, struct rx_smooth *smoother,
                                   const struct rx_scene *s, const struct rx_image *mask,
                                   float sigma, float *z)
{
	const size_t n = (size_t)s->depth.width * (size_t)s->depth.height;
	const uint16_t *d = s->depth.data;
	const uint8_t *m = mask->data;
	double *zs = NULL;
	enum rx_status st = RX_OK;

	if (sigma > 0) {
		if (!smoother)
			return rx_error(ctx, RX_ERR_INVALID_ARG,
			                "mesh: sigma > 0 needs a smoother");
		zs = rx_alloc_array(n, sizeof(*zs));
		if (!zs)
			return rx_error(ctx, RX_ERR_NOMEM, "mesh: out of memory");
		if ((st = smooth_linear(ctx, smoother, s, mask, sigma, zs)) != RX_OK)
			goto done;
	}
	for (size_t i = 0; i < n; i++) {
		double v = zs ? zs[i] : (double)d[i];
		z[i] = (m[i] && d[i] && v > 0) ? (float)(v * s->depth_unit_m) : 0.0f;
	}
done:
	free(zs);
	return st;
}

enum rx_status rx_mesh_from_depth(struct rx_ctx *ctx, struct rx_smooth *smoother,
                                  const struct rx_scene *scene, const struct rx_image *mask,
                                  const struct rx_mesh_params *p, struct rx_mesh *out)
{
	const struct rx_intrinsics *K;
	float *z = NULL, *xyz = NULL;
	uint32_t *tri = NULL, *remap = NULL;
	size_t w, h, n, nt = 0, nv = 0;
	enum rx_status st;

	if (!out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "mesh: NULL output");
	memset(out, 0, sizeof(*out));
	if (scene && !mask)
		mask = &scene->mask;
	if ((st = check_inputs(ctx, scene, mask, p)) != RX_OK)
		return st;
	K = &scene->intrinsics;
	w = (size_t)scene->depth.width;
	h = (size_t)scene->depth.height;
	n = w * h;
	z = rx_alloc_array(n, sizeof(*z));
	xyz = rx_alloc_array(n, 3 * sizeof(*xyz));
	tri = rx_alloc_array(2 * n, 3 * sizeof(*tri));
	remap = rx_alloc_array(n, sizeof(*remap));
	if (!z || !xyz || !tri || !remap) {
		st = rx_error(ctx, RX_ERR_NOMEM, "mesh %zux%zu: out of memory", w, h);
		goto fail;
	}
	if ((st = depth_metres(ctx, smoother, scene, mask, p->sigma_px, z)) != RX_OK)
		goto fail;
	/* Pixel centres at integer coordinates (docs/synth.md). */
	for (size_t y = 0; y < h; y++)
		for (size_t x = 0; x < w; x++) {
			size_t i = y * w + x;
			xyz[3 * i + 0] = (float)(((double)x - K->cx) * z[i] / K->fx);
			xyz[3 * i + 1] = (float)(((double)y - K->cy) * z[i] / K->fy);
			xyz[3 * i + 2] = z[i];
		}
	for (size_t y = 0; y + 1 < h; y++)
		for (size_t x = 0; x + 1 < w; x++) {
			/* corners a b / c d */
			size_t a = y * w + x, b = a + 1, c = a + w, d = c + 1;
			float lo = fminf(fminf(z[a], z[b]), fminf(z[c], z[d]));
			float hi = fmaxf(fmaxf(z[a], z[b]), fmaxf(z[c], z[d]));
			double mean = ((double)z[a] + z[b] + z[c] + z[d]) / 4;
			const float *P = xyz;
			if (!(lo > 0) || (hi - lo) >= p->max_rel_spread * mean)
				continue;
			/* Diagonal a–d: (a,c,d) (a,d,b); diagonal b–c: (a,c,b) (b,c,d). */
			double q_ad =
			        min2(rx_mesh_triangle_quality(P + 3 * a, P + 3 * c, P + 3 * d),
			             rx_mesh_triangle_quality(P + 3 * a, P + 3 * d, P + 3 * b));
			double q_bc =
			        min2(rx_mesh_triangle_quality(P + 3 * a, P + 3 * c, P + 3 * b),
			             rx_mesh_triangle_quality(P + 3 * b, P + 3 * c, P + 3 * d));
			uint32_t *t = tri + 3 * nt;
			if (q_ad > q_bc) {
				uint32_t s6[6] = {a, c, d, a, d, b};
				memcpy(t, s6, sizeof(s6));
			} else {
				uint32_t s6[6] = {a, c, b, b, c, d};
				memcpy(t, s6, sizeof(s6));
			}
			nt += 2;
		}
	if (nt == 0) {
		st = rx_error(ctx, RX_ERR_INVALID_ARG,
		              "mesh: no 2x2 block of valid pixels to mesh");
		goto fail;
	}
	for (size_t i = 0; i < n; i++)
		remap[i] = UINT32_MAX;
	for (size_t k = 0; k < 3 * nt; k++)
		remap[tri[k]] = 0;
	for (size_t i = 0; i < n; i++)
		if (remap[i] == 0)
			remap[i] = (uint32_t)nv++;
	if ((st = rx_mesh_alloc(ctx, out, (uint32_t)nv, (uint32_t)nt)) != RX_OK)
		goto fail;
	out->width = (int)w;
	out->height = (int)h;
	out->pixel_vertex = rx_alloc_array(n, sizeof(*out->pixel_vertex));
	out->vertex_pixel = rx_alloc_array(nv, sizeof(*out->vertex_pixel));
	if (!out->pixel_vertex || !out->vertex_pixel) {
		st = rx_error(ctx, RX_ERR_NOMEM, "mesh: out of memory");
		goto fail;
	}
	for (size_t i = 0; i < n; i++) {
		out->pixel_vertex[i] = remap[i] == UINT32_MAX ? -1 : (int32_t)remap[i];
		if (remap[i] != UINT32_MAX) {
			out->vertex_pixel[remap[i]] = (uint32_t)i;
			memcpy(out->xyz + 3 * (size_t)remap[i], xyz + 3 * i, 3 * sizeof(float));
		}
	}
	for (size_t k = 0; k < 3 * nt; k++)
		out->tri[k] = remap[tri[k]];
	st = RX_OK;
	goto done;
fail:
	rx_mesh_free(out);
done:
	free(z);
	free(xyz);
	free(tri);
	free(remap);
	return st;
}
