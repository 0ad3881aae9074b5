/* The renderer's interface (render/render.h): argument checks, the mip
 * pyramid, the shading input (smoothing, median), and the composite, which
 * every implementation shares so "outside the mask is untouched" holds by
 * construction. */
#include <stdlib.h>
#include <string.h>

#include "core/registry.h"
#include "core/select.h"
#include "render/render_impl.h"

void rx_render_defaults(struct rx_render_params *p)
{
	p->ir_sigma_px = 2.0f;
	p->depth_sigma_px = 2.5f;
	p->gain = 0.9f;
	p->gamma = 0.5f;
	p->shade_min = 0.2f;
	p->shade_max = 2.0f;
	p->ambient = 0.3f;
}

static const struct rx_impl_entry impls[] = {
        {"cpu", RX_IMPL_CPU, NULL, &rx_render_cpu_ops},
        {"vulkan", RX_IMPL_VULKAN, rx_registry_vulkan, &rx_render_vk_ops},
};
const struct rx_registry rx_render_registry = {"render", impls, sizeof(impls) / sizeof(impls[0])};

enum rx_status rx_render_create(struct rx_ctx *ctx, enum rx_impl impl, struct rx_render **out)
{
	const struct rx_impl_entry *e;
	struct rx_render *r;
	enum rx_status st;

	if (!ctx || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_render_create: NULL argument");
	*out = NULL;
	if ((st = rx_registry_find_impl(ctx, &rx_render_registry, impl, &e)) != RX_OK)
		return st;
	r = rx_alloc_array(1, sizeof(*r));
	if (!r)
		return rx_error(ctx, RX_ERR_NOMEM, "render: out of memory");
	r->ctx = ctx;
	r->impl = impl;
	r->ops = e->ops;
	if ((st = rx_smooth_create(ctx, impl, &r->smooth)) != RX_OK)
		goto fail;
	if ((st = r->ops->init(r)) != RX_OK)
		goto fail;
	*out = r;
	return RX_OK;
fail:
	rx_render_destroy(r);
	return st;
}

static uint32_t rgba(unsigned r, unsigned g, unsigned b)
{
	return r | g << 8 | b << 16 | 0xffu << 24;
}

/* The pyramid of render_impl.h; level 0 from the RGB photo. */
static enum rx_status build_pyramid(struct rx_ctx *ctx, const struct rx_image *photo,
                                    struct rx_render_tex *t)
{
	uint32_t w = (uint32_t)photo->width, h = (uint32_t)photo->height;
	size_t n = 0;

	memset(t, 0, sizeof(*t));
	for (int l = 0; l < RX_RENDER_MAX_LEVELS; l++) {
		t->off[l] = (uint32_t)n;
		t->w[l] = w;
		t->h[l] = h;
		n += (size_t)w * h;
		t->n_levels = l + 1;
		if (w == 1 && h == 1)
			break;
		w = w > 1 ? w / 2 : 1;
		h = h > 1 ? h / 2 : 1;
	}
	t->texels = rx_alloc_array(n, sizeof(uint32_t));
	if (!t->texels)
		return rx_error(ctx, RX_ERR_NOMEM, "render: texture pyramid: out of memory");
	t->n_texels = n;
	for (uint32_t y = 0; y < t->h[0]; y++)
		for (uint32_t x = 0; x < t->w[0]; x++) {
			const uint8_t *p = rx_image_u8(photo, (int)x, (int)y);
			t->texels[(size_t)y * t->w[0] + x] = rgba(p[0], p[1], p[2]);
		}
	for (int l = 1; l < t->n_levels; l++) {
		const uint32_t *src = t->texels + t->off[l - 1];
		uint32_t *dst = t->texels + t->off[l], sw = t->w[l - 1], sh = t->h[l - 1];
		for (uint32_t y = 0; y < t->h[l]; y++)
			for (uint32_t x = 0; x < t->w[l]; x++) {
				uint32_t x0 = 2 * x, y0 = 2 * y;
				uint32_t x1 = x0 + 1 < sw ? x0 + 1 : x0,
				         y1 = y0 + 1 < sh ? y0 + 1 : y0;
				uint32_t q[4] = {src[y0 * sw + x0], src[y0 * sw + x1],
				                 src[y1 * sw + x0], src[y1 * sw + x1]};
				unsigned c[3];
				for (int k = 0; k < 3; k++)
					c[k] = ((q[0] >> 8 * k & 255) + (q[1] >> 8 * k & 255) +
					        (q[2] >> 8 * k & 255) + (q[3] >> 8 * k & 255) + 2) /
					       4;
				dst[y * t->w[l] + x] = rgba(c[0], c[1], c[2]);
			}
	}
	return RX_OK;
}

/* FNV-1a over the photo's size and pixels, eight bytes a step: a server
 * tries one garment on scene after scene, and the pyramid (and on Vulkan its
 * upload) is then made once, not once a try-on. */
static uint64_t photo_key(const struct rx_image *photo)
{
	const uint8_t *p = photo->data;
	size_t n = rx_image_bytes(photo), i = 0;
	uint64_t h = 1469598103934665603ull;

	h = (h ^ (uint64_t)photo->width) * 1099511628211ull;
	h = (h ^ (uint64_t)photo->height) * 1099511628211ull;
	for (; i + 8 <= n; i += 8) {
		uint64_t w;
		memcpy(&w, p + i, 8);
		h = (h ^ w) * 1099511628211ull;
	}
	for (; i < n; i++)
		h = (h ^ p[i]) * 1099511628211ull;
	return h ? h : 1;
}

enum rx_status rx_render_set_garment(struct rx_render *r, const struct rx_image *photo)
{
	struct rx_render_tex t;
	enum rx_status st;
	uint64_t key;

