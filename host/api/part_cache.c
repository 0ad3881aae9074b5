/* A prepared item's part as a file (part_cache.h). */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "api/api_impl.h"
#include "api/part_cache.h"
#include "core/fs.h"
#include "core/limits.h"
#include "segment/contour.h"
#include "pipeline/map_impl.h"

static const char magic[8] = {'R', 'X', 'P', 'A', 'R', 'T', '\n', '\0'};

/* What precedes the payload: mask (w*h bytes), full and reg contours (n
 * points of two doubles each), nearest (w*h int32), then the checksum. */
struct head {
	char magic[8];
	uint32_t version, width, height, pad;
	uint64_t key, n_full, n_reg;
};

/* FNV-1a, 64 bits: names files and catches damage, not a defence (the
 * folder is the server's own). */
static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
	const unsigned char *b = p;

	for (size_t i = 0; i < n; i++)
		h = (h ^ b[i]) * 1099511628211ull;
	return h;
}

#define FNV0 1469598103934665603ull

uint64_t rx_item_part_key(struct rx_ctx *ctx, const struct rx_item *it,
                          const struct rx_engine_opts *eo)
{
	struct rx_engine_opts def;
	struct rx_pipeline_opts po;
	const struct rx_image *im = &it->g.image, *m = &it->g.mask;
	uint32_t v[6];
	uint64_t h = FNV0;

	if (!eo) {
		rx_engine_defaults(&def);
		eo = &def;
	}
	if (rx_api_pipeline_opts(ctx, eo, &po) != RX_OK)
		return 0;
	v[0] = RX_PART_FILE_VERSION;
	v[1] = (uint32_t)it->g.type;
	v[2] = (uint32_t)im->width;
	v[3] = (uint32_t)im->height;
	v[4] = (uint32_t)po.map.reg_points;
	v[5] = (uint32_t)po.map.use_given_mask;
	h = fnv(h, v, sizeof(v));
	h = fnv(h, im->data, (size_t)im->width * (size_t)im->height * (size_t)im->channels);
	if (m->data)
		h = fnv(h, m->data, (size_t)m->width * (size_t)m->height);
	return h ? h : 1;
}

enum rx_status rx_item_part_finish(struct rx_ctx *ctx, struct rx_item *it,
                                   const struct rx_engine_opts *eo)
{
	struct rx_engine_opts def;
	struct rx_pipeline_opts po;
	enum rx_status st;

	if (!eo) {
		rx_engine_defaults(&def);
		eo = &def;
	}
	if ((st = rx_api_pipeline_opts(ctx, eo, &po)) != RX_OK)
		return st;
	return it->part && po.method == RX_MAP_ISOMETRIC ? rx_map_garment_outline(ctx, it->part)
	                                                 : RX_OK;
}

/* buf to path: a temp file beside it, fsync'ed, renamed over it, the folder
 * fsync'ed, so a crash leaves the old file or the new one, never a part. */
static enum rx_status write_atomic(struct rx_ctx *ctx, const char *path, const void *buf,
                                   size_t len)
{
	char tmp[4200], dir[4200], *slash;
	size_t done = 0;
	int fd, dfd;

	if ((size_t)snprintf(tmp, sizeof(tmp), "%s.tmp.XXXXXX", path) >= sizeof(tmp))
		return rx_error(ctx, RX_ERR_LIMIT, "%s: path too long", path);
	if ((fd = mkstemp(tmp)) < 0)
		return rx_error(ctx, RX_ERR_IO, "%s: cannot create: %s", tmp, strerror(errno));
	while (done < len) {
		ssize_t w = write(fd, (const char *)buf + done, len - done);
		if (w < 0 && errno == EINTR)
			continue;
		if (w < 0) {
			int e = errno;
			close(fd);
			unlink(tmp);
			return rx_error(ctx, RX_ERR_IO, "%s: write failed: %s", tmp, strerror(e));
		}
		done += (size_t)w;
	}
	if (fsync(fd) != 0 || close(fd) != 0 || rename(tmp, path) != 0) {
		int e = errno;
		unlink(tmp);
		return rx_error(ctx, RX_ERR_IO, "%s: cannot write: %s", path, strerror(e));
	}
	snprintf(dir, sizeof(dir), "%s", path);
	if ((slash = strrchr(dir, '/')))
		*slash = '\0';
	if ((dfd = open(slash ? dir : ".", O_RDONLY | O_DIRECTORY)) >= 0) {
		fsync(dfd); /* the rename itself durable; best effort */
		close(dfd);
	}
	return RX_OK;
}

enum rx_status rx_item_part_save(struct rx_ctx *ctx, const struct rx_item *it, uint64_t key,
                                 const char *path)
{
	const struct rx_map_garment *mg = it ? it->part : NULL;
	struct head h;
	size_t px, len;
	unsigned char *buf, *p;
	uint64_t sum;
	enum rx_status st;

	if (!mg)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: the item is not prepared", path);
	memset(&h, 0, sizeof(h));
	memcpy(h.magic, magic, sizeof(magic));
	h.version = RX_PART_FILE_VERSION;
	h.width = (uint32_t)mg->mask.width;
	h.height = (uint32_t)mg->mask.height;
	h.key = key;
	h.n_full = mg->full.n;
	h.n_reg = mg->reg.n;
	px = (size_t)h.width * h.height;
	len = sizeof(h) + px + (mg->full.n + mg->reg.n) * 2 * sizeof(double) +
	      px * sizeof(int32_t) + sizeof(sum);
	if (!(buf = rx_malloc_array(len, 1)))
		return rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory", path);
	p = buf;
	memcpy(p, &h, sizeof(h)), p += sizeof(h);
	memcpy(p, mg->mask.data, px), p += px;
	memcpy(p, mg->full.pts, mg->full.n * 2 * sizeof(double)),
	        p += mg->full.n * 2 * sizeof(double);
	memcpy(p, mg->reg.pts, mg->reg.n * 2 * sizeof(double)), p += mg->reg.n * 2 * sizeof(double);
	memcpy(p, mg->nearest, px * sizeof(int32_t)), p += px * sizeof(int32_t);
	sum = fnv(FNV0, buf, (size_t)(p - buf));
	memcpy(p, &sum, sizeof(sum));
	st = write_atomic(ctx, path, buf, len);
	free(buf);
	return st;
}

