/* Masked Gaussian smoothing: the interface (argument checks, taps, choice of
 * implementation) and the CPU reference. */
#ifndef __clang__ /* -O2's cost model vectorises no loop of unknown length */
#pragma GCC optimize("O3")
#endif
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/registry.h"
#include "mesh/smooth_impl.h"

/* m(i) of the header: in the mask and, for U16 depth, a reading. */
static inline int is_valid(const struct rx_smooth_job *j, size_t i)
{
	if (j->mask && !j->mask[i])
		return 0;
	if (j->src_u16 && ((const uint16_t *)j->src)[i] == 0)
		return 0;
	return 1;
}

static inline double sample(const struct rx_smooth_job *j, size_t i)
{
	return j->src_u16 ? (double)((const uint16_t *)j->src)[i]
	                  : (double)((const float *)j->src)[i];
}

static enum rx_status cpu_init(struct rx_smooth *s)
{
	(void)s;
	return RX_OK;
}

/* n[x] += g·a[x], d[x] += g·b[x]: one tap over a row (the arrays apart). */
static void taps(double *restrict n, double *restrict d, const double *restrict a,
                 const double *restrict b, size_t len, double g)
{
	for (size_t x = 0; x < len; x++) {
		n[x] += g * a[x];
		d[x] += g * b[x];
	}
}

/* Two separable passes in double: rows into num/den, then columns. Each
 * runs tap by tap over a whole row, so the loops are branch-free and
 * vectorise; every pixel still adds its taps in window order. An invalid
 * sample adds g·0 = +0 where the per-pixel loop skipped it: the same bits,
 * since a sum that starts at +0 is never −0. The masked-off outputs are
 * computed (0/0 at worst) and then replaced by 0. */
static enum rx_status cpu_run(struct rx_smooth *s, const struct rx_smooth_job *j)
{
	const size_t w = (size_t)j->width, h = (size_t)j->height;
	const size_t r = (size_t)j->radius;
	double *num, *den, *val, *in, *an, *ad;
	enum rx_status st = RX_OK;

	num = rx_alloc_array(w * h, sizeof(*num));
	den = rx_alloc_array(w * h, sizeof(*den));
	val = rx_alloc_array(4 * w, sizeof(*val)); /* a row's samples, its 0/1, two sums */
	if (!num || !den || !val) {
		st = rx_error(s->ctx, RX_ERR_NOMEM, "smooth %zux%zu: out of memory", w, h);
		goto done;
	}
	in = val + w;
	an = in + w;
	ad = an + w;
	for (size_t y = 0; y < h; y++) {
		double *n = num + y * w, *d = den + y * w;
		for (size_t x = 0; x < w; x++) {
			const int ok = is_valid(j, y * w + x);
			val[x] = ok ? sample(j, y * w + x) : 0.0;
			in[x] = ok ? 1.0 : 0.0;
			n[x] = d[x] = 0.0;
		}
		/* Tap t (offset k = t − r) adds sample x + k to the pixels x
		 * that have it: from lo on, with samples from `from` on (one of
		 * the two is 0). */
		for (size_t t = 0; t <= 2 * r; t++) {
			const double g = j->weights[t < r ? r - t : t - r];
			const size_t lo = t < r ? r - t : 0, from = t < r ? 0 : t - r;
			if (w > lo + from)
				taps(n + lo, d + lo, val + from, in + from, w - lo - from, g);
		}
	}
	for (size_t y = 0; y < h; y++) {
		const size_t lo = y >= r ? y - r : 0, hi = y + r < h ? y + r : h - 1;
		float *o = j->out + y * w;
		for (size_t x = 0; x < w; x++)
			an[x] = ad[x] = 0.0;
		for (size_t yy = lo; yy <= hi; yy++) {
			const double g = j->weights[yy > y ? yy - y : y - yy];
			const double *n = num + yy * w, *d = den + yy * w;
			taps(an, ad, n, d, w, g);
		}
		/* d >= g(0)^2 = 1 where p itself is valid. */
		for (size_t x = 0; x < w; x++)
			o[x] = is_valid(j, y * w + x) ? (float)(an[x] / ad[x]) : 0.0f;
	}
done:
	free(num);
	free(den);
	free(val);
	return st;
}

static void cpu_fini(struct rx_smooth *s)
{
	(void)s;
}

static const struct rx_smooth_ops cpu_ops = {"cpu", cpu_init, cpu_run, cpu_fini};

static const struct rx_impl_entry impls[] = {
        {"cpu", RX_IMPL_CPU, NULL, &cpu_ops},
        {"opencl", RX_IMPL_OPENCL, rx_registry_opencl, &rx_smooth_cl_ops},
        {"vulkan", RX_IMPL_VULKAN, rx_registry_vulkan, &rx_smooth_vk_ops},
};
const struct rx_registry rx_smooth_registry = {"smooth", impls, sizeof(impls) / sizeof(impls[0])};

