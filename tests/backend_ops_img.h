/* Test 013's image ops: masked smoothing (depth and IR, with and without a
 * mask, small and wide sigmas) and the renderer (raster, IR shading and
 * composite of a synthetic scene, with and without IR). */
#include "backend_ops.h"
#include "mesh/smooth.h"
#include "render/render.h"
#include "synth/synth.h"

#define BI_W  512
#define BI_H  424
#define BI_NC 5

struct bi_smooth {
	struct rx_image depth, mask, ir, small_depth, small_mask;
	uint32_t rng;
};

struct bi_case {
	const struct rx_image *src, *mask;
	float sigma;
};

static uint32_t bi_rng(struct bi_smooth *s)
{
	s->rng = s->rng * 1664525u + 1013904223u;
	return s->rng >> 8;
}

static void bi_cases(const struct bi_smooth *s, struct bi_case c[BI_NC])
{
	c[0] = (struct bi_case){&s->depth, &s->mask, 2.5f};
	c[1] = (struct bi_case){&s->ir, &s->mask, 6.0f};
	c[2] = (struct bi_case){&s->depth, NULL, 2.5f};
	c[3] = (struct bi_case){&s->small_depth, &s->small_mask, 1.0f};
	c[4] = (struct bi_case){&s->small_depth, &s->small_mask, 64.0f};
}

static void bi_smooth_teardown(void *sv)
{
	struct bi_smooth *s = sv;

	if (!s)
		return;
	rx_image_free(&s->depth);
	rx_image_free(&s->mask);
	rx_image_free(&s->ir);
	rx_image_free(&s->small_depth);
	rx_image_free(&s->small_mask);
	free(s);
}

/* Depth-like (mm, scattered and blocky holes) and IR-like images inside an
 * ellipse with a wavy border and a round hole. */
static void bi_fill(struct bi_smooth *s, struct rx_image *d, struct rx_image *m,
                    struct rx_image *ir)
{
	for (int y = 0; y < d->height; y++)
		for (int x = 0; x < d->width; x++) {
			double v = 1500 + 400 * sin(x / 40.0) * cos(y / 30.0) + (bi_rng(s) % 21) -
			           10.0;
			int hole =
			        bi_rng(s) % 20 == 0 || (x > 200 && x < 230 && y > 100 && y < 140);
			double dx = (x - d->width * 0.5) / (d->width * 0.4);
			double dy = (y - d->height * 0.5) / (d->height * 0.42);
			double a = atan2(dy, dx), r = sqrt(dx * dx + dy * dy);
			double hx = x - d->width * 0.6, hy = y - d->height * 0.45;
			int in = r < 1.0 + 0.08 * sin(7 * a) + 0.03 * cos(23 * a) &&
			         hx * hx + hy * hy > 25.0 * 25.0;
			*rx_image_u16(d, x, y) = hole ? 0 : (uint16_t)v;
			*rx_image_u8(m, x, y) = in ? (uint8_t)(1 + bi_rng(s) % 255) : 0;
			if (ir)
				*rx_image_f32(ir, x, y) =
				        (float)(0.2 + 0.3 * (1 + sin(x / 17.0 + y / 23.0)) +
				                0.05 * (bi_rng(s) % 1000) / 1000.0);
		}
}

static enum rx_status bi_smooth_setup(struct rx_ctx *ctx, void **out)
{
	struct bi_smooth *s = calloc(1, sizeof(*s));
	enum rx_status st;

