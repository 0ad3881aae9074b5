/*
 * The server's garments (retex serve): the catalogue folder's garment
 * bundles and the uploaded photos, kept decoded in memory within a budget
 * (--cache-mb), least recently used out first. A catalogue garment that was
 * put out is read again on its next use (a miss); an upload is kept as long
 * as the server runs (its bytes are the only copy), so uploads beyond the
 * budget are refused. An upload's id is its content's hash (type, photo and
 * mask), so the same photo uploaded twice is one garment.
 * Thread-safe: every call takes the store's lock; an item handed out by
 * rx_store_get stays valid until its rx_store_put.
 */
#ifndef RX_SERVE_STORE_H
#define RX_SERVE_STORE_H

#include <stddef.h>

#include "retex.h"

struct rx_store;

/* catalogue may be NULL (uploads only). budget_bytes 0: no bound. ctx
 * (borrowed, outlives the store) makes the catalogue's items. */
/* Every garment is kept prepared (rx_item_prepare with eo: the options of
 * the engines that use the store), so a try-on skips its garment's part. */
enum rx_status rx_store_open(struct rx_ctx *ctx, const char *catalogue, size_t budget_bytes,
                             const struct rx_engine_opts *eo, struct rx_store **out);
/* As rx_store_open, and with cache_dir (NULL: none) each garment's prepared
 * part is kept as a file there too (api/part_cache.h), keyed by the photo's
 * content, options and format: read back instead of made (a restarted
 * server is warm), written when made. Uploads are kept there as well
 * (ID.upload: type, photo, mask), and taken back at open, so their ids
 * outlive a restart. A file that fails its checks is never used: warn(user,
 * message) says so (NULL: silently) and the part is made again. */
typedef void (*rx_store_warn)(void *user, const char *msg);
enum rx_status rx_store_open_cached(struct rx_ctx *ctx, const char *catalogue, size_t budget_bytes,
                                    const struct rx_engine_opts *eo, const char *cache_dir,
                                    rx_store_warn warn, void *warn_user, struct rx_store **out);
void rx_store_close(struct rx_store *st);

/* A source of garments beyond the catalogue (retex worker: a Redis hash).
 * On a get of a well-formed id the store does not hold, load(user, ctx, id,
 * out) makes the item (RX_ERR_INVALID_ARG: no such garment), under the
 * store's lock. The store keeps what it made like a catalogue item: put out
 * beyond the budget, made again on its next use. Ids are taken as naming
 * one photo for good (a changed photo needs a new id). */
typedef enum rx_status (*rx_store_loader)(void *user, struct rx_ctx *ctx, const char *id,
                                          struct rx_item **out);
void rx_store_set_loader(struct rx_store *st, rx_store_loader load, void *user);

/* 1 when id is a well-formed garment id ([A-Za-z0-9_-], 1 to 64). */
int rx_store_id_ok(const char *id);
/* The item of id, made on ctx on a miss; RX_ERR_INVALID_ARG when there is
 * no such garment. *hit: 1 when it was in memory, | 2 when its part came
 * from a cache folder's file. Give it back with rx_store_put. */
enum rx_status rx_store_get(struct rx_store *st, struct rx_ctx *ctx, const char *id,
                            const struct rx_item **item, int *hit);
void rx_store_put(struct rx_store *st, const char *id);
/* An uploaded garment: its id into id (>= 24 bytes). RX_ERR_LIMIT when the
 * uploads would pass the budget. *created 0 when it was there already. */
enum rx_status rx_store_add(struct rx_store *st, struct rx_ctx *ctx, const struct rx_blob *photo,
                            const char *type, const struct rx_blob *mask, char *id, int *created);
/* {"garments":[{"id","type"}...]} in catalogue then upload order: a
 * malloc'ed string (NULL: no memory). */
char *rx_store_list_json(struct rx_store *st);
/* Counters for /metrics. */
void rx_store_stats(struct rx_store *st, unsigned long *hits, unsigned long *misses, size_t *bytes,
                    size_t *n);
/* The cache folder's parts: read back, not there, refused (damaged). */
void rx_store_file_stats(struct rx_store *st, unsigned long *hits, unsigned long *misses,
                         unsigned long *rejected);

#endif
