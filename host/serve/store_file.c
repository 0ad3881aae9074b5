/* The garment store's cache folder (store_file.h). */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "api/part_cache.h"
#include "core/fs.h"
#include "core/limits.h"
#include "core/rx.h"
#include "io/bundle.h"
#include "serve/store_file.h"

static const char upload_magic[8] = {'R', 'X', 'U', 'P', 'L', 'D', '1', '\n'};

struct upload_head {
	char magic[8];
	char type[16];
	uint64_t photo, mask; /* byte counts of what follows, in this order */
};

static void warn(struct rx_store_files *f, const char *what, struct rx_ctx *ctx)
{
	char msg[1200];

	snprintf(msg, sizeof(msg), "cache folder: %s: %s", what, rx_ctx_errmsg(ctx));
	rx_ctx_clear_error(ctx);
	if (f->warn)
		f->warn(f->warn_user, msg);
}

enum rx_status rx_store_file_prepare(struct rx_store_files *f, struct rx_ctx *ctx,
                                     const struct rx_engine_opts *eo, struct rx_item *it,
                                     int *from_file)
{
	char path[4200];
	uint64_t key;
	enum rx_status st;

	*from_file = 0;
	if (!f->dir)
		return rx_item_prepare(ctx, it, eo);
	if (!(key = rx_item_part_key(ctx, it, eo)))
		return RX_ERR_INVALID_ARG; /* options that do not parse: on ctx */
	snprintf(path, sizeof(path), "%s/%016llx.part", f->dir, (unsigned long long)key);
	st = rx_item_part_load(ctx, it, key, path);
	if (st == RX_OK && (st = rx_item_part_finish(ctx, it, eo)) != RX_OK)
		return st; /* out of memory: the file was good */
	if (st == RX_OK) {
		atomic_fetch_add(&f->hits, 1);
		*from_file = 1;
		return RX_OK;
	}
	if (st == RX_ERR_IO) {
		atomic_fetch_add(&f->misses, 1);
		rx_ctx_clear_error(ctx);
	} else {
		/* Damaged, truncated, or another garment's: made again, and the
		 * good part written over it. */
		atomic_fetch_add(&f->rejected, 1);
		warn(f, "a part file refused (made again)", ctx);
	}
	if ((st = rx_item_prepare(ctx, it, eo)) != RX_OK)
		return st;
	if (rx_item_part_save(ctx, it, key, path) != RX_OK)
		warn(f, "a part not kept", ctx);
	return RX_OK;
}

/* FNV-1a, 64 bits, as the part files: catches damage. */
static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
	const unsigned char *b = p;

	for (size_t i = 0; i < n; i++)
		h = (h ^ b[i]) * 1099511628211ull;
	return h;
}

void rx_store_file_keep_upload(struct rx_store_files *f, struct rx_ctx *ctx, const char *id,
                               const struct rx_blob *photo, const char *type,
                               const struct rx_blob *mask)
{
	struct upload_head h;
	size_t nm = mask && mask->data ? mask->size : 0, len;
	char path[4200];
	unsigned char *buf;
	uint64_t sum;

	if (!f->dir)
		return;
	memset(&h, 0, sizeof(h));
	memcpy(h.magic, upload_magic, sizeof(h.magic));
	snprintf(h.type, sizeof(h.type), "%s", type);
	h.photo = photo->size;
	h.mask = nm;
	len = sizeof(h) + photo->size + nm + sizeof(sum);
	snprintf(path, sizeof(path), "%s/%s.upload", f->dir, id);
	if (!(buf = rx_malloc_array(len, 1))) {
		rx_error(ctx, RX_ERR_NOMEM, "out of memory");
		warn(f, path, ctx);
		return;
	}
	memcpy(buf, &h, sizeof(h));
	memcpy(buf + sizeof(h), photo->data, photo->size);
	if (nm)
		memcpy(buf + sizeof(h) + photo->size, mask->data, nm);
	sum = fnv(1469598103934665603ull, buf, len - sizeof(sum));
	memcpy(buf + len - sizeof(sum), &sum, sizeof(sum));
	/* rx_fs_write: temp file and rename; an upload lost in a crash is only
	 * uploaded again, so no fsync here. */
	if (rx_fs_write(ctx, path, buf, len) != RX_OK)
		warn(f, "an upload not kept", ctx);
	free(buf);
}

