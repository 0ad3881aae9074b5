#include <stdlib.h>
#include <string.h>

#include "core/image.h"

enum rx_status rx_image_alloc(struct rx_ctx *ctx, struct rx_image *img, int width, int height,
                              int channels, enum rx_pixtype type)
{
	size_t n;

	memset(img, 0, sizeof(*img));
	if (width <= 0 || height <= 0 || width > RX_IMAGE_MAX_SIDE || height > RX_IMAGE_MAX_SIDE)
		return rx_error(ctx, RX_ERR_LIMIT,
		                "image size %dx%d: each side must be 1..%d (RX_IMAGE_MAX_SIDE)",
		                width, height, RX_IMAGE_MAX_SIDE);
	if ((size_t)width * (size_t)height > RX_IMAGE_MAX_PIXELS)
		return rx_error(ctx, RX_ERR_LIMIT,
		                "image size %dx%d: more than RX_IMAGE_MAX_PIXELS (%u) pixels",
		                width, height, RX_IMAGE_MAX_PIXELS);
	if (channels < 1 || channels > 4)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "image channels %d: must be 1..4",
		                channels);
	if (type != RX_PIX_U8 && type != RX_PIX_U16 && type != RX_PIX_F32)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "image sample type %d unknown", (int)type);
	if (rx_mul_size((size_t)width, (size_t)height, &n) || rx_mul_size(n, (size_t)channels, &n))
		return rx_error(ctx, RX_ERR_LIMIT, "image %dx%dx%d: size overflows", width, height,
		                channels);
	img->data = rx_alloc_array(n, (size_t)type);
	if (!img->data)
		return rx_error(ctx, RX_ERR_NOMEM, "image %dx%dx%d: out of memory", width, height,
		                channels);
	img->width = width;
	img->height = height;
	img->channels = channels;
	img->type = type;
	return RX_OK;
}

void rx_image_free(struct rx_image *img)
{
	if (!img)
		return;
	free(img->data);
	memset(img, 0, sizeof(*img));
}

size_t rx_image_bytes(const struct rx_image *img)
{
	return (size_t)img->width * (size_t)img->height * (size_t)img->channels * (size_t)img->type;
}