/* n points from p, each coordinate finite and within the image. */
static enum rx_status contour(struct rx_ctx *ctx, const char *path, const unsigned char **p,
                              size_t n, int w, int h, struct rx_segment_contour *out)
{
	if (n < 3 || !(out->pts = rx_alloc_array(n, sizeof(*out->pts))))
		return rx_error(ctx, n < 3 ? RX_ERR_FORMAT : RX_ERR_NOMEM,
		                "%s: a contour of %zu points", path, n);
	memcpy(out->pts, *p, n * sizeof(*out->pts));
	*p += n * sizeof(*out->pts);
	out->n = n;
	for (size_t i = 0; i < n; i++)
		if (!isfinite(out->pts[i][0]) || !isfinite(out->pts[i][1]) || out->pts[i][0] < -1 ||
		    out->pts[i][0] > w || out->pts[i][1] < -1 || out->pts[i][1] > h)
			return rx_error(ctx, RX_ERR_FORMAT, "%s: contour point %zu off the image",
			                path, i);
	return RX_OK;
}

enum rx_status rx_item_part_load(struct rx_ctx *ctx, struct rx_item *it, uint64_t key,
                                 const char *path)
{
	const size_t max = (size_t)RX_IMAGE_MAX_PIXELS * 6 + 4096;
	struct rx_map_garment *mg = NULL;
	const unsigned char *p;
	struct head h;
	void *buf = NULL;
	size_t len = 0, px, pts, need;
	uint64_t sum;
	enum rx_status st;

	if (!it)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_item_part_load: no item");
	if (access(path, F_OK) != 0)
		return rx_error(ctx, RX_ERR_IO, "%s: not cached", path);
	if ((st = rx_fs_read(ctx, path, max, &buf, &len)) != RX_OK)
		return st == RX_ERR_LIMIT ? rx_error(ctx, RX_ERR_FORMAT, "%s: too large", path)
		                          : st;
	p = buf;
	st = RX_ERR_FORMAT;
	if (len < sizeof(h) + sizeof(sum)) {
		rx_error(ctx, st, "%s: truncated (%zu bytes)", path, len);
		goto out;
	}
	memcpy(&h, p, sizeof(h));
	memcpy(&sum, p + len - sizeof(sum), sizeof(sum));
	px = (size_t)h.width * h.height;
	pts = (size_t)(h.n_full < px * 4 ? h.n_full : px * 4) +
	      (size_t)(h.n_reg < px * 4 ? h.n_reg : px * 4);
	need = sizeof(h) + px + pts * 2 * sizeof(double) + px * sizeof(int32_t) + sizeof(sum);
	if (memcmp(h.magic, magic, sizeof(magic)) || h.version != RX_PART_FILE_VERSION ||
	    h.key != key) {
		rx_error(ctx, st, "%s: not this garment's part (magic, version or key)", path);
		goto out;
	}
	if ((int)h.width != it->g.image.width || (int)h.height != it->g.image.height ||
	    h.n_full > px * 4 || h.n_reg > px * 4 || need != len) {
		rx_error(ctx, st, "%s: %zu bytes, not the %zu of a %ux%u part", path, len, need,
		         h.width, h.height);
		goto out;
	}
	if (fnv(FNV0, buf, len - sizeof(sum)) != sum) {
		rx_error(ctx, st, "%s: checksum mismatch", path);
		goto out;
	}
	if (!(mg = rx_alloc_array(1, sizeof(*mg)))) {
		st = rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory", path);
		goto out;
	}
	p += sizeof(h);
	if ((st = rx_image_alloc(ctx, &mg->mask, (int)h.width, (int)h.height, 1, RX_PIX_U8)) !=
	    RX_OK)
		goto out;
	memcpy(mg->mask.data, p, px), p += px;
	if ((st = contour(ctx, path, &p, (size_t)h.n_full, (int)h.width, (int)h.height,
	                  &mg->full)) != RX_OK ||
	    (st = contour(ctx, path, &p, (size_t)h.n_reg, (int)h.width, (int)h.height, &mg->reg)) !=
	            RX_OK)
		goto out;
	if (!(mg->nearest = rx_alloc_array(px, sizeof(int32_t)))) {
		st = rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory", path);
		goto out;
	}
	memcpy(mg->nearest, p, px * sizeof(int32_t));
	/* Every index names a set pixel: the projection indexes with them. */
	for (size_t i = 0; i < px; i++)
		if (mg->nearest[i] < 0 || (size_t)mg->nearest[i] >= px ||
		    !((const unsigned char *)mg->mask.data)[mg->nearest[i]]) {
			st = rx_error(ctx, RX_ERR_FORMAT, "%s: nearest-pixel entry %zu is bad",
			              path, i);
			goto out;
		}
	if ((st = rx_map_garment_derive(ctx, mg)) != RX_OK)
		goto out;
	rx_map_garment_destroy(it->part);
	it->part = mg;
	it->g.prepared = mg;
	mg = NULL;
	st = RX_OK;
out:
	rx_map_garment_destroy(mg);
	free(buf);
	return st;
}
