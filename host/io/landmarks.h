/* Internal to host/io: the "landmarks" arrays of garment.json and truth.json. */
#ifndef RX_IO_LANDMARKS_H
#define RX_IO_LANDMARKS_H

#include <cjson/cJSON.h>

#include "core/rx.h"

/* Reads root["landmarks"] (required or not) as up to RX_LANDMARKS_MAX arrays
 * of dim finite numbers into a malloc'ed n × dim array (*out, NULL when n is
 * 0). With dim 3 the third number is "visible" and must be 0 or 1. */
enum rx_status rx_landmarks_read(struct rx_ctx *ctx, const char *file, const cJSON *root,
                                 int required, int dim, double **out, size_t *n);

/* Checks n points of dim numbers as the reader would (writer side,
 * RX_ERR_INVALID_ARG naming what). */
enum rx_status rx_landmarks_check(struct rx_ctx *ctx, const char *what, const double *pts, size_t n,
                                  int dim);

/* Adds "landmarks": [[...], ...] to obj; 0 when out of memory. */
int rx_landmarks_add(cJSON *obj, const double *pts, size_t n, int dim);

#endif