	if (!r)
		return RX_ERR_INVALID_ARG;
	if (!photo || !photo->data || photo->type != RX_PIX_U8 || photo->channels != 3 ||
	    photo->width < 1 || photo->height < 1)
		return rx_error(r->ctx, RX_ERR_INVALID_ARG, "render: garment photo must be RGB U8");
	if ((key = photo_key(photo)) == r->tex_key)
		return RX_OK; /* the same photo as the texture set now */
	if ((st = build_pyramid(r->ctx, photo, &t)) != RX_OK)
		return st;
	if ((st = r->ops->set_texture(r, &t)) != RX_OK) {
		free(t.texels);
		r->tex_key = 0; /* what the device holds is not known now */
		return st;
	}
	free(r->tex.texels);
	r->tex = t;
	r->tex_key = key;
	return RX_OK;
}

/* Median of the positive values of q at mask pixels (the mean of the two
 * middle ones for an even count); 0 when fewer than min_count. */
static enum rx_status median_of(struct rx_ctx *ctx, const float *q, const uint8_t *mask, size_t n,
                                size_t min_count, float *out)
{
	float *v = rx_alloc_array(n ? n : 1, sizeof(float));
	size_t k = 0;

	*out = 0.0f;
	if (!v)
		return rx_error(ctx, RX_ERR_NOMEM, "render: out of memory");
	for (size_t i = 0; i < n; i++)
		if (mask[i] && q[i] > 0.0f && isfinite(q[i]))
			v[k++] = q[i];
	if (k >= min_count && k > 0) {
		float hi = rx_select_kth_f32(v, k, k / 2), lo = hi;
		if (k % 2 == 0) { /* the largest of v[0..k/2) */
			lo = v[0];
			for (size_t i = 1; i < k / 2; i++)
				lo = v[i] > lo ? v[i] : lo;
		}
		*out = 0.5f * (lo + hi);
	}
	free(v);
	return RX_OK;
}

static enum rx_status check_frame(struct rx_ctx *ctx, const struct rx_scene *s,
                                  const struct rx_render_mesh *m, const struct rx_render_params *p)
{
	const int w = s->width, h = s->height;

	if (s->width < 1 || s->height < 1 || s->width > RX_IMAGE_MAX_SIDE ||
	    s->height > RX_IMAGE_MAX_SIDE)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "render: scene size %dx%d", w, h);
	if (!s->color.data || s->color.width != w || s->color.height != h ||
	    s->color.channels != 3 || s->color.type != RX_PIX_U8)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "render: scene colour must be RGB U8 %dx%d", w, h);
	if (!s->mask.data || s->mask.width != w || s->mask.height != h || s->mask.channels != 1 ||
	    s->mask.type != RX_PIX_U8)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "render: the scene needs a garment mask (U8 %dx%d)", w, h);
	if (!s->depth.data || s->depth.width != w || s->depth.height != h ||
	    s->depth.channels != 1 || s->depth.type != RX_PIX_U16)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "render: scene depth must be U16 %dx%d", w,
		                h);
	if (s->ir.data && (s->ir.width != w || s->ir.height != h || s->ir.channels != 1 ||
	                   s->ir.type != RX_PIX_U16))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "render: scene IR must be U16 %dx%d", w,
		                h);
	if (!(s->intrinsics.fx > 0) || !(s->intrinsics.fy > 0) || !isfinite(s->intrinsics.cx) ||
	    !isfinite(s->intrinsics.cy) || !(s->depth_unit_m > 0))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "render: bad intrinsics or depth unit");
	if (!m || (m->n_triangles && (!m->tri || !m->xyz || !m->uv)))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "render: NULL mesh arrays");
	if (m->n_triangles > RX_RENDER_MAX_TRIANGLES)
		return rx_error(ctx, RX_ERR_LIMIT, "render: %zu triangles: at most %u",
		                m->n_triangles, RX_RENDER_MAX_TRIANGLES);
	if (m->n_vertices > UINT32_MAX)
		return rx_error(ctx, RX_ERR_LIMIT, "render: %zu vertices", m->n_vertices);
	if (!(p->gain > 0) || !isfinite(p->gain) || !(p->gamma > 0) || !isfinite(p->gamma) ||
	    !(p->shade_min >= 0) || !(p->shade_max >= p->shade_min) || !isfinite(p->shade_max) ||
	    !(p->ambient >= 0 && p->ambient <= 1))
		return rx_error(
		        ctx, RX_ERR_INVALID_ARG,
		        "render: shading parameters out of range (gain, gamma > 0, 0 <= min "
		        "<= max, ambient in [0, 1])");
	return RX_OK;
}

