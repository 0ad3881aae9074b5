/* Internal to host/io: what the scene, garment and truth readers and
 * writers share. */
#ifndef RX_IO_BUNDLE_IMPL_H
#define RX_IO_BUNDLE_IMPL_H

#include <cjson/cJSON.h>

#include "core/fs.h"
#include "io/bundle.h"

#define RX_PATH_MAX 4096

/* path (dir joined with name, the value of file's field) must resolve inside
 * dir once every symbolic link is followed: a link to elsewhere in the bundle
 * is fine, one that leads out of it is RX_ERR_FORMAT naming the field and
 * name. rx_json_get_path has already refused absolute names and "..". A path
 * that does not exist passes (its reader reports it). Resolved with
 * realpath, so a link swapped between this check and the open is not caught:
 * the bundle folder is assumed not to change under retex. */
enum rx_status rx_bundle_path_inside(struct rx_ctx *ctx, const char *file, const char *field,
                                     const char *dir, const char *name, const char *path);

/* "8-bit 3-channel" for messages; buf of at least 32 bytes. */
const char *rx_bundle_pixdesc(char *buf, size_t n, enum rx_pixtype type, int channels);

/* Reads the PNG/JPEG at path into out and checks its sample type and
 * channels (channels 0: any) and, when w > 0, its size against w × h, which
 * size_from names ("scene.json says"). A file that cannot be read or decoded is
 * reported as "json_file: field: <why>". */
enum rx_status rx_bundle_read_image(struct rx_ctx *ctx, const char *json_file, const char *field,
                                    const char *path, enum rx_pixtype type, int channels, int w,
                                    int h, const char *size_from, struct rx_image *out);

/* Writer-side check that img is type × channels and, when w > 0, w × h;
 * RX_ERR_INVALID_ARG naming what ("scene depth") otherwise. */
enum rx_status rx_bundle_check_image(struct rx_ctx *ctx, const char *what,
                                     const struct rx_image *img, enum rx_pixtype type, int channels,
                                     int w, int h);

/* Writers' common steps. Writes img into the staging folder as name (PFM for
 * float images, PNG otherwise). */
enum rx_status rx_bundle_stage_image(struct rx_ctx *ctx, const struct rx_fs_stage *stage,
                                     const char *name, const struct rx_image *img);
/* Ends a writer: when st is RX_OK, saves root as the bundle's JSON file name
 * and commits the staging folder; otherwise (or if that fails) removes the
 * staging folder. Deletes root in every case; returns the final status. */
enum rx_status rx_bundle_stage_finish(struct rx_ctx *ctx, struct rx_fs_stage *stage,
                                      const char *name, cJSON *root, enum rx_status st);

#endif
