/* The garment store's cache folder (store.h, rx_store_open_cached): each
 * prepared part as KEY.part (api/part_cache.h), each upload as ID.upload.
 * For host/serve/store.c only. Thread-safe: the counters are atomic, the
 * files are written atomically and read distrustfully. */
#ifndef RX_SERVE_STORE_FILE_H
#define RX_SERVE_STORE_FILE_H

#include <stdatomic.h>

#include "serve/store.h"

struct rx_store_files {
	char *dir; /* NULL: no cache folder */
	rx_store_warn warn;
	void *warn_user;
	atomic_ulong hits, misses, rejected;
};

/* Prepares it as rx_item_prepare(ctx, it, eo) does, its part read from the
 * folder when a good file is there (*from_file 1), else made and written
 * there. A damaged file or a failed write is a warning, not an error. */
enum rx_status rx_store_file_prepare(struct rx_store_files *f, struct rx_ctx *ctx,
                                     const struct rx_engine_opts *eo, struct rx_item *it,
                                     int *from_file);
/* Keeps an upload's bytes as ID.upload (a failed write is a warning). */
void rx_store_file_keep_upload(struct rx_store_files *f, struct rx_ctx *ctx, const char *id,
                               const struct rx_blob *photo, const char *type,
                               const struct rx_blob *mask);
/* Every good ID.upload of the folder, in name order, through
 * add(user, photo, type, mask); a damaged one is a warning and skipped. */
enum rx_status rx_store_file_uploads(struct rx_store_files *f, struct rx_ctx *ctx,
                                     void (*add)(void *user, const char *id,
                                                 const struct rx_blob *photo, const char *type,
                                                 const struct rx_blob *mask),
                                     void *user);

#endif
