/*
 * The C face of the OpenCV calls retex needs (OpenCV 4 has no C API). The
 * implementation, cvwrap.cpp, is the project's only C++ file; it catches every
 * exception and turns it into a status.
 */
#ifndef RX_CORE_CVWRAP_H
#define RX_CORE_CVWRAP_H

#include "core/image.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Decodes a PNG/JPEG/... held in memory, keeping bit depth and channel count
 * as stored (IMREAD_UNCHANGED); colour comes back in RGB(A) order. On success
 * *out is allocated (caller frees with rx_image_free). what names the input in
 * error messages. */
enum rx_status rx_cv_decode(struct rx_ctx *ctx, const void *buf, size_t len, const char *what,
			    struct rx_image *out);

/* Encodes img as PNG into a malloc'ed buffer (*buf, caller frees). U8 and U16
 * with 1, 3 or 4 channels; RGB(A) order in memory. */
enum rx_status rx_cv_encode_png(struct rx_ctx *ctx, const struct rx_image *img, void **buf,
				size_t *len);

#ifdef __cplusplus
}
#endif
#endif
