/*
 * A prepared item's own part (rx_item_prepare: its mask, contours and
 * nearest-pixel table) as a file, so that a server's garment cache survives a
 * restart (retex serve --cache-dir). Internal (host/serve), not in retex.h.
 *
 * A file is named by its key: a hash of the format version, the garment's
 * type, photo and given mask pixels, and the options the part depends on, so
 * a changed photo, option or format never meets an old file. Files are
 * written atomically (temp file, fsync, rename) and read back distrustfully:
 * every size, count and index checked, a checksum over the whole; a file
 * that fails any check is RX_ERR_FORMAT with the reason, never used.
 * Native byte order: a cache belongs to one machine.
 */
#ifndef RX_API_PART_CACHE_H
#define RX_API_PART_CACHE_H

#include <stdint.h>

#include "retex.h"

#define RX_PART_FILE_VERSION 1

/* The key of it's part under engine options eo (NULL: defaults); 0 when the
 * options do not parse (errors on ctx). */
uint64_t rx_item_part_key(struct rx_ctx *ctx, const struct rx_item *it,
                          const struct rx_engine_opts *eo);
/* What it's part (prepared or read back) gets beyond the file, for engines
 * of options eo (NULL: defaults): the outline table where they map
 * isometric (the default), so that its try-ons skip it. */
enum rx_status rx_item_part_finish(struct rx_ctx *ctx, struct rx_item *it,
                                   const struct rx_engine_opts *eo);
/* Writes it's part (prepared already) to path. */
enum rx_status rx_item_part_save(struct rx_ctx *ctx, const struct rx_item *it, uint64_t key,
                                 const char *path);
/* Reads path into it's part, as rx_item_prepare would have made it.
 * RX_ERR_IO: no such file; RX_ERR_FORMAT: a file that fails a check (it is
 * left unprepared). */
enum rx_status rx_item_part_load(struct rx_ctx *ctx, struct rx_item *it, uint64_t key,
                                 const char *path);

#endif