/* Step 1's input: smoothed IR and its median, or smoothed depth in metres. */
static enum rx_status shading_input(struct rx_render *r, const struct rx_scene *s,
                                    const struct rx_render_params *p, struct rx_image *q,
                                    struct rx_render_job *j)
{
	const size_t n = (size_t)s->width * (size_t)s->height;
	const uint8_t *mask = s->mask.data;
	size_t in_mask = 0;
	enum rx_status st;

	for (size_t i = 0; i < n; i++)
		in_mask += mask[i] != 0;
	j->mode = RX_RENDER_SHADE_LAMBERT;
	j->median = 0.0f;
	if (s->ir.data) {
		size_t need = (size_t)ceil(RX_RENDER_MIN_IR_FRAC * (double)in_mask);
		if ((st = rx_smooth_masked(r->smooth, &s->ir, &s->mask, p->ir_sigma_px, q)) !=
		    RX_OK)
			return st;
		if ((st = median_of(r->ctx, q->data, mask, n, need ? need : 1, &j->median)) !=
		    RX_OK)
			return st;
		if (j->median > 0.0f) {
			j->mode = RX_RENDER_SHADE_IR;
			j->q = q->data;
			return RX_OK;
		}
		rx_image_free(q);
	}
	if ((st = rx_smooth_masked(r->smooth, &s->depth, &s->mask, p->depth_sigma_px, q)) != RX_OK)
		return st;
	for (size_t i = 0; i < n; i++)
		((float *)q->data)[i] *= (float)s->depth_unit_m;
	j->q = q->data;
	return RX_OK;
}

/* The garment's box: every pixel the frame's result depends on is a mask
 * pixel or reads only mask pixels (smoothing, normals, the composite's
 * fill), so the device work is done on this crop alone: about a tenth of a
 * 512x424 frame for a person at 1.5-2 m. */
struct box {
	int x0, y0, w, h;
};

static struct box mask_box(const struct rx_image *m)
{
	int x0 = m->width, y0 = m->height, x1 = -1, y1 = -1;
	struct box b;

	for (int y = 0; y < m->height; y++)
		for (int x = 0; x < m->width; x++)
			if (*rx_image_u8(m, x, y)) {
				x0 = x < x0 ? x : x0;
				x1 = x > x1 ? x : x1;
				y0 = y < y0 ? y : y0;
				y1 = y > y1 ? y : y1;
			}
	b.x0 = x1 < 0 ? 0 : x0;
	b.y0 = y1 < 0 ? 0 : y0;
	b.w = x1 < 0 ? 0 : x1 - x0 + 1;
	b.h = y1 < 0 ? 0 : y1 - y0 + 1;
	return b;
}