/* One ID.upload file through add; 0, or -1 when it fails a check. */
static int upload_file(struct rx_ctx *ctx, const char *path, const char *id,
                       void (*add)(void *, const char *, const struct rx_blob *, const char *,
                                   const struct rx_blob *),
                       void *user)
{
	struct upload_head h;
	struct rx_blob photo = {NULL, NULL, 0}, mask = {NULL, NULL, 0};
	void *buf = NULL;
	size_t len = 0;
	uint64_t sum;

	if (rx_fs_read(ctx, path, 2 * (size_t)RX_IMAGE_FILE_MAX_BYTES + 4096, &buf, &len) != RX_OK)
		return -1;
	if (len < sizeof(h) + sizeof(sum)) {
		rx_error(ctx, RX_ERR_FORMAT, "truncated (%zu bytes)", len);
		goto bad;
	}
	memcpy(&h, buf, sizeof(h));
	memcpy(&sum, (char *)buf + len - sizeof(sum), sizeof(sum));
	if (memcmp(h.magic, upload_magic, sizeof(h.magic)) || !memchr(h.type, 0, sizeof(h.type)) ||
	    h.photo > len || h.mask > len || sizeof(h) + h.photo + h.mask + sizeof(sum) != len ||
	    fnv(1469598103934665603ull, buf, len - sizeof(sum)) != sum) {
		rx_error(ctx, RX_ERR_FORMAT, "not a whole upload file (magic, sizes or checksum)");
		goto bad;
	}
	photo.data = (char *)buf + sizeof(h);
	photo.size = (size_t)h.photo;
	mask.data = h.mask ? (char *)buf + sizeof(h) + h.photo : NULL;
	mask.size = (size_t)h.mask;
	add(user, id, &photo, h.type, &mask);
	free(buf);
	return 0;
bad:
	free(buf);
	return -1;
}

static int by_name(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

enum rx_status rx_store_file_uploads(struct rx_store_files *f, struct rx_ctx *ctx,
                                     void (*add)(void *user, const char *id,
                                                 const struct rx_blob *photo, const char *type,
                                                 const struct rx_blob *mask),
                                     void *user)
{
	char **names = NULL;
	size_t n = 0, cap = 0;
	struct dirent *de;
	DIR *d;

	if (!f->dir)
		return RX_OK;
	if (rx_fs_mkdir_p(ctx, f->dir) != RX_OK || !(d = opendir(f->dir)))
		return rx_error(ctx, RX_ERR_IO, "--cache-dir %s: cannot open or create it", f->dir);
	while ((de = readdir(d))) {
		size_t k = strlen(de->d_name);
		if (k < 8 || strcmp(de->d_name + k - 7, ".upload"))
			continue;
		if (n == cap) {
			char **nn = rx_realloc_array(names, cap ? 2 * cap : 16, sizeof(*names));
			if (!nn)
				break;
			names = nn;
			cap = cap ? 2 * cap : 16;
		}
		if ((names[n] = rx_strdup(de->d_name)))
			n++;
	}
	closedir(d);
	if (n)
		qsort(names, n, sizeof(*names), by_name);
	for (size_t i = 0; i < n; i++) {
		char path[4200], id[72];
		snprintf(path, sizeof(path), "%s/%s", f->dir, names[i]);
		snprintf(id, sizeof(id), "%.*s", (int)(strlen(names[i]) - 7), names[i]);
		if (upload_file(ctx, path, id, add, user) != 0) {
			atomic_fetch_add(&f->rejected, 1);
			warn(f, path, ctx);
		}
		free(names[i]);
	}
	free(names);
	return RX_OK;
}
