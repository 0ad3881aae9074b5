/* The CPU reference renderer: steps 1-3 of render/render.h in plain C, in
 * the same float operations as shaders/shade.comp and shaders/render.comp so
 * the two agree to rounding. */
#include <stdlib.h>

#include "core/par.h"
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

/* Step 1: S per pixel (shade.comp), rows y0..y1 − 1. */
static void shade(const struct rx_render_job *j, int y0, int y1)
{
	const struct rx_render_params *p = &j->p;

	for (int y = y0; y < y1; y++)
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

/*
 * Steps 2-3 on the context's threads: every triangle set up once (split by
 * triangle), then bands of rows, each with its pixels' shade, depth test
 * and colour. A pixel reads only the set-ups and its own depth and id, so
 * the split cannot change it; the colour pass reads the set-up its pixel
 * won instead of making it again.
 */
struct cpu_frame {
	const struct rx_render_job *j;
	struct rx_rtri *tri; /* n_triangles set-ups */
	uint8_t *drawn;      /* 1 where tri[t] covers a pixel centre */
	uint32_t *zkey, *id; /* width × height */
	size_t parts;
};

struct cpu_part {
	const struct cpu_frame *f;
	size_t k;
	size_t dropped; /* set-up: triangles dropped in its range */
};

static void setup_part(void *arg)
{
	struct cpu_part *p = arg;
	const struct cpu_frame *f = p->f;
	const size_t n = f->j->mesh->n_triangles;
	int dropped;

	for (size_t t = n * p->k / f->parts; t < n * (p->k + 1) / f->parts; t++) {
		f->drawn[t] = (uint8_t)rx_rtri_setup(f->j, (uint32_t)t, &f->tri[t], &dropped);
		if (!f->drawn[t])
			p->dropped += (size_t)dropped;
	}
}

static void band_part(void *arg)
{
	const struct cpu_part *p = arg;
	const struct cpu_frame *f = p->f;
	const struct rx_render_job *j = f->j;
	const int y0 = (int)((size_t)j->height * p->k / f->parts),
	          y1 = (int)((size_t)j->height * (p->k + 1) / f->parts);
	const size_t row0 = (size_t)y0 * j->width, rows = (size_t)(y1 - y0) * j->width;
	float l[3];

	shade(j, y0, y1);
	memset(f->zkey + row0, 0xff, rows * sizeof(uint32_t));
	memset(f->id + row0, 0xff, rows * sizeof(uint32_t));
	for (uint32_t t = 0; t < (uint32_t)j->mesh->n_triangles; t++) {
		const struct rx_rtri *o = &f->tri[t];
		if (!f->drawn[t] || o->by1 < y0 || o->by0 >= y1)
			continue;
		for (int y = o->by0 > y0 ? o->by0 : y0; y <= o->by1 && y < y1; y++)
			for (int x = o->bx0; x <= o->bx1; x++) {
				size_t i = (size_t)y * j->width + x;
				if (!rx_rtri_eval(o, x, y, l))
					continue;
				uint32_t k = rx_float_bits(rx_rtri_z(o, l));
				/* t rises: an equal key keeps the lower index. */
				if (k < f->zkey[i]) {
					f->zkey[i] = k;
					f->id[i] = t;
				}
			}
	}
	for (int y = y0; y < y1; y++)
		for (int x = 0; x < j->width; x++) {
			size_t i = (size_t)y * j->width + x;
			const struct rx_rtri *o = f->id[i] == UINT32_MAX ? NULL : &f->tri[f->id[i]];
			float c[3], iz;
			j->rgba[i] = 0;
			if (!o || !rx_rtri_eval(o, x, y, l))
				continue;
			iz = l[0] * o->iz[0] + l[1] * o->iz[1] + l[2] * o->iz[2];
			trilinear(j->tex, o->lod,
			          (l[0] * o->uz[0] + l[1] * o->uz[1] + l[2] * o->uz[2]) / iz,
			          (l[0] * o->vz[0] + l[1] * o->vz[1] + l[2] * o->vz[2]) / iz, c);
			uint32_t v = 0xffu << 24;
			for (int k = 0; k < 3; k++)
				v |= (uint32_t)floorf(
				             clampf(c[k] * j->shade[i], 0.0f, 1.0f) * 255.0f + 0.5f)
				     << 8 * k;
			j->rgba[i] = v;
		}
}

static enum rx_status cpu_run(struct rx_render *r, struct rx_render_job *j)
{
	const size_t n = (size_t)j->width * (size_t)j->height, nt = j->mesh->n_triangles;
	/* Bands of at least 32 rows: fewer are not worth a thread. */
	struct cpu_frame f = {j,    NULL, NULL,
	                      NULL, NULL, rx_par_threads(r->ctx, (size_t)j->height / 32)};
	struct cpu_part parts[RX_PAR_MAX_THREADS];
	enum rx_status st = RX_OK;

	f.tri = rx_alloc_array(nt + 1, sizeof(*f.tri));
	f.drawn = rx_alloc_array(nt + 1, 1);
	f.zkey = rx_alloc_array(n, sizeof(uint32_t));
	f.id = rx_alloc_array(n, sizeof(uint32_t));
	if (!f.tri || !f.drawn || !f.zkey || !f.id) {
		st = rx_error(r->ctx, RX_ERR_NOMEM, "render cpu: out of memory");
		goto done;
	}
	for (size_t k = 0; k < f.parts; k++)
		parts[k] = (struct cpu_part){&f, k, 0};
	rx_par_run(f.parts, setup_part, parts, sizeof(parts[0]));
	j->dropped = 0;
	for (size_t k = 0; k < f.parts; k++)
		j->dropped += parts[k].dropped;
	rx_par_run(f.parts, band_part, parts, sizeof(parts[0]));
done:
	free(f.tri);
	free(f.drawn);
	free(f.zkey);
	free(f.id);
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
