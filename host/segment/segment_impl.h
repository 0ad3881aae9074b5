/* Internal to host/segment: the seeding of GrabCut's label mask. */
#ifndef RX_SEGMENT_IMPL_H
#define RX_SEGMENT_IMPL_H

#include "core/cvwrap.h"
#include "segment/segment.h"

/* A seed label beside the rx_cv_gc values: certain background because depth
 * says so (far behind or well in front of the body). Before GrabCut these
 * pixels are painted one flat colour and labelled RX_CV_GC_BGD: the wall and
 * floor then take one of the five background colour components instead of
 * most of them, and the others are free for skin, hair and the other garment,
 * the colours the garment's edge actually borders on. */
#define RX_SEGMENT_FAR     4
#define RX_SEGMENT_FAR_RGB 0, 255, 0

/* Fills labels (U8 × 1, the scene's size, allocated by the caller) with
 * rx_cv_gc values and RX_SEGMENT_FAR for a scene: from joints when use_joints and enough are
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
