/* What an implementation of rx_render provides, and the raster rules of
 * render.h written once for C (host/render only). shaders/render.comp spells
 * the same rules in GLSL: change both together. */
#ifndef RX_RENDER_RENDER_IMPL_H
#define RX_RENDER_RENDER_IMPL_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "mesh/smooth.h"
#include "render/render.h"

#define RX_RENDER_SUBPX      16 /* vertex snapping: 1/16 pixel */
#define RX_RENDER_MAX_LEVELS 16
#define RX_RENDER_LOD_BIAS   (-1.0f) /* mip level bias; see rx_rtri_setup */

/* The garment photo's mip pyramid: level l is w[l] x h[l] RGBA8 texels
 * (R in the low byte, A = 255) starting at texels + off[l]. Level 0 is the
 * photo; level l+1 averages 2x2 blocks of level l (sides halved, rounded
 * down, at least 1; an odd last row or column is dropped). */
struct rx_render_tex {
	int n_levels;
	uint32_t off[RX_RENDER_MAX_LEVELS], w[RX_RENDER_MAX_LEVELS], h[RX_RENDER_MAX_LEVELS];
	uint32_t *texels; /* owned */
	size_t n_texels;
};

/* One frame as the implementations see it; everything borrowed. */
struct rx_render_job {
	int width, height;
	float fx, fy, cx, cy;
	const struct rx_render_mesh *mesh;
	enum rx_render_shading mode;
	const float *q; /* width*height: smoothed IR, or smoothed depth in metres; 0 = none */
	float median;   /* of q for IR; unused for Lambert */
	struct rx_render_params p;
	const struct rx_render_tex *tex;
	float *shade;   /* width*height, written (0 where q is 0 outside the mask) */
	uint32_t *rgba; /* width*height RGBA8 written: A = 255 where drawn, else 0 */
	size_t dropped; /* written: triangles dropped */
};

struct rx_render_ops {
	const char *name;
	enum rx_status (*init)(struct rx_render *r);
	enum rx_status (*set_texture)(struct rx_render *r, const struct rx_render_tex *tex);
	enum rx_status (*run)(struct rx_render *r, struct rx_render_job *job);
	void (*fini)(struct rx_render *r); /* also after a failed init */
};

struct rx_render {
	struct rx_ctx *ctx; /* borrowed */
	enum rx_impl impl;
	const struct rx_render_ops *ops;
	struct rx_smooth *smooth; /* same implementation as the renderer */
	struct rx_render_tex tex;
	uint64_t tex_key; /* the photo tex was built from (photo_key), 0: none */
	void *priv;
};

extern const struct rx_render_ops rx_render_cpu_ops;
extern const struct rx_render_ops rx_render_vk_ops;

/* Vulkan push constants, shared by shaders/shade.comp and shaders/render.comp
 * (each mirrors this struct at its top). */
struct rx_render_vk_push {
	uint32_t width, height;
	uint32_t n_tris;
	uint32_t pass;     /* render.comp: 0 depth, 1 triangle id, 2 resolve */
	uint32_t n_levels; /* mip levels */
	uint32_t mode;     /* enum rx_render_shading */
	float fx, fy, cx, cy;
	float median, gain, gamma, shade_min, shade_max, ambient;
	uint32_t n_verts;
};

/* A triangle after set-up: snapped screen vertices (1/16 px) in positive
 * orientation, 1/z and uv/z per vertex, pixel box, mip level. */
struct rx_rtri {
	int32_t x[3], y[3];
	float iz[3], uz[3], vz[3];
	int32_t area2;
	int bx0, by0, bx1, by1; /* inclusive pixel box, clipped to the frame */
	float lod;
};

