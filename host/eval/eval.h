/*
 * Measuring a mapping against ground truth, as the paper's evaluation does:
 * where each garment landmark lands in the scene compared with where it
 * really is, and the dense error of the garment coordinates.
 */
#ifndef RX_EVAL_EVAL_H
#define RX_EVAL_EVAL_H

#include "io/bundle.h"

struct rx_eval_landmarks {
	size_t n;       /* landmarks visible in the truth and reached by the mapping */
	double mean_px; /* mean distance in scene pixels */
	double mse_px2; /* mean squared distance */
	double err[RX_LANDMARKS_MAX]; /* per landmark, NAN where not measured */
};

/* For each garment landmark visible in the truth: the scene pixel whose
 * mapped garment coordinate is nearest to it (a landmark further than
 * max_miss photo pixels from every mapped coordinate counts as not reached),
 * and its distance to the true scene position. mapping: F32 × 3 as
 * truth/uv.pfm. */
enum rx_status rx_eval_landmarks(struct rx_ctx *ctx, const struct rx_image *mapping,
                                 const struct rx_garment *g, const struct rx_truth *t,
                                 double max_miss, struct rx_eval_landmarks *out);

/* Mean distance in photo pixels between mapping and truth over the pixels
 * both cover; *n gets their count. */
enum rx_status rx_eval_dense(struct rx_ctx *ctx, const struct rx_image *mapping,
                             const struct rx_truth *t, double *mean_px, size_t *n);

/* Share of mapped pixels whose coordinate falls inside the flat mask. */
double rx_eval_inside(const struct rx_image *mapping, const struct rx_image *garment_mask);

#endif
