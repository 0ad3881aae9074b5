/* Picture sheets for people: images scaled to a common cell height and laid
 * out in a grid on a white background (the demo and debug outputs). */
#ifndef RX_RENDER_SHEET_H
#define RX_RENDER_SHEET_H

#include "core/image.h"

/* imgs: rows * cols pointers (row-major; NULL leaves a cell empty), each U8
 * with 1 or 3 channels. Every image is scaled (bilinear) to cell_h pixels high
 * keeping its aspect; each column is as wide as its widest cell. *out is
 * allocated RGB U8 (caller frees with rx_image_free). */
enum rx_status rx_sheet_compose(struct rx_ctx *ctx, const struct rx_image *const *imgs, int rows,
                                int cols, int cell_h, struct rx_image *out);

/* False-colour pictures of data images, RGB U8 allocated into *out:
 * a depth image (U16, 0 = no reading shown black) between near and far mm;
 * a uv mapping (F32 x 3: garment x, y, valid) over a garment of gw x gh px. */
enum rx_status rx_sheet_depth(struct rx_ctx *ctx, const struct rx_image *depth, double near_mm,
                              double far_mm, struct rx_image *out);
enum rx_status rx_sheet_uv(struct rx_ctx *ctx, const struct rx_image *uv, int gw, int gh,
                           struct rx_image *out);

/* The paper's Figure 2: the scene contour (red) and the flat contour (blue),
 * each scaled to a side x side picture by its own bounding box, and a line
 * from each of the k scene points sp to its partner gp. *out RGB U8,
 * allocated. */
enum rx_status rx_sheet_correspondences(struct rx_ctx *ctx, const double (*scene)[2], size_t ns,
                                        const double (*garment)[2], size_t ng,
                                        const double (*sp)[2], const double (*gp)[2], size_t k,
                                        int side, struct rx_image *out);

#endif
