/* Internal to host/segment: the seeding of GrabCut's label mask. */
#ifndef RX_SEGMENT_IMPL_H
#define RX_SEGMENT_IMPL_H

#include "core/cvwrap.h"
#include "segment/segment.h"

/* Fills labels (U8 × 1, the scene's size, allocated by the caller) with
 * rx_cv_gc values for a scene: from joints when use_joints and enough are
 * there and in the frame, else from depth. *seed says which. */
enum rx_status rx_segment_seed_scene(struct rx_ctx *ctx, const struct rx_scene *s, int use_joints,
                                     struct rx_image *labels, enum rx_segment_seed *seed,
                                     int *fallback);

/* Fills labels for a flat-garment photo from the image border. */
enum rx_status rx_segment_seed_photo(struct rx_ctx *ctx, const struct rx_image *rgb,
                                     struct rx_image *labels);

/* Sets every label pixel that equals from to to. */
void rx_segment_relabel(struct rx_image *labels, uint8_t from, uint8_t to);

#endif