/* dst = src's box b (dst empty when src has no pixels). */
static enum rx_status crop(struct rx_ctx *ctx, const struct rx_image *src, struct box b,
                           struct rx_image *dst)
{
	enum rx_status st;
	size_t px = (size_t)src->channels * (size_t)src->type;

	memset(dst, 0, sizeof(*dst));
	if (!src->data)
		return RX_OK;
	if ((st = rx_image_alloc(ctx, dst, b.w, b.h, src->channels, src->type)) != RX_OK)
		return st;
	for (int y = 0; y < b.h; y++)
		memcpy((uint8_t *)dst->data + (size_t)y * b.w * px,
		       (const uint8_t *)src->data + ((size_t)(b.y0 + y) * src->width + b.x0) * px,
		       (size_t)b.w * px);
	return RX_OK;
}

/* Step 4 of render.h into out (a copy of the colour frame); px is the
 * render of box b. */
static void composite(const struct rx_scene *s, struct box b, const uint32_t *px,
                      struct rx_image *out, struct rx_render_info *info)
{
	const int w = s->width, h = s->height;
	const uint8_t *m = s->mask.data;

	for (int y = b.y0; y < b.y0 + b.h; y++)
		for (int x = b.x0; x < b.x0 + b.w; x++) {
			size_t i = (size_t)y * w + x, pi = (size_t)(y - b.y0) * b.w + (x - b.x0);
			unsigned sum[3] = {0, 0, 0}, cnt = 0, c[3];
			int edge = 0;
			if (!m[i])
				continue;
			if (px[pi] >> 24) {
				cnt = 1;
				for (int k = 0; k < 3; k++)
					sum[k] = px[pi] >> 8 * k & 255;
				info->pixels_drawn++;
			} else {
				/* Mask neighbours lie inside the box. */
				for (int dy = -1; dy <= 1; dy++)
					for (int dx = -1; dx <= 1; dx++) {
						int xx = x + dx, yy = y + dy;
						if (xx < 0 || yy < 0 || xx >= w || yy >= h ||
						    !m[(size_t)yy * w + xx])
							continue;
						uint32_t v =
						        px[(size_t)(yy - b.y0) * b.w + (xx - b.x0)];
						if (!(v >> 24))
							continue;
						for (int ch = 0; ch < 3; ch++)
							sum[ch] += v >> 8 * ch & 255;
						cnt++;
					}
				if (!cnt)
					continue; /* nothing rendered near: keep the frame */
				info->pixels_filled++;
			}
			edge = (x > 0 && !m[i - 1]) || (x < w - 1 && !m[i + 1]) ||
			       (y > 0 && !m[i - (size_t)w]) || (y < h - 1 && !m[i + (size_t)w]);
			uint8_t *o = rx_image_u8(out, x, y);
			for (int k = 0; k < 3; k++) {
				c[k] = (sum[k] + cnt / 2) / cnt;
				o[k] = (uint8_t)(edge ? (c[k] + o[k] + 1) / 2 : c[k]);
			}
		}
}

/* The caller's shading map: S of the box, elsewhere what a pixel without
 * shading input gets inside it (1, clamped). */
static void place_shade(const float *src, struct box b, const struct rx_render_params *p,
                        struct rx_image *dst)
{
	float *d = dst->data, one = fminf(fmaxf(1.0f, p->shade_min), p->shade_max);

	for (size_t i = 0; i < (size_t)dst->width * dst->height; i++)
		d[i] = one;
	for (int y = 0; y < b.h; y++)
		memcpy(d + (size_t)(b.y0 + y) * dst->width + b.x0, src + (size_t)y * b.w,
		       (size_t)b.w * sizeof(float));
}

enum rx_status rx_render_frame(struct rx_render *r, const struct rx_scene *scene,
                               const struct rx_render_mesh *mesh,
                               const struct rx_render_params *params, struct rx_image *out,
                               struct rx_image *shade, struct rx_render_info *info)
{
	struct rx_render_params defaults;
	struct rx_render_info inf;
	struct rx_render_job j;
	struct rx_scene cs; /* the box of the scene: ir, depth, mask */
	struct rx_image q = {0}, sh = {0};
	uint32_t *px = NULL;
	enum rx_status st;
	struct box b;

