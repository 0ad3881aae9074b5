/*
 * Inputs as users have them: a scene from a colour and a depth image (files
 * or encoded bytes) with optional IR, mask, intrinsics and joints, and a
 * garment from a flat photo plus its type, beside the bundle folders of
 * io/bundle.h. The descriptions are the public API's (include/retex.h:
 * struct rx_capture_desc, struct rx_blob); `retex run --color/--depth`,
 * `--garment PHOTO --type T` and the API share these readers.
 */
#ifndef RX_IO_INPUTS_H
#define RX_IO_INPUTS_H

#include "io/bundle.h"

/* 1 when b names an image (a path or bytes). */
int rx_blob_given(const struct rx_blob *b);

/* A scene from d: every image checked (types, sizes; an 8-bit depth is
 * RX_ERR_FORMAT naming it), then the whole scene as rx_scene_check does.
 * On error *out is empty. */
enum rx_status rx_scene_from_desc(struct rx_ctx *ctx, const struct rx_capture_desc *d,
                                  struct rx_scene *out);
/* A garment of type t (not RX_GARMENT_NONE) from a photo and an optional
 * mask (NULL or not given: none). On error *out is empty. */
enum rx_status rx_garment_from_photo(struct rx_ctx *ctx, const struct rx_blob *photo,
                                     enum rx_garment_type t, const struct rx_blob *mask,
                                     struct rx_garment *out);

#endif