/* Set-up of triangle t; 0 when it is dropped or covers no pixel centre. */
static inline int rx_rtri_setup(const struct rx_render_job *j, uint32_t t, struct rx_rtri *o,
                                int *dropped)
{
	const struct rx_render_mesh *m = j->mesh;
	const float lim = 1048576.0f; /* |screen| < 2^20 px keeps snapped values in int32 */
	float sx[3], sy[3], u[3], v[3];
	int32_t minx, maxx, miny, maxy;

	*dropped = 1;
	for (int k = 0; k < 3; k++) {
		uint32_t i = m->tri[3 * t + k];
		if (i >= m->n_vertices)
			return 0;
		const float *p = m->xyz + 3 * (size_t)i, *w = m->uv + 2 * (size_t)i;
		if (!(p[2] >= RX_RENDER_NEAR_M) || !isfinite(p[0]) || !isfinite(p[1]) ||
		    !isfinite(p[2]) || !isfinite(w[0]) || !isfinite(w[1]))
			return 0;
		sx[k] = j->fx * (p[0] / p[2]) + j->cx;
		sy[k] = j->fy * (p[1] / p[2]) + j->cy;
		if (!(fabsf(sx[k]) < lim && fabsf(sy[k]) < lim))
			return 0;
		o->x[k] = (int32_t)floorf(sx[k] * RX_RENDER_SUBPX + 0.5f);
		o->y[k] = (int32_t)floorf(sy[k] * RX_RENDER_SUBPX + 0.5f);
		o->iz[k] = 1.0f / p[2];
		u[k] = w[0];
		v[k] = w[1];
	}
	minx = maxx = o->x[0];
	miny = maxy = o->y[0];
	for (int k = 1; k < 3; k++) {
		minx = o->x[k] < minx ? o->x[k] : minx;
		maxx = o->x[k] > maxx ? o->x[k] : maxx;
		miny = o->y[k] < miny ? o->y[k] : miny;
		maxy = o->y[k] > maxy ? o->y[k] : maxy;
	}
	if (maxx - minx > RX_RENDER_MAX_TRI_PX * RX_RENDER_SUBPX ||
	    maxy - miny > RX_RENDER_MAX_TRI_PX * RX_RENDER_SUBPX)
		return 0;
	o->area2 = (o->x[1] - o->x[0]) * (o->y[2] - o->y[0]) -
	           (o->y[1] - o->y[0]) * (o->x[2] - o->x[0]);
	if (o->area2 == 0)
		return 0;
	*dropped = 0;
	if (o->area2 < 0) { /* positive orientation, so one inside test fits all */
		int32_t tx = o->x[1], ty = o->y[1];
		float tf;
		o->x[1] = o->x[2], o->y[1] = o->y[2], o->x[2] = tx, o->y[2] = ty;
		tf = o->iz[1], o->iz[1] = o->iz[2], o->iz[2] = tf;
		tf = u[1], u[1] = u[2], u[2] = tf;
		tf = v[1], v[1] = v[2], v[2] = tf;
		tf = sx[1], sx[1] = sx[2], sx[2] = tf;
		tf = sy[1], sy[1] = sy[2], sy[2] = tf;
		o->area2 = -o->area2;
	}
	for (int k = 0; k < 3; k++) {
		o->uz[k] = u[k] * o->iz[k];
		o->vz[k] = v[k] * o->iz[k];
	}
	/* Pixel centres p with p*16 inside the box (floor division of negatives). */
	o->bx0 = (int)ceilf((float)minx / RX_RENDER_SUBPX);
	o->bx1 = (int)floorf((float)maxx / RX_RENDER_SUBPX);
	o->by0 = (int)ceilf((float)miny / RX_RENDER_SUBPX);
	o->by1 = (int)floorf((float)maxy / RX_RENDER_SUBPX);
	o->bx0 = o->bx0 < 0 ? 0 : o->bx0;
	o->by0 = o->by0 < 0 ? 0 : o->by0;
	o->bx1 = o->bx1 > j->width - 1 ? j->width - 1 : o->bx1;
	o->by1 = o->by1 > j->height - 1 ? j->height - 1 : o->by1;
	{
		/* Affine uv Jacobian on the snapped screen triangle. The filter
		 * is sized to the footprint's area: rho = sqrt(|J_x| |J_y|)
		 * texels per pixel (the geometric mean of the axes, a middle way
		 * between blur along the short axis and aliasing along the long
		 * one). Trilinear on a 2x2 box pyramid at level log2(rho) is a
		 * kernel about 2 rho wide; RX_RENDER_LOD_BIAS = -1 makes it about
		 * one pixel's footprint, like the camera's own pixel box. */
		float e1x = (float)(o->x[1] - o->x[0]) / RX_RENDER_SUBPX;
		float e1y = (float)(o->y[1] - o->y[0]) / RX_RENDER_SUBPX;
		float e2x = (float)(o->x[2] - o->x[0]) / RX_RENDER_SUBPX;
		float e2y = (float)(o->y[2] - o->y[0]) / RX_RENDER_SUBPX;
		float det = e1x * e2y - e1y * e2x;
		float t1u = u[1] - u[0], t1v = v[1] - v[0], t2u = u[2] - u[0], t2v = v[2] - v[0];
		float dudx = (t1u * e2y - t2u * e1y) / det, dvdx = (t1v * e2y - t2v * e1y) / det;
		float dudy = (t2u * e1x - t1u * e2x) / det, dvdy = (t2v * e1x - t1v * e2x) / det;
		float rx = dudx * dudx + dvdx * dvdx, ry = dudy * dudy + dvdy * dvdy;
		float rho2 = sqrtf(rx * ry);
		o->lod = rho2 > 1.0f ? 0.5f * log2f(rho2) + RX_RENDER_LOD_BIAS : 0.0f;
		o->lod = o->lod > 0.0f ? o->lod : 0.0f;
		if (!(o->lod <= 30.0f))
			o->lod = 30.0f; /* infinite uv gradients: the coarsest level */
	}
	return o->bx0 <= o->bx1 && o->by0 <= o->by1;
}

/* Edge (a -> b) owns its zero set when it is a "top or left" edge in the
 * positive orientation: the neighbour sharing it sees it reversed. */
static inline int rx_rtri_owns(int32_t ax, int32_t ay, int32_t bx, int32_t by)
{
	int32_t dx = bx - ax, dy = by - ay;
	return dy < 0 || (dy == 0 && dx > 0);
}

/* Inside test at pixel (px, py); barycentric weights into l. */
static inline int rx_rtri_eval(const struct rx_rtri *o, int px, int py, float l[3])
{
	const int32_t X = px * RX_RENDER_SUBPX, Y = py * RX_RENDER_SUBPX;
	int32_t w[3];

	for (int k = 0; k < 3; k++) {
		int a = (k + 1) % 3, b = (k + 2) % 3;
		w[k] = (o->x[b] - o->x[a]) * (Y - o->y[a]) - (o->y[b] - o->y[a]) * (X - o->x[a]);
		if (w[k] < 0 || (w[k] == 0 && !rx_rtri_owns(o->x[a], o->y[a], o->x[b], o->y[b])))
			return 0;
	}
	for (int k = 0; k < 3; k++)
		l[k] = (float)w[k] / (float)o->area2;
	return 1;
}

/* Camera z at the pixel from the weights (perspective-correct). */
static inline float rx_rtri_z(const struct rx_rtri *o, const float l[3])
{
	return 1.0f / (l[0] * o->iz[0] + l[1] * o->iz[1] + l[2] * o->iz[2]);
}

static inline uint32_t rx_float_bits(float f)
{
	uint32_t u;
	memcpy(&u, &f, sizeof(u));
	return u;
}

#endif
