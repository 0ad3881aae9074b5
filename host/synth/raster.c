/* A small software rasteriser: triangles with a depth test and
 * perspective-correct attributes, at a supersampled resolution so that the
 * camera's colour can integrate over each pixel. Sample (i, j) sits at native
 * pixel coordinates ((i - ss/2) / ss, (j - ss/2) / ss); pixel centres are at
 * integer coordinates, so the middle sample of each pixel is its centre. */
#include <float.h>
#include <stdlib.h>
#include <string.h>

#include "synth/synth_impl.h"

enum rx_status sx_frame_init(struct rx_ctx *ctx, struct sx_frame *fr, int width, int height, int ss,
                             const struct rx_intrinsics *K)
{
	size_t n;

	memset(fr, 0, sizeof(*fr));
	fr->ss = ss;
	fr->w = width * ss;
	fr->h = height * ss;
	fr->fx = K->fx;
	fr->fy = K->fy;
	fr->cx = K->cx;
	fr->cy = K->cy;
	fr->uv_cut_y = DBL_MAX;
	n = (size_t)fr->w * (size_t)fr->h;
	fr->z = rx_alloc_array(n, sizeof(float));
	fr->n = rx_alloc_array(n * 3, sizeof(float));
	fr->uv = rx_alloc_array(n * 2, sizeof(float));
	fr->mat = rx_alloc_array(n, 1);
	if (!fr->z || !fr->n || !fr->uv || !fr->mat) {
		sx_frame_free(fr);
		return rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory for %dx%d samples",
		                width * ss, height * ss);
	}
	return RX_OK;
}

void sx_frame_free(struct sx_frame *fr)
{
	free(fr->z);
	free(fr->n);
	free(fr->uv);
	free(fr->mat);
	memset(fr, 0, sizeof(*fr));
}

void sx_frame_background(struct sx_frame *fr, double wall_z, double cam_h)
{
	for (int j = 0; j < fr->h; j++) {
		double ry = (sx_sample_x(fr, j) - fr->cy) / fr->fy; /* ray direction y / z */
		/* The floor is the plane Y = cam_h (Y points down). */
		double zf = ry > 1e-6 ? cam_h / ry : DBL_MAX;
		for (int i = 0; i < fr->w; i++) {
			size_t k = (size_t)j * fr->w + i;
			if (zf < wall_z) {
				fr->z[k] = (float)zf;
				fr->mat[k] = SX_MAT_FLOOR;
				fr->n[3 * k + 1] = -1;
			} else {
				fr->z[k] = (float)wall_z;
				fr->mat[k] = SX_MAT_WALL;
				fr->n[3 * k + 2] = -1;
			}
		}
	}
}

/* Bilinear coverage of the flat garment at garment pixel (x, y), 0..255. */
static double coverage_at(const struct rx_image *c, double x, double y)
{
	int x0 = (int)floor(x), y0 = (int)floor(y);
	double fx = x - x0, fy = y - y0, v = 0;

	if (x0 < 0 || y0 < 0 || x0 + 1 >= c->width || y0 + 1 >= c->height)
		return 0;
	v += (1 - fx) * (1 - fy) * *rx_image_u8(c, x0, y0);
	v += fx * (1 - fy) * *rx_image_u8(c, x0 + 1, y0);
	v += (1 - fx) * fy * *rx_image_u8(c, x0, y0 + 1);
	v += fx * fy * *rx_image_u8(c, x0 + 1, y0 + 1);
	return v;
}

static void turn_vertex(const struct sx_frame *fr, const struct sx_vertex *in,
                        struct sx_vertex *out)
{
	sx_v3 p = sx_turned(fr, v3(in->p[0], in->p[1], in->p[2]), 0);
	sx_v3 n = sx_turned(fr, v3(in->n[0], in->n[1], in->n[2]), 1);

	*out = *in;
	out->p[0] = (float)p.x;
	out->p[1] = (float)p.y;
	out->p[2] = (float)p.z;
	out->n[0] = (float)n.x;
	out->n[1] = (float)n.y;
	out->n[2] = (float)n.z;
}

