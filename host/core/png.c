/* PNG encoding (core/image.h): every PNG retex writes, run's and serve's alike,
 * comes from here, so the two stay byte-identical. The rows are filtered
 * (Average) and deflated in one call by libdeflate; the chunks around them are
 * a few fixed bytes and CRCs. OpenCV's imencode (libpng and zlib at
 * Z_BEST_SPEED, Z_RLE, rows filtered Sub) took ~8.5 ms for a 512x424 try-on on
 * one thread, a tenth of the server's request; this takes ~3.7 ms for ~7 %
 * more bytes (docs/benchmarks.md, "Session 10"). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <libdeflate.h>

#include "core/image.h"

/* libdeflate's level. A rendered try-on has few repeats for LZ77 to find
 * (zlib's Huffman-only coding wrote its smallest file): levels 2–4 took 2–3x
 * as long as 1 for 1–2 % fewer bytes. Of the five filters, Average gave the
 * fewest bytes at level 1 and the least time (None 6.3 ms, Sub 4.2, Up 4.0,
 * Paeth 3.9, Average 3.7). */
#define PNG_LEVEL 1

static void put32(uint8_t *p, uint32_t v)
{
	p[0] = (uint8_t)(v >> 24);
	p[1] = (uint8_t)(v >> 16);
	p[2] = (uint8_t)(v >> 8);
	p[3] = (uint8_t)v;
}

/* A chunk at p: length, type, the len data bytes already at p + 8, CRC over
 * type and data. Returns the bytes it takes. */
static size_t chunk(uint8_t *p, const char type[4], size_t len)
{
	put32(p, (uint32_t)len);
	memcpy(p + 4, type, 4);
	put32(p + 8 + len, (uint32_t)libdeflate_crc32(0, p + 4, len + 4));
	return len + 12;
}

/* Rows as PNG wants them (16-bit samples big-endian), each after its filter
 * byte, Average: every byte minus the mean (rounded down) of the byte a
 * pixel before it and the byte above (0 where none). In place, so from the
 * last row up and each row from its end: the bytes read are not filtered
 * yet. */
static void filter_rows(const struct rx_image *img, uint8_t *out)
{
	const size_t bpp = (size_t)img->channels * (size_t)img->type,
	             row = (size_t)img->width * bpp;
	const uint8_t *src = img->data;

	for (int y = 0; y < img->height; y++, src += row) {
		uint8_t *o = out + (size_t)y * (row + 1);
		o[0] = 3; /* Average */
		if (img->type == RX_PIX_U16)
			for (size_t i = 0; i < row; i += 2) {
				uint16_t v;
				memcpy(&v, src + i, 2);
				o[1 + i] = (uint8_t)(v >> 8);
				o[2 + i] = (uint8_t)v;
			}
		else
			memcpy(o + 1, src, row);
	}
	for (int y = img->height; y-- > 0;) {
		uint8_t *o = out + (size_t)y * (row + 1) + 1;
		const uint8_t *up = y ? o - (row + 1) : NULL;
		if (up) {
			for (size_t i = row; i-- > bpp;)
				o[i] = (uint8_t)(o[i] - ((o[i - bpp] + up[i]) >> 1));
			for (size_t i = bpp; i-- > 0;)
				o[i] = (uint8_t)(o[i] - (up[i] >> 1));
		} else {
			for (size_t i = row; i-- > bpp;)
				o[i] = (uint8_t)(o[i] - (o[i - bpp] >> 1));
		}
	}
}

enum rx_status rx_png_encode(struct rx_ctx *ctx, const struct rx_image *img, void **buf,
                             size_t *len)
{
	static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
	static const uint8_t color_type[5] = {0, 0, 0, 2, 6}; /* by channels: grey, RGB, RGBA */
	struct libdeflate_compressor *c = NULL;
	uint8_t *raw = NULL, *png = NULL, *p;
	size_t row, nraw, bound, nz;
	enum rx_status st = RX_OK;

	*buf = NULL;
	*len = 0;
	if (!img->data || (img->type != RX_PIX_U8 && img->type != RX_PIX_U16) ||
	    img->channels < 1 || img->channels > 4 || img->channels == 2)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "PNG encode: need 8/16-bit samples and 1, 3 or 4 channels");
	if (img->width < 1 || img->height < 1 || img->width > RX_IMAGE_MAX_SIDE ||
	    img->height > RX_IMAGE_MAX_SIDE ||
	    (size_t)img->width * (size_t)img->height > RX_IMAGE_MAX_PIXELS)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "PNG encode: %dx%d pixels", img->width,
		                img->height);
	row = (size_t)img->width * (size_t)img->channels * (size_t)img->type + 1;
	nraw = row * (size_t)img->height;
	if (!(raw = rx_alloc_array(nraw, 1)) || !(c = libdeflate_alloc_compressor(PNG_LEVEL))) {
		st = rx_error(ctx, RX_ERR_NOMEM, "PNG encode: out of memory");
		goto out;
	}
	filter_rows(img, raw);
	bound = libdeflate_zlib_compress_bound(c, nraw);
	/* signature, IHDR (13 bytes of data), IDAT, IEND: 8 + 25 + 12 + 12 */
	if (!(png = rx_alloc_array(bound + 57, 1))) {
		st = rx_error(ctx, RX_ERR_NOMEM, "PNG encode: out of memory");
		goto out;
	}
	memcpy(png, sig, 8);
	p = png + 8;
	put32(p + 8, (uint32_t)img->width);
	put32(p + 12, (uint32_t)img->height);
	p[16] = (uint8_t)(8 * img->type);
	p[17] = color_type[img->channels];
	p[18] = p[19] = p[20] = 0; /* deflate, adaptive filtering, not interlaced */
	p += chunk(p, "IHDR", 13);
	if (!(nz = libdeflate_zlib_compress(c, raw, nraw, p + 8, bound))) {
		st = rx_error(ctx, RX_ERR_INTERNAL, "PNG encode: deflate: no room in %zu bytes",
		              bound);
		goto out;
	}
	p += chunk(p, "IDAT", nz);
	p += chunk(p, "IEND", 0);
	*buf = png;
	*len = (size_t)(p - png);
	png = NULL;
out:
	libdeflate_free_compressor(c);
	free(raw);
	free(png);
	return st;
}
