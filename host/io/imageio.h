/*
 * Image files: PNG through OpenCV (core/cvwrap.h), PFM written and read here.
 * Readers allocate *out (free with rx_image_free); writers are atomic.
 */
#ifndef RX_IO_IMAGEIO_H
#define RX_IO_IMAGEIO_H

#include "core/image.h"

/* Reads a PNG or JPEG (recognised by signature; other formats OpenCV knows
 * are refused, RX_ERR_FORMAT); bit depth and channels as stored. The size the
 * file header declares is checked against RX_IMAGE_MAX_SIDE (RX_ERR_LIMIT)
 * before decoding, and the file against RX_IMAGE_FILE_MAX_BYTES. */
enum rx_status rx_png_read(struct rx_ctx *ctx, const char *path, struct rx_image *out);
/* The same on a file's bytes in memory (used by rx_png_read and the fuzzers). */
enum rx_status rx_png_decode(struct rx_ctx *ctx, const void *buf, size_t len, const char *what,
                             struct rx_image *out);
enum rx_status rx_png_write(struct rx_ctx *ctx, const char *path, const struct rx_image *img);

/* Portable float map: "PF" (3 channels) or "Pf" (1 channel), little-endian
 * (negative scale), rows stored bottom-up as the format defines; in memory
 * rows are top-down like every rx_image. */
enum rx_status rx_pfm_read(struct rx_ctx *ctx, const char *path, struct rx_image *out);
enum rx_status rx_pfm_write(struct rx_ctx *ctx, const char *path, const struct rx_image *img);
/* The same on memory buffers (used by the file functions and the fuzzers).
 * Reads both byte orders; the header is strict (docs/formats.md: one byte
 * of whitespace after the scale, finite non-zero scale, sides at most
 * RX_IMAGE_MAX_SIDE) and the data must be exactly w*h*c*4 bytes, checked
 * before allocating. Sample values are not checked (may be inf/NaN). */
enum rx_status rx_pfm_decode(struct rx_ctx *ctx, const void *buf, size_t len, const char *what,
                             struct rx_image *out);

#endif