static void raster_tri(struct sx_frame *fr, const struct sx_vertex *a, const struct sx_vertex *b,
                       const struct sx_vertex *c, enum sx_material mat)
{
	struct sx_vertex t[3];
	const struct sx_vertex *v[3] = {a, b, c};

	if (fr->turn != 0) {
		turn_vertex(fr, a, &t[0]);
		turn_vertex(fr, b, &t[1]);
		turn_vertex(fr, c, &t[2]);
		a = v[0] = &t[0];
		b = v[1] = &t[1];
		c = v[2] = &t[2];
	}
	double sx[3], sy[3], iz[3], area;
	int x0, x1, y0, y1;

	for (int i = 0; i < 3; i++) {
		if (v[i]->p[2] < 0.05f)
			return; /* behind or at the camera */
		iz[i] = 1.0 / v[i]->p[2];
		sx[i] = (fr->fx * v[i]->p[0] * iz[i] + fr->cx) * fr->ss + fr->ss / 2;
		sy[i] = (fr->fy * v[i]->p[1] * iz[i] + fr->cy) * fr->ss + fr->ss / 2;
	}
	area = (sx[1] - sx[0]) * (sy[2] - sy[0]) - (sx[2] - sx[0]) * (sy[1] - sy[0]);
	if (fabs(area) < 1e-12)
		return;
	x0 = (int)ceil(fmin(sx[0], fmin(sx[1], sx[2])));
	x1 = (int)floor(fmax(sx[0], fmax(sx[1], sx[2])));
	y0 = (int)ceil(fmin(sy[0], fmin(sy[1], sy[2])));
	y1 = (int)floor(fmax(sy[0], fmax(sy[1], sy[2])));
	x0 = x0 < 0 ? 0 : x0;
	y0 = y0 < 0 ? 0 : y0;
	x1 = x1 >= fr->w ? fr->w - 1 : x1;
	y1 = y1 >= fr->h ? fr->h - 1 : y1;
	for (int y = y0; y <= y1; y++)
		for (int x = x0; x <= x1; x++) {
			double w0 = ((sx[1] - x) * (sy[2] - y) - (sx[2] - x) * (sy[1] - y)) / area;
			double w1 = ((sx[2] - x) * (sy[0] - y) - (sx[0] - x) * (sy[2] - y)) / area;
			double w2 = 1 - w0 - w1, q0, q1, q2, izs, z;
			size_t k;
			if (w0 < 0 || w1 < 0 || w2 < 0)
				continue;
			izs = w0 * iz[0] + w1 * iz[1] + w2 * iz[2];
			z = 1.0 / izs;
			k = (size_t)y * fr->w + x;
			if (z >= fr->z[k])
				continue;
			/* Perspective-correct weights. */
			q0 = w0 * iz[0] * z;
			q1 = w1 * iz[1] * z;
			q2 = w2 * iz[2] * z;
			if (mat == SX_MAT_GARMENT) {
				double u = q0 * a->uv[0] + q1 * b->uv[0] + q2 * c->uv[0];
				double t = q0 * a->uv[1] + q1 * b->uv[1] + q2 * c->uv[1];
				/* Alpha test: the flat outline decides, not the mesh. */
				if (t > fr->uv_cut_y || coverage_at(fr->coverage, u, t) < 127.5)
					continue;
				fr->uv[2 * k] = (float)u;
				fr->uv[2 * k + 1] = (float)t;
			}
			fr->z[k] = (float)z;
			fr->mat[k] = (unsigned char)mat;
			for (int i = 0; i < 3; i++)
				fr->n[3 * k + i] =
				        (float)(q0 * a->n[i] + q1 * b->n[i] + q2 * c->n[i]);
		}
}

void sx_raster_grid(struct sx_frame *fr, const struct sx_vertex *v, int gw, int gh,
                    const unsigned char *skip, enum sx_material mat)
{
	for (int j = 0; j + 1 < gh; j++)
		for (int i = 0; i + 1 < gw; i++) {
			size_t k00 = (size_t)j * gw + i, k10 = k00 + 1, k01 = k00 + gw,
			       k11 = k01 + 1;
			if (skip && (skip[k00] || skip[k10] || skip[k01] || skip[k11]))
				continue;
			raster_tri(fr, &v[k00], &v[k10], &v[k11], mat);
			raster_tri(fr, &v[k00], &v[k11], &v[k01], mat);
		}
}