	memset(&cs, 0, sizeof(cs));
	if (!r)
		return RX_ERR_INVALID_ARG;
	if (out)
		memset(out, 0, sizeof(*out));
	if (shade)
		memset(shade, 0, sizeof(*shade));
	if (!scene || !out || out == shade)
		return rx_error(r->ctx, RX_ERR_INVALID_ARG, "render: NULL scene or output");
	if (!r->tex.texels)
		return rx_error(r->ctx, RX_ERR_INVALID_ARG, "render: no garment photo set");
	rx_render_defaults(&defaults);
	if (!params)
		params = &defaults;
	if ((st = check_frame(r->ctx, scene, mesh, params)) != RX_OK)
		return st;
	memset(&j, 0, sizeof(j));
	memset(&inf, 0, sizeof(inf));
	b = mask_box(&scene->mask);
	if ((st = rx_image_alloc(r->ctx, out, scene->width, scene->height, 3, RX_PIX_U8)) != RX_OK)
		goto done;
	memcpy(out->data, scene->color.data, rx_image_bytes(out));
	if (shade && (st = rx_image_alloc(r->ctx, shade, scene->width, scene->height, 1,
	                                  RX_PIX_F32)) != RX_OK)
		goto done;
	inf.shading = scene->ir.data ? RX_RENDER_SHADE_IR : RX_RENDER_SHADE_LAMBERT;
	if (b.w == 0) { /* no garment: nothing to render */
		if (shade)
			place_shade(NULL, b, params, shade);
		goto done;
	}
	cs = *scene;
	cs.width = b.w;
	cs.height = b.h;
	if ((st = crop(r->ctx, &scene->ir, b, &cs.ir)) != RX_OK ||
	    (st = crop(r->ctx, &scene->depth, b, &cs.depth)) != RX_OK ||
	    (st = crop(r->ctx, &scene->mask, b, &cs.mask)) != RX_OK)
		goto done;
	j.width = b.w;
	j.height = b.h;
	j.fx = (float)scene->intrinsics.fx;
	j.fy = (float)scene->intrinsics.fy;
	j.cx = (float)(scene->intrinsics.cx - b.x0);
	j.cy = (float)(scene->intrinsics.cy - b.y0);
	j.mesh = mesh;
	j.p = *params;
	j.tex = &r->tex;
	if ((st = shading_input(r, &cs, params, &q, &j)) != RX_OK)
		goto done;
	if ((st = rx_image_alloc(r->ctx, &sh, b.w, b.h, 1, RX_PIX_F32)) != RX_OK)
		goto done;
	if (!(px = rx_alloc_array((size_t)b.w * b.h, sizeof(uint32_t)))) {
		st = rx_error(r->ctx, RX_ERR_NOMEM, "render: out of memory");
		goto done;
	}
	j.shade = sh.data;
	j.rgba = px;
	if ((st = r->ops->run(r, &j)) != RX_OK)
		goto done;
	composite(scene, b, px, out, &inf);
	if (shade)
		place_shade(sh.data, b, params, shade);
	inf.shading = j.mode;
	inf.ir_median = j.mode == RX_RENDER_SHADE_IR ? j.median : 0.0;
	inf.triangles_dropped = j.dropped;
done:
	if (st == RX_OK && info)
		*info = inf;
	if (st != RX_OK) {
		rx_image_free(out);
		if (shade)
			rx_image_free(shade);
	}
	free(px);
	rx_image_free(&q);
	rx_image_free(&sh);
	rx_image_free(&cs.ir);
	rx_image_free(&cs.depth);
	rx_image_free(&cs.mask);
	return st;
}

struct rx_ctx *rx_render_ctx(const struct rx_render *r)
{
	return r ? r->ctx : NULL;
}

const char *rx_render_name(const struct rx_render *r)
{
	return r ? r->ops->name : "none";
}

void rx_render_destroy(struct rx_render *r)
{
	if (!r)
		return;
	r->ops->fini(r);
	rx_smooth_destroy(r->smooth);
	free(r->tex.texels);
	free(r);
}
