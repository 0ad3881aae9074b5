/*
 * Images in memory: a width × height grid of pixels with 1–4 interleaved
 * channels of one sample type, rows packed (no padding).
 */
#ifndef RX_CORE_IMAGE_H
#define RX_CORE_IMAGE_H

#include "core/limits.h"
#include "core/rx.h"

enum rx_pixtype {
	RX_PIX_U8 = 1,  /* uint8_t samples */
	RX_PIX_U16 = 2, /* uint16_t samples */
	RX_PIX_F32 = 4, /* float samples */
};

/* RX_IMAGE_MAX_SIDE, RX_IMAGE_MAX_PIXELS: core/limits.h. */

struct rx_image {
	int width, height;
	int channels;         /* 1..4 */
	enum rx_pixtype type; /* its value is the sample size in bytes */
	void *data;           /* owned by the image; NULL for an absent image */
};

/* Allocates zeroed pixels; img->data is owned and freed by rx_image_free. */
enum rx_status rx_image_alloc(struct rx_ctx *ctx, struct rx_image *img, int width, int height,
                              int channels, enum rx_pixtype type);
void rx_image_free(struct rx_image *img); /* frees data and zeroes the struct */
/* Total bytes of pixel data. */
size_t rx_image_bytes(const struct rx_image *img);

/* img as PNG in a malloc'ed buffer (*buf, the caller frees): U8 or U16
 * samples, 1, 3 or 4 channels (grey, RGB, RGBA in memory); png.c. The same
 * pixels give the same bytes (run's and serve's files are compared). */
enum rx_status rx_png_encode(struct rx_ctx *ctx, const struct rx_image *img, void **buf,
                             size_t *len);

static inline uint8_t *rx_image_u8(const struct rx_image *img, int x, int y)
{
	return (uint8_t *)img->data +
	       ((size_t)y * (size_t)img->width + (size_t)x) * (size_t)img->channels;
}
static inline uint16_t *rx_image_u16(const struct rx_image *img, int x, int y)
{
	return (uint16_t *)img->data +
	       ((size_t)y * (size_t)img->width + (size_t)x) * (size_t)img->channels;
}
static inline float *rx_image_f32(const struct rx_image *img, int x, int y)
{
	return (float *)img->data +
	       ((size_t)y * (size_t)img->width + (size_t)x) * (size_t)img->channels;
}

/* For every pixel of seeds (U8 × 1, non-zero = seed) the index y·width + x of
 * the nearest seed pixel in Euclidean distance, into nearest (caller-owned,
 * width × height). RX_ERR_INVALID_ARG when there is no seed. */
enum rx_status rx_image_nearest_set(struct rx_ctx *ctx, const struct rx_image *seeds,
                                    int32_t *nearest);

#endif
