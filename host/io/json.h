/*
 * Internal to host/io: typed access to cJSON values whose errors name the file
 * and the field ("DIR/scene.json: intrinsics.fx: must be a finite number > 0"),
 * and the writer side (numbers that round-trip, atomic save).
 *
 * Field names: prefix is the dotted path of obj ("intrinsics") or NULL at the
 * top level; messages use "prefix.key". Lookups are case-sensitive and refuse
 * a key given twice (cJSON would silently take the first).
 */
#ifndef RX_IO_JSON_H
#define RX_IO_JSON_H

#include <cjson/cJSON.h>

#include "core/rx.h"

/* Reads path (at most RX_JSON_MAX_BYTES) and parses it; the top level must be
 * an object. *root is freed with cJSON_Delete. */
enum rx_status rx_json_load(struct rx_ctx *ctx, const char *path, cJSON **root);

/* The same on len bytes in memory, followed by a NUL at buf[len] (as
 * rx_fs_read leaves it); path names the input in messages. Refuses more
 * than RX_JSON_MAX_BYTES. */
enum rx_status rx_json_parse(struct rx_ctx *ctx, const char *path, const char *buf, size_t len,
                             cJSON **root);

/* Checks "format" (must equal format) and "version" (must be 1). */
enum rx_status rx_json_check_header(struct rx_ctx *ctx, const char *file, const cJSON *root,
                                    const char *format);

/* Looks up obj[key]. Missing: an error when required, else *out = NULL.
 * type is a cJSON type flag (cJSON_Number, cJSON_String, cJSON_Array,
 * cJSON_Object) the value must have. */
enum rx_status rx_json_get(struct rx_ctx *ctx, const char *file, const cJSON *obj,
                           const char *prefix, const char *key, int type, int required,
                           const cJSON **out);

/* Required integer in lo..hi (out of range above RX_IMAGE_MAX_SIDE-like
 * limits is the caller's choice of status: st_range). */
enum rx_status rx_json_get_int(struct rx_ctx *ctx, const char *file, const cJSON *obj,
                               const char *prefix, const char *key, int lo, int hi,
                               enum rx_status st_range, int *out);

/* Required finite number; with positive, also > 0. */
enum rx_status rx_json_get_num(struct rx_ctx *ctx, const char *file, const cJSON *obj,
                               const char *prefix, const char *key, int positive, double *out);

/* v must be an array of exactly n finite numbers; field names it. */
enum rx_status rx_json_vec(struct rx_ctx *ctx, const char *file, const char *field, const cJSON *v,
                           int n, double *out);

/* obj[key] is a file name inside the bundle folder dir: a non-empty relative
 * path with no ".." component. Joins it to dir into out. Missing and not
 * required: out[0] = '\0'. */
enum rx_status rx_json_get_path(struct rx_ctx *ctx, const char *file, const cJSON *obj,
                                const char *prefix, const char *key, int required, const char *dir,
                                char *out, size_t outsz);

/* Formats a field name "prefix.key" (or "key") into buf. */
const char *rx_json_field(char *buf, size_t n, const char *prefix, const char *key);

/* A number item that prints with the fewest digits that read back to the same
 * double: cJSON's own printer compares with an epsilon and loses the last
 * bits (0.1 + 0.2 prints as 0.3). NULL on allocation failure. */
cJSON *rx_json_double(double d);

/* Adds item to obj under key; on NULL item (allocation failure) returns 0. */
int rx_json_add(cJSON *obj, const char *key, cJSON *item);

/* Appends item to array; on NULL item returns 0. */
int rx_json_add_to_array(cJSON *array, cJSON *item);

/* Prints root (indented, trailing newline) and writes it to path atomically. */
enum rx_status rx_json_save(struct rx_ctx *ctx, const char *path, const cJSON *root);

#endif
