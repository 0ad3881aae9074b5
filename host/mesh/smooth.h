/*
 * Masked Gaussian smoothing (normalized convolution) of a one-channel image:
 * depth inside the garment mask (mesh stage) and IR inside the garment
 * (shading). Pixels without a reading or outside the mask do not pull their
 * neighbours toward zero: each output is a weighted mean of valid pixels only.
 *
 * For a valid pixel p:
 *	out(p) = Σ_q g(q−p)·m(q)·v(q) / Σ_q g(q−p)·m(q)
 * with m(q) = 1 when mask(q) != 0 and (for U16 sources) src(q) != 0, else 0;
 * g a separable Gaussian of radius ceil(3σ); pixels outside the image have
 * m = 0. out(p) = 0 where p itself is not valid (m(p) = 0).
 *
 * Implementations: "cpu" (the reference; accumulates in double), "opencl" and
 * "vulkan" (float; the same result within a relative 1e-4).
 */
#ifndef RX_MESH_SMOOTH_H
#define RX_MESH_SMOOTH_H

#include "core/image.h"
#include "core/rx.h"

#define RX_SMOOTH_SIGMA_MAX 64.0f /* pixels; radius ceil(3σ) ≤ 192 */

struct rx_smooth; /* opaque; keeps device programs and buffers between calls */

/* Creates a smoother on impl, opening the context's device if needed (a
 * missing device is RX_ERR_NO_DEVICE). *out is owned by the caller: free with
 * rx_smooth_destroy, before the context. */
enum rx_status rx_smooth_create(struct rx_ctx *ctx, enum rx_impl impl, struct rx_smooth **out);

/* Smooths src (1 channel, U16 or F32) inside mask (U8, 1 channel, same size,
 * nonzero = valid; NULL = all valid) with Gaussian sigma_px in (0, 64].
 * *out is overwritten with a new F32 1-channel image of src's size, owned by
 * the caller (rx_image_free); on error it is left empty (data NULL). Non-finite
 * F32 samples are not detected: they spread into their neighbourhood. */
enum rx_status rx_smooth_masked(struct rx_smooth *s, const struct rx_image *src,
                                const struct rx_image *mask, float sigma_px, struct rx_image *out);

/* "cpu", "opencl" or "vulkan"; static string. */
const char *rx_smooth_name(const struct rx_smooth *s);

void rx_smooth_destroy(struct rx_smooth *s); /* NULL is fine */

#endif
