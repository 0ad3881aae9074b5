/*
 * Files and folders: whole-file reads with a size limit, writes that never
 * leave a half-written file (temporary name, then rename), and staged output
 * folders that appear complete or not at all.
 */
#ifndef RX_CORE_FS_H
#define RX_CORE_FS_H

#include "core/rx.h"

/* Reads all of path into a malloc'ed buffer (*buf, caller frees) with a NUL
 * after the last byte; refuses files over max_bytes with RX_ERR_LIMIT. */
enum rx_status rx_fs_read(struct rx_ctx *ctx, const char *path, size_t max_bytes, void **buf,
                          size_t *len);

/* Writes len bytes to path atomically: to "path.tmp.XXXXXX" in the same
 * folder, flushed, then renamed over path. On error nothing is left behind. */
enum rx_status rx_fs_write(struct rx_ctx *ctx, const char *path, const void *buf, size_t len);

/* Creates path and missing parents (mode 0777 & ~umask). */
enum rx_status rx_fs_mkdir_p(struct rx_ctx *ctx, const char *path);

/* Removes path recursively (a file or a folder); a missing path is fine. */
enum rx_status rx_fs_remove_tree(struct rx_ctx *ctx, const char *path);

/* A staged folder: the caller writes into stage->tmp, then rx_fs_stage_commit
 * swaps it into place as stage->final (replacing an older folder of that name),
 * or rx_fs_stage_abort removes it. */
struct rx_fs_stage {
	char final[4096];
	char tmp[4096];
};
enum rx_status rx_fs_stage_begin(struct rx_ctx *ctx, const char *final_dir, struct rx_fs_stage *st);
enum rx_status rx_fs_stage_commit(struct rx_ctx *ctx, struct rx_fs_stage *st);
void rx_fs_stage_abort(struct rx_fs_stage *st);

/* Joins dir and name into out (size outsz); RX_ERR_LIMIT if it does not fit. */
enum rx_status rx_fs_join(struct rx_ctx *ctx, char *out, size_t outsz, const char *dir,
                          const char *name);

#endif