	if (!s)
		return RX_ERR_NOMEM;
	s->rng = 12345u;
	if ((st = rx_image_alloc(ctx, &s->depth, BI_W, BI_H, 1, RX_PIX_U16)) ||
	    (st = rx_image_alloc(ctx, &s->mask, BI_W, BI_H, 1, RX_PIX_U8)) ||
	    (st = rx_image_alloc(ctx, &s->ir, BI_W, BI_H, 1, RX_PIX_F32)) ||
	    (st = rx_image_alloc(ctx, &s->small_depth, 100, 77, 1, RX_PIX_U16)) ||
	    (st = rx_image_alloc(ctx, &s->small_mask, 100, 77, 1, RX_PIX_U8))) {
		bi_smooth_teardown(s);
		return st;
	}
	bi_fill(s, &s->depth, &s->mask, &s->ir);
	bi_fill(s, &s->small_depth, &s->small_mask, NULL);
	*out = s;
	return RX_OK;
}

static enum rx_status bi_smooth_run(struct rx_ctx *ctx, void *sv, const struct bo_col *col,
                                    struct bo_out *out)
{
	struct bi_smooth *s = sv;
	struct bi_case c[BI_NC];
	struct rx_smooth *sm = NULL;
	struct rx_image img = {0};
	size_t total = 0, at = 0;
	enum rx_status st;

	bi_cases(s, c);
	for (int k = 0; k < BI_NC; k++)
		total += (size_t)c[k].src->width * (size_t)c[k].src->height;
	st = rx_smooth_create(ctx, col ? col->impl : RX_IMPL_CPU, &sm);
	if (st == RX_OK)
		st = bo_alloc(out, total);
	for (int k = 0; st == RX_OK && k < BI_NC; k++) {
		const size_t np = (size_t)c[k].src->width * (size_t)c[k].src->height;
		st = rx_smooth_masked(sm, c[k].src, c[k].mask, c[k].sigma, &img);
		for (size_t i = 0; st == RX_OK && i < np; i++)
			out->v[at + i] = ((const float *)img.data)[i];
		rx_image_free(&img);
		at += np;
	}
	rx_smooth_destroy(sm);
	return st;
}

/* Relative 1e-4 over valid pixels (mask set, depth not 0), exactly 0
 * elsewhere: the devices sum the window in float in their own order, the
 * reference in double (docs/architecture.md, "Backends"). */
static int bi_smooth_cmp(void *sv, const struct bo_col *col, const struct bo_out *ref,
                         const struct bo_out *got, char *msg, size_t n)
{
	struct bi_smooth *s = sv;
	struct bi_case c[BI_NC];
	double worst = 0;
	long nonzero = 0;
	size_t at = 0;

	(void)col;
	bi_cases(s, c);
	for (int k = 0; k < BI_NC; k++) {
		const struct rx_image *src = c[k].src, *m = c[k].mask;
		for (int y = 0; y < src->height; y++)
			for (int x = 0; x < src->width; x++, at++) {
				const double g = got->v[at], r = ref->v[at];
				int valid = (!m || *rx_image_u8(m, x, y)) &&
				            (src->type != RX_PIX_U16 || *rx_image_u16(src, x, y));
				if (!valid) {
					nonzero += g != 0 || r != 0;
					continue;
				}
				double e = fabs(g - r) / fmax(fabs(r), 1e-30);
				worst = e <= worst ? worst : (isnan(e) ? INFINITY : e);
			}
	}
	snprintf(msg, n, "%.2g%s", worst, nonzero ? " +nonzero" : "");
	return worst <= 1e-4 && nonzero == 0;
}

struct bi_render {
	struct rx_synth_out so;
	struct rx_render_mesh_buf mesh;
	size_t px;
};

static void bi_render_teardown(void *sv)
{
	struct bi_render *s = sv;

	if (!s)
		return;
	rx_render_mesh_free(&s->mesh);
	rx_synth_free(&s->so);
	free(s);
}

/* A synthetic t-shirt scene (seed 2) and its ground-truth mapping's mesh. */
static enum rx_status bi_render_setup(struct rx_ctx *ctx, void **out)
{
	struct bi_render *s = calloc(1, sizeof(*s));
	struct rx_synth_params p;
	enum rx_status st;

