/* Masked Gaussian smoothing: the interface (argument checks, taps, choice of
 * implementation) and the CPU reference. */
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

/* Two separable passes in double: rows into num/den, then columns. */
static enum rx_status cpu_run(struct rx_smooth *s, const struct rx_smooth_job *j)
{
	const size_t w = (size_t)j->width, h = (size_t)j->height;
	const int r = j->radius;
	double *num, *den;
	enum rx_status st = RX_OK;

	num = rx_alloc_array(w * h, sizeof(*num));
	den = rx_alloc_array(w * h, sizeof(*den));
	if (!num || !den) {
		st = rx_error(s->ctx, RX_ERR_NOMEM, "smooth %zux%zu: out of memory", w, h);
		goto done;
	}
	for (size_t y = 0; y < h; y++) {
		for (size_t x = 0; x < w; x++) {
			size_t lo = x >= (size_t)r ? x - (size_t)r : 0;
			size_t hi = x + (size_t)r < w ? x + (size_t)r : w - 1;
			double n = 0, d = 0;
			for (size_t xx = lo; xx <= hi; xx++) {
				size_t i = y * w + xx;
				double g = j->weights[xx > x ? xx - x : x - xx];
				if (!is_valid(j, i))
					continue;
				n += g * sample(j, i);
				d += g;
			}
			num[y * w + x] = n;
			den[y * w + x] = d;
		}
	}
	for (size_t y = 0; y < h; y++) {
		size_t lo = y >= (size_t)r ? y - (size_t)r : 0;
		size_t hi = y + (size_t)r < h ? y + (size_t)r : h - 1;
		for (size_t x = 0; x < w; x++) {
			double n = 0, d = 0;
			if (!is_valid(j, y * w + x)) {
				j->out[y * w + x] = 0.0f;
				continue;
			}
			for (size_t yy = lo; yy <= hi; yy++) {
				double g = j->weights[yy > y ? yy - y : y - yy];
				n += g * num[yy * w + x];
				d += g * den[yy * w + x];
			}
			/* d >= g(0)^2 = 1 here: p itself is valid. */
			j->out[y * w + x] = (float)(n / d);
		}
	}
done:
	free(num);
	free(den);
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
