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

/* ---- segmentation (host/segment/). Masks are U8 × 1, 0 = off, 255 = on. */

/* GrabCut labels, as OpenCV numbers them. */
enum rx_cv_gc {
	RX_CV_GC_BGD = 0,    /* certainly background */
	RX_CV_GC_FGD = 1,    /* certainly foreground */
	RX_CV_GC_PR_BGD = 2, /* probably background */
	RX_CV_GC_PR_FGD = 3, /* probably foreground */
};

/* Runs GrabCut (mask initialisation) on rgb (U8 × 3) with labels (U8 × 1,
 * rx_cv_gc values, same size) updated in place. Only the bounding box of the
 * pixels not labelled RX_CV_GC_BGD, plus margin pixels, is processed: the rest
 * is certain background and costs nothing. RX_ERR_INVALID_ARG when there is
 * no foreground or no background label to learn from. */
enum rx_status rx_cv_grabcut(struct rx_ctx *ctx, const struct rx_image *rgb,
                             struct rx_image *labels, int iterations, int margin);

/* Keeps the 8-connected component of mask with most pixels and, with fill,
 * fills its holes (everything inside its outer boundary); *area gets its
 * pixel count (0 when the mask is empty, which is not an error here). */
enum rx_status rx_cv_mask_largest(struct rx_ctx *ctx, struct rx_image *mask, int fill,
                                  size_t *area);

/* Morphological opening (open = 1) or erosion (open = 0) of mask with an
 * elliptic (disk) kernel of the given diameter in pixels; outside the image
 * counts as off. */
enum rx_status rx_cv_mask_morph(struct rx_ctx *ctx, struct rx_image *mask, int open, int diameter);

/* Clears every non-zero pixel of mask that is not 8-connected to the image
 * border through non-zero pixels (keeps what can be reached from the border). */
enum rx_status rx_cv_mask_keep_border_connected(struct rx_ctx *ctx, struct rx_image *mask);

/* Resizes a U8 image (1 or 3 channels) into dst (allocated, caller frees) of
 * width × height: nearest neighbour when nearest is set (labels), else area
 * averaging when shrinking and bilinear when growing. */
enum rx_status rx_cv_resize(struct rx_ctx *ctx, const struct rx_image *src, int width, int height,
                            int nearest, struct rx_image *dst);

/* Gaussian blur of a U8 image (1 or 3 channels) with a ksize × ksize kernel
 * (odd) into dst (allocated, caller frees); borders replicate. */
enum rx_status rx_cv_blur(struct rx_ctx *ctx, const struct rx_image *src, int ksize,
                          struct rx_image *dst);

/* Gradient magnitude (Sobel 3×3, the largest over the channels) of a U8 × 3
 * image into dst (F32 × 1, allocated, caller frees). */
enum rx_status rx_cv_gradient(struct rx_ctx *ctx, const struct rx_image *rgb, struct rx_image *dst);

/* The outer boundary of the largest external contour of mask, every boundary
 * pixel in OpenCV's order (CHAIN_APPROX_NONE), as x, y pixel centres in
 * *pts (malloc'ed, caller frees), *n points. *n = 0 for an empty mask. */
enum rx_status rx_cv_outer_contour(struct rx_ctx *ctx, const struct rx_image *mask,
                                   double (**pts)[2], size_t *n);

/* The convexity defects of the closed polygon pts (n >= 4 points, in contour
 * order, rounded to whole pixels): each stretch of the polygon between two
 * hull vertices that leaves the hull, as the indices of its ends (start, end),
 * of its point farthest from the hull (far) and that distance in pixels
 * (OpenCV's convexityDefects). Up to max defects into out, deepest first;
 * *n the number written. */
struct rx_cv_defect {
	size_t start, end, far;
	double depth;
};
enum rx_status rx_cv_convexity_defects(struct rx_ctx *ctx, const double (*pts)[2], size_t n,
                                       struct rx_cv_defect *out, size_t max, size_t *n_out);

/* Drawing into U8 images of 1 or 3 channels; value[c] per channel, clipped to
 * the image. A polygon is filled (it may be non-convex); thickness is a line's
 * full width in pixels. */
enum rx_status rx_cv_fill_poly(struct rx_ctx *ctx, struct rx_image *img, const double (*pts)[2],
                               size_t n, const uint8_t *value);
enum rx_status rx_cv_line(struct rx_ctx *ctx, struct rx_image *img, const double a[2],
                          const double b[2], int thickness, const uint8_t *value);
enum rx_status rx_cv_circle(struct rx_ctx *ctx, struct rx_image *img, const double c[2], double r,
                            int filled, const uint8_t *value);
/* Draws the outer boundaries of mask (every external contour) onto img. */
enum rx_status rx_cv_draw_mask_edge(struct rx_ctx *ctx, struct rx_image *img,
                                    const struct rx_image *mask, int thickness,
                                    const uint8_t *value);

/* Text in OpenCV's Hershey simplex font (ASCII), anti-aliased: the baseline's
 * left end at org (pixels), glyphs about scale × 22 pixels tall, strokes
 * thickness wide. rx_cv_text_size gives the box the same text takes: *w wide,
 * *h above the baseline (descenders not counted). */
enum rx_status rx_cv_text(struct rx_ctx *ctx, struct rx_image *img, const char *text,
                          const double org[2], double scale, int thickness, const uint8_t *value);
void rx_cv_text_size(const char *text, double scale, int thickness, int *w, int *h);

#ifdef __cplusplus
}
#endif
#endif
