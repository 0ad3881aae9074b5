/* The CPU reference renderer: steps 1-3 of render/render.h in plain C, in
 * the same float operations as shaders/shade.comp and shaders/render.comp so
 * the two agree to rounding. */
#include <stdlib.h>

#include "render/render_impl.h"

static float clampf(float v, float lo, float hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

/* Camera point of pixel (x, y) at depth z (metres). */
static void point(const struct rx_render_job *j, int x, int y, float z, float p[3])
{
	p[0] = ((float)x - j->cx) / j->fx * z;
	p[1] = ((float)y - j->cy) / j->fy * z;
	p[2] = z;
}

/* Tangent along (dx, dy) from valid neighbours: central, else one-sided. */
static int tangent(const struct rx_render_job *j, int x, int y, int dx, int dy, float t[3])
{
	const int w = j->width, h = j->height;
	float a[3], b[3];
	int xa = x - dx, ya = y - dy, xb = x + dx, yb = y + dy;
	float za = xa >= 0 && ya >= 0 ? j->q[(size_t)ya * w + xa] : 0.0f;
	float zb = xb < w && yb < h ? j->q[(size_t)yb * w + xb] : 0.0f;

	if (!(za > 0.0f)) {
		xa = x, ya = y, za = j->q[(size_t)y * w + x];
	}
	if (!(zb > 0.0f)) {
		xb = x, yb = y, zb = j->q[(size_t)y * w + x];
	}
	if (xa == xb && ya == yb)
		return 0;
	point(j, xa, ya, za, a);
	point(j, xb, yb, zb, b);
	for (int k = 0; k < 3; k++)
		t[k] = b[k] - a[k];
	return 1;
}

/* Step 1: S per pixel (shade.comp). */
static void shade(const struct rx_render_job *j)
{
	const struct rx_render_params *p = &j->p;

	for (int y = 0; y < j->height; y++)
		for (int x = 0; x < j->width; x++) {
			size_t i = (size_t)y * j->width + x;
			float q = j->q[i], s = 1.0f, tx[3], ty[3], pt[3], n[3];
			if (q > 0.0f && j->mode == RX_RENDER_SHADE_IR) {
				s = p->gain * powf(q / j->median, p->gamma);
			} else if (q > 0.0f && tangent(j, x, y, 1, 0, tx) &&
			           tangent(j, x, y, 0, 1, ty)) {
				n[0] = tx[1] * ty[2] - tx[2] * ty[1];
				n[1] = tx[2] * ty[0] - tx[0] * ty[2];
				n[2] = tx[0] * ty[1] - tx[1] * ty[0];
				point(j, x, y, q, pt);
				float nn = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
				float pp = sqrtf(pt[0] * pt[0] + pt[1] * pt[1] + pt[2] * pt[2]);
				float c = fabsf(n[0] * pt[0] + n[1] * pt[1] + n[2] * pt[2]) /
				          (nn * pp);
				if (nn > 0.0f && isfinite(c))
					s = p->ambient + (1.0f - p->ambient) * fminf(c, 1.0f);
			}
			j->shade[i] = clampf(s, p->shade_min, p->shade_max);
		}
}

/* Bilinear sample of level l at level-0 coordinates (u, v), into c (0..1). */
static void bilinear(const struct rx_render_tex *t, int l, float u, float v, float c[3])
{
	const float s = 1.0f / (float)(1u << l);
	const int w = (int)t->w[l], h = (int)t->h[l];
	const uint32_t *tx = t->texels + t->off[l];
	float x = clampf((u + 0.5f) * s - 0.5f, 0.0f, (float)(w - 1));
	float y = clampf((v + 0.5f) * s - 0.5f, 0.0f, (float)(h - 1));
	int x0 = (int)floorf(x), y0 = (int)floorf(y);
	int x1 = x0 + 1 < w ? x0 + 1 : x0, y1 = y0 + 1 < h ? y0 + 1 : y0;
	float fx = x - (float)x0, fy = y - (float)y0;
	uint32_t q00 = tx[y0 * w + x0], q10 = tx[y0 * w + x1], q01 = tx[y1 * w + x0],
	         q11 = tx[y1 * w + x1];

	for (int k = 0; k < 3; k++) {
		float a = (float)(q00 >> 8 * k & 255), b = (float)(q10 >> 8 * k & 255);
		float cc = (float)(q01 >> 8 * k & 255), d = (float)(q11 >> 8 * k & 255);
		float top = a + fx * (b - a), bot = cc + fx * (d - cc);
		c[k] = (top + fy * (bot - top)) / 255.0f;
	}
}

static void trilinear(const struct rx_render_tex *t, float lod, float u, float v, float c[3])
{
	const int last = t->n_levels - 1;
	int l = (int)floorf(lod);
	float f = lod - (float)l, c1[3];

	if (l >= last) {
		l = last;
		f = 0.0f;
	}
	bilinear(t, l, u, v, c);
	if (f > 0.0f) {
		bilinear(t, l + 1, u, v, c1);
		for (int k = 0; k < 3; k++)
			c[k] = c[k] + f * (c1[k] - c[k]);
	}
}

/* Steps 2-3: nearest depth per pixel (ties to the lower index), then colour. */
static enum rx_status cpu_run(struct rx_render *r, struct rx_render_job *j)
{
	const size_t n = (size_t)j->width * (size_t)j->height;
	uint32_t *zkey = rx_alloc_array(n, sizeof(uint32_t));
	uint32_t *id = rx_alloc_array(n, sizeof(uint32_t));
	enum rx_status st = RX_OK;
	struct rx_rtri o;
	float l[3];
	int dropped;

	if (!zkey || !id) {
		st = rx_error(r->ctx, RX_ERR_NOMEM, "render cpu: out of memory");
		goto done;
	}
	shade(j);
	memset(zkey, 0xff, n * sizeof(uint32_t));
	memset(id, 0xff, n * sizeof(uint32_t));
	j->dropped = 0;
	for (uint32_t t = 0; t < (uint32_t)j->mesh->n_triangles; t++) {
		if (!rx_rtri_setup(j, t, &o, &dropped)) {
			j->dropped += (size_t)dropped;
			continue;
		}
		for (int y = o.by0; y <= o.by1; y++)
			for (int x = o.bx0; x <= o.bx1; x++) {
				size_t i = (size_t)y * j->width + x;
				if (!rx_rtri_eval(&o, x, y, l))
					continue;
				uint32_t k = rx_float_bits(rx_rtri_z(&o, l));
				/* t rises: an equal key keeps the lower index. */
				if (k < zkey[i]) {
					zkey[i] = k;
					id[i] = t;
				}
			}
	}
	for (int y = 0; y < j->height; y++)
		for (int x = 0; x < j->width; x++) {
			size_t i = (size_t)y * j->width + x;
			float c[3], iz;
			j->rgba[i] = 0;
			if (id[i] == UINT32_MAX || !rx_rtri_setup(j, id[i], &o, &dropped) ||
			    !rx_rtri_eval(&o, x, y, l))
				continue;
			iz = l[0] * o.iz[0] + l[1] * o.iz[1] + l[2] * o.iz[2];
			trilinear(j->tex, o.lod,
			          (l[0] * o.uz[0] + l[1] * o.uz[1] + l[2] * o.uz[2]) / iz,
			          (l[0] * o.vz[0] + l[1] * o.vz[1] + l[2] * o.vz[2]) / iz, c);
			uint32_t v = 0xffu << 24;
			for (int k = 0; k < 3; k++)
				v |= (uint32_t)floorf(
				             clampf(c[k] * j->shade[i], 0.0f, 1.0f) * 255.0f + 0.5f)
				     << 8 * k;
			j->rgba[i] = v;
		}
done:
	free(zkey);
	free(id);
	return st;
}

static enum rx_status cpu_init(struct rx_render *r)
{
	(void)r;
	return RX_OK;
}

static enum rx_status cpu_set_texture(struct rx_render *r, const struct rx_render_tex *t)
{
	(void)r;
	(void)t; /* the CPU samples r->tex directly */
	return RX_OK;
}

static void cpu_fini(struct rx_render *r)
{
	(void)r;
}

const struct rx_render_ops rx_render_cpu_ops = {"cpu", cpu_init, cpu_set_texture, cpu_run,
                                                cpu_fini};
