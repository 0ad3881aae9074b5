/*
 * Segmentation: the garment's mask in a scene (worn) or a garment photo
 * (flat), with OpenCV's GrabCut (paper section 3.1) initialised from what the
 * input has, then cleaned up. docs/segment.md describes the seeds and the
 * fallbacks.
 *
 * Masks are U8 × 1, 0 or 255, the size of the input image; the caller owns
 * them (rx_image_free).
 */
#ifndef RX_SEGMENT_SEGMENT_H
#define RX_SEGMENT_SEGMENT_H

#include "io/bundle.h"

/* Where the GrabCut seeds came from (or that GrabCut did not run). */
enum rx_segment_seed {
	RX_SEGMENT_SEED_GIVEN = 0, /* the bundle's mask.png: no GrabCut */
	RX_SEGMENT_SEED_JOINTS,    /* scene: skeleton joints and depth */
	RX_SEGMENT_SEED_DEPTH,     /* scene: depth foreground and a body model */
	RX_SEGMENT_SEED_BORDER,    /* photo: the image border is background */
};
const char *rx_segment_seed_name(enum rx_segment_seed s); /* "given", "joints", ... */

struct rx_segment_opts {
	int iterations;    /* GrabCut iterations (3: 5 measures no better, docs/segment.md) */
	int open_diameter; /* scene mask opening, disk diameter in pixels (5, the paper); 0: none */
	int max_side;      /* GrabCut runs on the image shrunk to this long side at most and the
	                      mask is scaled back up (1024; 0: always full size) */
	int use_given_mask; /* 1: a mask in the bundle is used as is, no GrabCut (1) */
	int use_joints;     /* 1: scene joints seed GrabCut when there are enough of them (1) */
};
void rx_segment_defaults(struct rx_segment_opts *o);

/* What a call did; optional (NULL is fine). */
struct rx_segment_info {
	enum rx_segment_seed seed;
	int fallback;                /* 1: joints were asked for but unusable (too few, outside the
	                                frame): depth seeds were used */
	size_t area;                 /* garment pixels in the final mask */
	int work_width, work_height; /* the size GrabCut ran at */
};

/* The worn garment in a scene. Seeds: the given mask, else joints, else the
 * depth foreground (docs/segment.md). The mask is the largest component with
 * its holes filled, opened with a disk of open_diameter. Errors: a scene
 * without colour or depth, or smaller than 16 × 16 (RX_ERR_INVALID_ARG); no
 * body in front of the background, or a mask that is empty, covers the whole
 * frame or touches all four borders (RX_ERR_FORMAT). */
enum rx_status rx_segment_scene(struct rx_ctx *ctx, const struct rx_scene *s,
                                const struct rx_segment_opts *o, struct rx_image *mask,
                                struct rx_segment_info *info);

/* The flat garment in a photo on a plain background: the border of the image
 * is background, and so is what is connected to it through pixels of the
 * border's colour without crossing an edge. Then the largest component, holes
 * filled. Same errors as rx_segment_scene. */
enum rx_status rx_segment_garment(struct rx_ctx *ctx, const struct rx_garment *g,
                                  const struct rx_segment_opts *o, struct rx_image *mask,
                                  struct rx_segment_info *info);

/* Checks a final mask (U8 × 1): not empty, not the whole frame, not touching
 * all four borders. what names it in the message ("DIR/mask.png: mask is
 * empty"). RX_ERR_FORMAT on failure. */
enum rx_status rx_segment_check_mask(struct rx_ctx *ctx, const struct rx_image *mask,
                                     const char *what);

/* Intersection over union of two masks of one size (non-zero = on); 1 when
 * both are empty, -1 when the sizes differ. */
double rx_segment_iou(const struct rx_image *a, const struct rx_image *b);

#endif