	if (!s)
		return RX_ERR_NOMEM;
	rx_synth_defaults(&p, RX_GARMENT_TSHIRT, 2);
	if ((st = rx_synth_generate(ctx, &p, &s->so)) != RX_OK ||
	    (st = rx_render_mesh_from_uv(ctx, &s->so.scene, &s->so.truth.uv,
	                                 s->so.garment.image.width, s->so.garment.image.height,
	                                 &s->mesh)) != RX_OK) {
		bi_render_teardown(s);
		return st;
	}
	s->px = (size_t)s->so.scene.width * (size_t)s->so.scene.height;
	*out = s;
	return RX_OK;
}

/* Per frame (IR shading, then Lambert without IR): the RGB bytes, then the
 * shading map, then the shading mode and the dropped triangles. */
static enum rx_status bi_render_run(struct rx_ctx *ctx, void *sv, const struct bo_col *col,
                                    struct bo_out *out)
{
	struct bi_render *s = sv;
	struct rx_render *r = NULL;
	struct rx_scene sc = s->so.scene; /* shallow: the second frame drops the IR */
	const size_t per = 4 * s->px + 2;
	enum rx_status st = rx_render_create(ctx, col ? col->impl : RX_IMPL_CPU, &r);

	if (st == RX_OK)
		st = bo_alloc(out, 2 * per);
	if (st == RX_OK)
		st = rx_render_set_garment(r, &s->so.garment.image);
	for (int k = 0; st == RX_OK && k < 2; k++) {
		struct rx_image img = {0}, shade = {0};
		struct rx_render_info info;
		double *o = out->v + k * per;
		if (k)
			sc.ir.data = NULL;
		st = rx_render_frame(r, &sc, &s->mesh.mesh, NULL, &img, &shade, &info);
		for (size_t i = 0; st == RX_OK && i < s->px; i++) {
			for (int c = 0; c < 3; c++)
				o[3 * i + (size_t)c] =
				        ((const uint8_t *)img.data)[3 * i + (size_t)c];
			o[3 * s->px + i] = ((const float *)shade.data)[i];
		}
		o[4 * s->px] = info.shading;
		o[4 * s->px + 1] = (double)info.triangles_dropped;
		rx_image_free(&img);
		rx_image_free(&shade);
	}
	rx_render_destroy(r);
	return st;
}

/* PSNR >= 40 dB over the garment and shading within 1e-3 (the raster's
 * barycentrics and the texture filter in float, in the same formulas:
 * docs/render.md), the same shading mode and drops, and every pixel
 * outside the mask the same byte (the composite leaves the frame). */
static int bi_render_cmp(void *sv, const struct bo_col *col, const struct bo_out *ref,
                         const struct bo_out *got, char *msg, size_t n)
{
	struct bi_render *s = sv;
	const uint8_t *m = s->so.scene.mask.data;
	const size_t per = 4 * s->px + 2;
	double psnr = INFINITY, ds = 0;
	long outside = 0, meta = 0;

	(void)col;
	for (int k = 0; k < 2; k++) {
		const double *a = got->v + k * per, *b = ref->v + k * per;
		double se = 0, nv = 0;
		for (size_t i = 0; i < s->px; i++) {
			for (int c = 0; c < 3; c++) {
				double d = a[3 * i + (size_t)c] - b[3 * i + (size_t)c];
				if (m[i])
					se += d * d, nv++;
				else
					outside += d != 0;
			}
			double e = fabs(a[3 * s->px + i] - b[3 * s->px + i]);
			ds = e <= ds ? ds : (isnan(e) ? INFINITY : e);
		}
		meta += a[4 * s->px] != b[4 * s->px] || a[4 * s->px + 1] != b[4 * s->px + 1];
		if (se > 0)
			psnr = fmin(psnr, 10.0 * log10(255.0 * 255.0 * nv / se));
	}
	snprintf(msg, n, "%.1fdB/%.2g", psnr, ds);
	return psnr >= 40.0 && ds < 1e-3 && outside == 0 && meta == 0;
}
