/*
 * Internal to host/io and its fuzz targets (tests/fuzz/): the bundle readers'
 * steps that need no file, so a fuzzer can run them on bytes in memory. The
 * readers (rx_scene_read, rx_garment_read, rx_truth_read) call exactly these;
 * what they add is reading the files and resolving the file names in the
 * bundle folder (rx_json_get_path).
 */
#ifndef RX_IO_BUNDLE_DECODE_H
#define RX_IO_BUNDLE_DECODE_H

#include <cjson/cJSON.h>

#include "io/bundle.h"

/* scene.json without "files": header, size, intrinsics, depth unit, joints,
 * garment type into out (no allocation). file names the input. */
enum rx_status rx_scene_parse_json(struct rx_ctx *ctx, const char *file, const cJSON *root,
                                   struct rx_scene *out);
/* root's optional "joints" object into out's joints (the scene.json rules:
 * known names, each once, finite [x, y]). */
enum rx_status rx_scene_parse_joints(struct rx_ctx *ctx, const char *file, const cJSON *root,
                                     struct rx_scene *out);
/* garment.json without "image" and "mask": header, type, landmarks (out's
 * landmarks allocated; rx_garment_free frees them). */
enum rx_status rx_garment_parse_json(struct rx_ctx *ctx, const char *file, const cJSON *root,
                                     struct rx_garment *out);
/* truth.json without "uv": header and landmarks (allocated into out). */
enum rx_status rx_truth_parse_json(struct rx_ctx *ctx, const char *file, const cJSON *root,
                                   struct rx_truth *out);

/* A decoded bundle image against what the bundle wants: sample type,
 * channels (0: any), and when w > 0 the size w × h that size_from names.
 * On error img is freed. */
enum rx_status rx_bundle_check_decoded(struct rx_ctx *ctx, const char *path, enum rx_pixtype type,
                                       int channels, int w, int h, const char *size_from,
                                       struct rx_image *img);
/* A garment photo of 1, 3 or 4 channels to RGB, in place. */
enum rx_status rx_garment_to_rgb(struct rx_ctx *ctx, const char *path, struct rx_image *img);
/* A truth uv image (read from PFM) against the format: float 3-channel,
 * width × height, each pixel garment x, y, 1 or 0, 0, 0. */
enum rx_status rx_truth_check_uv(struct rx_ctx *ctx, const char *path, const struct rx_image *uv,
                                 int width, int height);

#endif
