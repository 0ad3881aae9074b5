/*
 * GrabCut seeds for a flat-garment photo: the paper initialises the
 * background from the pixels on the image border. Here the border strip is
 * certain background, and what can be reached from it through pixels that
 * look like the border (colour within the border's own spread, no edge) is
 * probable background; everything else is probable garment. The thresholds
 * come from the border's statistics, not fixed levels, so a white shirt on a
 * white table still has its outline: its edge and shading stop the flood.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "segment/segment_impl.h"

/* Spread floors: JPEG and synthetic backgrounds can be flatter than any
 * garment edge, and a spread of 0 would make every pixel an outlier. */
#define MIN_SPREAD 1.0
#define MIN_EDGE   3.0
/* How many spreads from the border's colour still count as border-like. */
#define K_COLOUR 4.0
#define K_EDGE   4.0
/* Fewer pixels unlike the border than this is no garment. */
#define MIN_GARMENT_PX 64

static int cmp_float(const void *a, const void *b)
{
	float x = *(const float *)a, y = *(const float *)b;
	return x < y ? -1 : x > y;
}

static float median(float *v, size_t n)
{
	qsort(v, n, sizeof(*v), cmp_float);
	return v[n / 2];
}

static int on_border(int x, int y, int w, int h, int b)
{
	return x < b || y < b || x >= w - b || y >= h - b;
}

enum rx_status rx_segment_seed_photo(struct rx_ctx *ctx, const struct rx_image *rgb,
                                     struct rx_image *labels)
{
	const int w = rgb->width, h = rgb->height;
	int b = (w < h ? w : h) / 100;
	struct rx_image grad = {0}, like = {0}, fg = {0}, bg = {0}, sm = {0};
	int band;
	float *v = NULL, med[3], spread[3], edge;
	size_t nb = 0, cap;
	enum rx_status st;

	b = b < 2 ? 2 : b;
	cap = 2 * (size_t)b * ((size_t)w + (size_t)h);
	/* Colour is compared on a blurred copy: the sensor or JPEG noise
	 * averages out, the border's spread shrinks, and cloth a few levels off
	 * the background colour (white on cream) no longer passes for it. */
	st = rx_cv_gradient(ctx, rgb, &grad);
	if (st == RX_OK)
		st = rx_cv_blur(ctx, rgb, 5, &sm);
	if (st == RX_OK)
		st = rx_image_alloc(ctx, &like, w, h, 1, RX_PIX_U8);
	if (st != RX_OK)
		goto out;
	v = rx_alloc_array(cap, sizeof(*v));
	if (!v) {
		st = rx_error(ctx, RX_ERR_NOMEM, "photo seeds: out of memory");
		goto out;
	}
	/* Robust border statistics: median and 1.4826 × median absolute
	 * deviation per channel, so a shadow or a sleeve touching the border
	 * does not widen them much. */
	for (int c = 0; c < 3; c++) {
		nb = 0;
		for (int y = 0; y < h; y++)
			for (int x = 0; x < w; x++)
				if (on_border(x, y, w, h, b) && nb < cap)
					v[nb++] = rx_image_u8(&sm, x, y)[c];
		med[c] = median(v, nb);
		for (size_t i = 0; i < nb; i++)
			v[i] = fabsf(v[i] - med[c]);
		spread[c] = fmaxf(1.4826f * median(v, nb), MIN_SPREAD);
	}
	nb = 0;
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++)
			if (on_border(x, y, w, h, b) && nb < cap)
				v[nb++] = *rx_image_f32(&grad, x, y);
	edge = fmaxf(K_EDGE * median(v, nb), MIN_EDGE);
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++) {
			const uint8_t *p = rx_image_u8(&sm, x, y);
			float d2 = 0;
			for (int c = 0; c < 3; c++)
				d2 += (p[c] - med[c]) * (p[c] - med[c]) / (spread[c] * spread[c]);
			int ok = *rx_image_f32(&grad, x, y) < edge && d2 < K_COLOUR * K_COLOUR;
			*rx_image_u8(&like, x, y) = ok || on_border(x, y, w, h, b) ? 255 : 0;
		}
	st = rx_cv_mask_keep_border_connected(ctx, &like);
	if (st != RX_OK)
		goto out;
	nb = 0;
	for (size_t i = 0; i < (size_t)w * (size_t)h; i++)
		nb += ((uint8_t *)like.data)[i] == 0;
	if (nb < MIN_GARMENT_PX) {
		st = rx_error(
		        ctx, RX_ERR_FORMAT,
		        "garment photo: nothing stands out from the border's colour (%zu pixels): "
		        "no garment found",
		        nb);
		goto out;
	}
	/* The flood's outline is already close to the garment's: GrabCut
	 * decides a band round it, and well inside either side is certain.
	 * Left free everywhere, it would trade a low-contrast white-on-white
	 * edge for the stronger grid or print edges just inside the garment. */
	st = rx_image_alloc(ctx, &fg, w, h, 1, RX_PIX_U8);
	if (st == RX_OK)
		st = rx_image_alloc(ctx, &bg, w, h, 1, RX_PIX_U8);
	if (st != RX_OK)
		goto out;
	for (size_t i = 0; i < (size_t)w * (size_t)h; i++) {
		((uint8_t *)fg.data)[i] = ((uint8_t *)like.data)[i] ? 0 : 255;
		((uint8_t *)bg.data)[i] = ((uint8_t *)like.data)[i];
	}
	band = (w < h ? w : h) / 100;
	band = band < 3 ? 3 : band;
	st = rx_cv_mask_morph(ctx, &bg, 0, 2 * band + 1);
	if (st == RX_OK)
		st = rx_cv_mask_morph(ctx, &fg, 0, 2 * band + 1);
	if (st != RX_OK)
		goto out;
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++) {
			uint8_t *l = rx_image_u8(labels, x, y);
			if (on_border(x, y, w, h, b) || *rx_image_u8(&bg, x, y))
				*l = RX_CV_GC_BGD;
			else if (*rx_image_u8(&fg, x, y))
				*l = RX_CV_GC_FGD;
			else
				*l = *rx_image_u8(&like, x, y) ? RX_CV_GC_PR_BGD : RX_CV_GC_PR_FGD;
		}
out:
	free(v);
	rx_image_free(&grad);
	rx_image_free(&like);
	rx_image_free(&fg);
	rx_image_free(&bg);
	rx_image_free(&sm);
	return st;
}