enum rx_status rx_smooth_create(struct rx_ctx *ctx, enum rx_impl impl, struct rx_smooth **out)
{
	const struct rx_impl_entry *e;
	struct rx_smooth *s;
	enum rx_status st;

	if (!ctx || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_smooth_create: NULL argument");
	*out = NULL;
	if ((st = rx_registry_find_impl(ctx, &rx_smooth_registry, impl, &e)) != RX_OK)
		return st;
	s = rx_alloc_array(1, sizeof(*s));
	if (!s)
		return rx_error(ctx, RX_ERR_NOMEM, "smooth: out of memory");
	s->ctx = ctx;
	s->ops = e->ops;
	if ((st = s->ops->init(s)) != RX_OK) {
		rx_smooth_destroy(s);
		return st;
	}
	*out = s;
	return RX_OK;
}

static enum rx_status check_args(struct rx_ctx *ctx, const struct rx_image *src,
                                 const struct rx_image *mask, float sigma,
                                 const struct rx_image *out)
{
	if (!src || !src->data || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "smooth: NULL source or output image");
	if (out == src || out == mask)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "smooth: the output image must not be an input");
	if (src->width <= 0 || src->height <= 0 || src->width > RX_IMAGE_MAX_SIDE ||
	    src->height > RX_IMAGE_MAX_SIDE)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "smooth: source size %dx%d: sides 1..%d",
		                src->width, src->height, RX_IMAGE_MAX_SIDE);
	if (src->channels != 1)
		return rx_error(ctx, RX_ERR_UNSUPPORTED,
		                "smooth: source has %d channels; smoothing takes 1", src->channels);
	if (src->type != RX_PIX_U16 && src->type != RX_PIX_F32)
		return rx_error(ctx, RX_ERR_UNSUPPORTED,
		                "smooth: source samples must be U16 or F32 (type %d)",
		                (int)src->type);
	if (mask) {
		if (!mask->data)
			return rx_error(ctx, RX_ERR_INVALID_ARG, "smooth: mask has no pixels");
		if (mask->width != src->width || mask->height != src->height)
			return rx_error(ctx, RX_ERR_INVALID_ARG,
			                "smooth: mask is %dx%d, source %dx%d: sizes must match",
			                mask->width, mask->height, src->width, src->height);
		if (mask->channels != 1 || mask->type != RX_PIX_U8)
			return rx_error(ctx, RX_ERR_UNSUPPORTED,
			                "smooth: mask must be U8 with 1 channel (type %d, %d "
			                "channels)",
			                (int)mask->type, mask->channels);
	}
	if (!(sigma > 0.0f)) /* also NaN */
		return rx_error(ctx, RX_ERR_INVALID_ARG, "smooth: sigma %g: must be > 0",
		                (double)sigma);
	if (sigma > RX_SMOOTH_SIGMA_MAX)
		return rx_error(ctx, RX_ERR_LIMIT, "smooth: sigma %g px: at most %g", (double)sigma,
		                (double)RX_SMOOTH_SIGMA_MAX);
	return RX_OK;
}

enum rx_status rx_smooth_masked(struct rx_smooth *s, const struct rx_image *src,
                                const struct rx_image *mask, float sigma_px, struct rx_image *out)
{
	double w[RX_SMOOTH_MAX_RADIUS + 1];
	float wf[RX_SMOOTH_MAX_RADIUS + 1];
	struct rx_smooth_job job;
	enum rx_status st;

	if (!s)
		return RX_ERR_INVALID_ARG;
	if ((st = check_args(s->ctx, src, mask, sigma_px, out)) != RX_OK) {
		if (out && out != src && out != mask)
			memset(out, 0, sizeof(*out));
		return st;
	}
	memset(&job, 0, sizeof(job));
	job.width = src->width;
	job.height = src->height;
	job.src_u16 = src->type == RX_PIX_U16;
	job.src = src->data;
	job.mask = mask ? mask->data : NULL;
	job.radius = (int)ceil(3.0 * (double)sigma_px);
	if (job.radius > RX_SMOOTH_MAX_RADIUS)
		job.radius = RX_SMOOTH_MAX_RADIUS;
	/* Unnormalised taps (g(0) = 1): the normalisation cancels in the ratio. */
	for (int k = 0; k <= job.radius; k++) {
		w[k] = exp(-(double)k * k / (2.0 * (double)sigma_px * (double)sigma_px));
		wf[k] = (float)w[k];
	}
	job.weights = w;
	job.weights_f = wf;
	if ((st = rx_image_alloc(s->ctx, out, src->width, src->height, 1, RX_PIX_F32)) != RX_OK)
		return st;
	job.out = out->data;
	if ((st = s->ops->run(s, &job)) != RX_OK)
		rx_image_free(out);
	return st;
}

const char *rx_smooth_name(const struct rx_smooth *s)
{
	return s ? s->ops->name : "none";
}

void rx_smooth_destroy(struct rx_smooth *s)
{
	if (!s)
		return;
	s->ops->fini(s);
	free(s);
}
