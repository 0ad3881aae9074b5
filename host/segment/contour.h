/*
 * Outer contours of garment masks (paper section 3.2): the largest outer
 * boundary as an ordered polygon, resampled uniformly by arc length, and
 * normalised to [0, 1] with the transform kept.
 *
 * Conventions, for every contour this header hands out:
 *  - points are x, y in pixel coordinates of the mask (pixel centres at
 *    integers, y down), or normalised coordinates after rx_segment_normalize;
 *  - the polygon is closed: the last point joins the first, which is not
 *    repeated;
 *  - it runs counter-clockwise as the image is displayed (top, then left,
 *    bottom, right), which with y down is a negative shoelace sum
 *    sum(x[i] y[i+1] - x[i+1] y[i]);
 *  - it starts at the canonical point: where the vertical line through the
 *    centroid of the polygon first meets the boundary from the top (the
 *    bottom of the neckline of a top, the middle of the waistband of
 *    trousers), so the same mask always gives the same sequence.
 */
#ifndef RX_SEGMENT_CONTOUR_H
#define RX_SEGMENT_CONTOUR_H

#include "core/image.h"

/* K for registration and for the inner mapping (paper). */
#define RX_SEGMENT_POINTS_REGISTER 400
#define RX_SEGMENT_POINTS_INNER    120
#define RX_SEGMENT_POINTS_MAX      100000

struct rx_segment_contour {
	size_t n;
	double (*pts)[2]; /* n points, owned: free with rx_segment_contour_free */
};
void rx_segment_contour_free(struct rx_segment_contour *c); /* frees and zeroes; NULL is fine */

/* The outer boundary of mask's largest component (U8 × 1, non-zero = on):
 * every boundary pixel centre, in the conventions above. RX_ERR_FORMAT for an
 * empty mask or one whose boundary has fewer than 3 distinct points. */
enum rx_status rx_segment_contour(struct rx_ctx *ctx, const struct rx_image *mask,
                                  struct rx_segment_contour *out);

/* k points (3..RX_SEGMENT_POINTS_MAX) spaced equally by arc length along the
 * closed polygon in, the first at in's first point; the order and the start
 * stay. */
enum rx_status rx_segment_resample(struct rx_ctx *ctx, const struct rx_segment_contour *in,
                                   size_t k, struct rx_segment_contour *out);

/* The same on plain arrays: k points of the closed polygon pts (n >= 3) into
 * out (caller-owned, k entries). Non-finite vertices or no length:
 * RX_ERR_INVALID_ARG. */
enum rx_status rx_segment_resample_points(struct rx_ctx *ctx, const double (*pts)[2], size_t n,
                                          size_t k, double (*out)[2]);

/* The map to [0, 1]: normalised = (pixel - offset) * scale, with offset the
 * bounding box's top-left corner and scale 1 / its longer side, so the shape
 * keeps its aspect ratio: the longer side spans [0, 1], the other starts at 0. */
struct rx_segment_norm {
	double offset[2];
	double scale;
};
/* Finds the map for c and writes the normalised copy into out (allocated).
 * RX_ERR_INVALID_ARG when c has no extent. */
enum rx_status rx_segment_normalize(struct rx_ctx *ctx, const struct rx_segment_contour *c,
                                    struct rx_segment_contour *out, struct rx_segment_norm *t);
/* Maps one point back from normalised to pixel coordinates. */
void rx_segment_denormalize(const struct rx_segment_norm *t, const double in[2], double out[2]);

#endif
