/* The .oni writer: the layout OpenNI2's own recorder produces (oni_format.h),
 * uncompressed, so OpenNI2's file driver plays what retex writes. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <OniCEnums.h>

#include "io/oni.h"
#include "io/oni_format.h"

/* OpenNI 1 pixel formats, still read by the file driver ("xnPixelFormat"). */
#define XN_PIXEL_FORMAT_RGB24            1
#define XN_PIXEL_FORMAT_GRAYSCALE_16_BIT 4

/* Seek tables must fit one player record (oni_format.h). */
#define MAX_FRAMES ((RX_ONI_RECORD_MAX - RX_ONI_RECORD_HEADER_SIZE) / RX_ONI_SEEK_ENTRY_SIZE - 1)

struct seek_entry {
	uint64_t ts, pos;
};

struct wstream {
	struct rx_oni_stream_desc d;
	uint32_t node;      /* 1-based node id */
	size_t bytes;       /* one frame */
	uint64_t added_pos; /* NODE_ADDED record, patched at the end */
	uint64_t begin_pos; /* NODE_DATA_BEGIN record, patched at the end */
	uint64_t last_data; /* previous NEW_DATA record (its undo position) */
	uint64_t last_ts;
	struct seek_entry *seek; /* one per frame */
};

struct rx_oni_writer {
	char path[4096];
	char tmp[4096 + 16];
	FILE *f;
	int n;
	struct wstream s[RX_ONI_SENSOR_COUNT];
	int order[RX_ONI_SENSOR_COUNT]; /* streams in record order within a set */
	long frames, cap;
	uint64_t period_us;
	int failed, finished;
};

static const char *node_name(enum rx_oni_sensor s)
{
	return s == RX_ONI_DEPTH ? "Depth" : s == RX_ONI_COLOR ? "Image" : "IR";
}

/* OpenNI2's player, seeking through the depth stream, finds the other
 * streams' frames by the highest timestamp *below* the depth frame's (on an
 * exact match it takes the entry before), so within a frame set colour and
 * IR are stamped 1 and 2 microseconds before depth. */
static uint64_t ts_offset(enum rx_oni_sensor s)
{
	return s == RX_ONI_DEPTH ? 0 : s == RX_ONI_COLOR ? 1 : 2;
}

static enum rx_status put(struct rx_ctx *ctx, struct rx_oni_writer *w, const void *p, size_t n)
{
	if (n && (RX_FAULT("fwrite") ? (errno = ENOSPC, 1) : fwrite(p, 1, n, w->f) != n)) {
		w->failed = 1;
		return rx_error(ctx, RX_ERR_IO, "%s: write failed: %s", w->path, strerror(errno));
	}
	return RX_OK;
}

static enum rx_status tell(struct rx_ctx *ctx, struct rx_oni_writer *w, uint64_t *pos)
{
	long p = ftell(w->f);

	if (p < 0) {
		w->failed = 1;
		return rx_error(ctx, RX_ERR_IO, "%s: ftell: %s", w->path, strerror(errno));
	}
	*pos = (uint64_t)p;
	return RX_OK;
}

/* A record assembled in buf (fields only; payloads are written after). */
struct rec {
	uint8_t buf[512];
	size_t len;
};

static void rec_begin(struct rec *r, uint32_t type, uint32_t node, uint64_t undo)
{
	memset(r->buf, 0, RX_ONI_RECORD_HEADER_SIZE);
	rx_oni_put32(r->buf, RX_ONI_RECORD_MAGIC);
	rx_oni_put32(r->buf + 4, type);
	rx_oni_put32(r->buf + 8, node);
	rx_oni_put64(r->buf + 20, undo);
	r->len = RX_ONI_RECORD_HEADER_SIZE;
}
/* Callers only add short names and small fields, well inside buf. */
static void rec_bytes(struct rec *r, const void *p, size_t n)
{
	memcpy(r->buf + r->len, p, n);
	r->len += n;
}
static void rec_u32(struct rec *r, uint32_t v)
{
	rx_oni_put32(r->buf + r->len, v);
	r->len += 4;
}
static void rec_u64(struct rec *r, uint64_t v)
{
	rx_oni_put64(r->buf + r->len, v);
	r->len += 8;
}
static void rec_str(struct rec *r, const char *s)
{
	size_t n = strlen(s) + 1;
	rec_u32(r, (uint32_t)n);
	rec_bytes(r, s, n);
}
/* Fills in the sizes: the fields size counts the header. */
static void rec_close(struct rec *r, uint32_t payload)
{
	rx_oni_put32(r->buf + 12, (uint32_t)r->len);
	rx_oni_put32(r->buf + 16, payload);
}
static enum rx_status rec_write(struct rx_ctx *ctx, struct rx_oni_writer *w, struct rec *r,
                                uint32_t payload)
{
	rec_close(r, payload);
	return put(ctx, w, r->buf, r->len);
}

static enum rx_status int_prop(struct rx_ctx *ctx, struct rx_oni_writer *w, uint32_t node,
                               const char *name, uint64_t v)
{
	struct rec r;
	rec_begin(&r, RX_ONI_REC_INT_PROPERTY, node, 0);
	rec_str(&r, name);
	rec_u32(&r, 8);
	rec_u64(&r, v);
	return rec_write(ctx, w, &r, 0);
}

static enum rx_status gen_prop(struct rx_ctx *ctx, struct rx_oni_writer *w, uint32_t node,
                               const char *name, const uint8_t *data, uint32_t n)
{
	struct rec r;
	rec_begin(&r, RX_ONI_REC_GENERAL_PROPERTY, node, 0);
	rec_str(&r, name);
	rec_u32(&r, n);
	rec_bytes(&r, data, n);
	return rec_write(ctx, w, &r, 0);
}

static void node_added(struct rec *r, const struct wstream *s, uint32_t frames, uint64_t max_ts,
                       uint64_t seek_pos)
{
	rec_begin(r, RX_ONI_REC_NODE_ADDED, s->node, 0);
	rec_str(r, node_name(s->d.sensor));
	rec_u32(r, s->d.sensor == RX_ONI_DEPTH   ? RX_ONI_NODE_DEPTH
	           : s->d.sensor == RX_ONI_COLOR ? RX_ONI_NODE_IMAGE
	                                         : RX_ONI_NODE_IR);
	rec_u32(r, RX_ONI_CODEC_NONE);
	rec_u32(r, frames);
	rec_u64(r, 0);
	rec_u64(r, max_ts);
	rec_u64(r, seek_pos);
}

static void data_begin(struct rec *r, const struct wstream *s, uint32_t frames, uint64_t max_ts)
{
	rec_begin(r, RX_ONI_REC_NODE_DATA_BEGIN, s->node, 0);
	rec_u32(r, frames);
	rec_u64(r, max_ts);
}

/* The node and the properties OpenNI2's recorder writes for a stream, in its
 * order: the player builds the stream's video mode from them. */
static enum rx_status declare(struct rx_ctx *ctx, struct rx_oni_writer *w, struct wstream *s)
{
	int depth = s->d.sensor == RX_ONI_DEPTH, color = s->d.sensor == RX_ONI_COLOR;
	uint8_t mode[12], fov[16], pf[4] = {0}, crop[12] = {0};
	double hv[2] = {s->d.hfov, s->d.vfov};
	enum rx_status st;
	struct rec r;

	rx_oni_put32(mode, (uint32_t)s->d.width);
	rx_oni_put32(mode + 4, (uint32_t)s->d.height);
	rx_oni_put32(mode + 8, (uint32_t)s->d.fps);
	for (int i = 0; i < 2; i++) {
		uint64_t bits;
		memcpy(&bits, &hv[i], 8);
		rx_oni_put64(fov + 8 * i, bits);
	}
	/* XnCropping: enabled (int), x, y, width, height (u16). Off, but the
	 * player drops every frame of a stream that has no cropping state. */
	rx_oni_put16(crop + 8, (uint16_t)s->d.width);
	rx_oni_put16(crop + 10, (uint16_t)s->d.height);
	/* XnSupportedPixelFormats: a bit field, RGB24 bit 0, gray16 bit 3. */
	pf[0] = color ? 0x01 : 0x08;
	if ((st = tell(ctx, w, &s->added_pos)) != RX_OK)
		return st;
	node_added(&r, s, UINT32_MAX, UINT64_MAX, 0);
	if ((st = rec_write(ctx, w, &r, 0)) != RX_OK ||
	    (st = int_prop(ctx, w, s->node, "oniRequiredFrameSize", s->bytes)) != RX_OK ||
	    (st = int_prop(ctx, w, s->node, "xnIsGenerating", 1)) != RX_OK ||
	    (depth && (st = int_prop(ctx, w, s->node, "xnDeviceMaxDepth", 65535)) != RX_OK) ||
	    (st = int_prop(ctx, w, s->node, "xnSupportedMapOutputModesCount", 1)) != RX_OK ||
	    (st = gen_prop(ctx, w, s->node, "xnSupportedMapOutputModes", mode, 12)) != RX_OK ||
	    (st = gen_prop(ctx, w, s->node, "xnMapOutputMode", mode, 12)) != RX_OK ||
	    (st = gen_prop(ctx, w, s->node, "xnSupportedPixelFormats", pf, 4)) != RX_OK ||
	    (st = int_prop(ctx, w, s->node, "xnPixelFormat",
	                   color ? XN_PIXEL_FORMAT_RGB24 : XN_PIXEL_FORMAT_GRAYSCALE_16_BIT)) !=
	            RX_OK ||
	    (st = int_prop(ctx, w, s->node, "oniPixelFormat",
	                   depth   ? ONI_PIXEL_FORMAT_DEPTH_1_MM
	                   : color ? ONI_PIXEL_FORMAT_RGB888
	                           : ONI_PIXEL_FORMAT_GRAY16)) != RX_OK ||
	    (st = gen_prop(ctx, w, s->node, "xnFOV", fov, 16)) != RX_OK ||
	    (st = gen_prop(ctx, w, s->node, "xnCropping", crop, 12)) != RX_OK)
		return st;
	rec_begin(&r, RX_ONI_REC_NODE_STATE_READY, s->node, 0);
	return rec_write(ctx, w, &r, 0);
}

static enum rx_status check_desc(struct rx_ctx *ctx, const char *path,
                                 const struct rx_oni_stream_desc *d, uint32_t seen, size_t *bytes)
{
	size_t px = d->sensor == RX_ONI_COLOR ? 3 : 2;

	if ((unsigned)d->sensor >= RX_ONI_SENSOR_COUNT)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: stream sensor %d unknown", path,
		                (int)d->sensor);
	if (seen & (1u << d->sensor))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: %s stream given twice", path,
		                rx_oni_sensor_name(d->sensor));
	if (d->width < 1 || d->height < 1 || d->width > RX_IMAGE_MAX_SIDE ||
	    d->height > RX_IMAGE_MAX_SIDE)
		return rx_error(
		        ctx, RX_ERR_INVALID_ARG, "%s: %s stream size %dx%d: each side 1..%d", path,
		        rx_oni_sensor_name(d->sensor), d->width, d->height, RX_IMAGE_MAX_SIDE);
	*bytes = (size_t)d->width * (size_t)d->height * px;
	if (*bytes > RX_ONI_PLAYER_DATA_MAX)
		return rx_error(ctx, RX_ERR_LIMIT,
		                "%s: %s stream %dx%d: %zu bytes a frame, OpenNI2 plays at most %u",
		                path, rx_oni_sensor_name(d->sensor), d->width, d->height, *bytes,
		                RX_ONI_PLAYER_DATA_MAX);
	if (d->fps < 1 || d->fps > 1000)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: %s stream fps %d: must be 1..1000",
		                path, rx_oni_sensor_name(d->sensor), d->fps);
	if (!(d->hfov > 0 && d->hfov < M_PI && d->vfov > 0 && d->vfov < M_PI))
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "%s: %s stream field of view %g x %g rad: must be in (0, pi)", path,
		                rx_oni_sensor_name(d->sensor), d->hfov, d->vfov);
	return RX_OK;
}

enum rx_status rx_oni_writer_create(struct rx_ctx *ctx, const char *path,
                                    const struct rx_oni_stream_desc *streams, int n,
                                    struct rx_oni_writer **out)
{
	enum rx_status st = RX_OK;
	struct rx_oni_writer *w = NULL;
	uint8_t hdr[RX_ONI_FILE_HEADER_SIZE] = {'N', 'I', '1', '0', 1, 0};
	uint32_t seen = 0;
	int fd, k = 0;

	*out = NULL;
	if (!path || !*path || n < 1 || n > RX_ONI_SENSOR_COUNT || !streams)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: a recording needs 1..%d streams",
		                path ? path : "(null)", RX_ONI_SENSOR_COUNT);
	w = rx_alloc_array(1, sizeof(*w));
	if (!w)
		return rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory", path);
	if (snprintf(w->path, sizeof(w->path), "%s", path) >= (int)sizeof(w->path)) {
		st = rx_error(ctx, RX_ERR_LIMIT, "path too long: %s", path);
		goto fail;
	}
	for (int i = 0; i < n; i++) {
		struct wstream *s = &w->s[i];
		if ((st = check_desc(ctx, path, &streams[i], seen, &s->bytes)) != RX_OK)
			goto fail;
		seen |= 1u << streams[i].sensor;
		s->d = streams[i];
		s->node = (uint32_t)i + 1;
		if (s->d.fps != streams[0].fps) {
			st = rx_error(ctx, RX_ERR_INVALID_ARG,
			              "%s: all streams need one frame rate (%d and %d fps)", path,
			              streams[0].fps, s->d.fps);
			goto fail;
		}
	}
	w->n = n;
	/* Record order within a frame set follows the timestamps: IR, colour, depth. */
	for (int sensor = RX_ONI_SENSOR_COUNT - 1; sensor >= 0; sensor--)
		for (int i = 0; i < n; i++)
			if ((int)w->s[i].d.sensor == sensor)
				w->order[k++] = i;
	w->period_us = (uint64_t)llround(1e6 / streams[0].fps);
	snprintf(w->tmp, sizeof(w->tmp), "%s.tmp.XXXXXX", w->path);
	fd = mkstemp(w->tmp);
	if (fd < 0) {
		w->tmp[0] = '\0';
		st = rx_error(ctx, RX_ERR_IO, "%s: cannot create: %s", path, strerror(errno));
		goto fail;
	}
	{
		/* mkstemp makes the file private; a recording gets the usual mode. */
		mode_t um = umask(0);
		umask(um);
		fchmod(fd, 0666 & ~um);
	}
	w->f = fdopen(fd, "wb");
	if (!w->f) {
		close(fd);
		st = rx_error(ctx, RX_ERR_IO, "%s: fdopen: %s", path, strerror(errno));
		goto fail;
	}
	/* The header is patched with the largest timestamp and node id at the end. */
	if ((st = put(ctx, w, hdr, sizeof(hdr))) != RX_OK)
		goto fail;
	for (int i = 0; i < n; i++)
		if ((st = declare(ctx, w, &w->s[i])) != RX_OK)
			goto fail;
	for (int i = 0; i < n; i++) {
		struct rec r;
		if ((st = tell(ctx, w, &w->s[i].begin_pos)) != RX_OK)
			goto fail;
		data_begin(&r, &w->s[i], UINT32_MAX, UINT64_MAX);
		if ((st = rec_write(ctx, w, &r, 0)) != RX_OK)
			goto fail;
	}
	*out = w;
	return RX_OK;
fail:
	rx_oni_writer_destroy(w);
	return st;
}

static enum rx_status check_frame(struct rx_ctx *ctx, const struct rx_oni_writer *w,
                                  const struct wstream *s, const struct rx_image *im)
{
	int ch = s->d.sensor == RX_ONI_COLOR ? 3 : 1;
	enum rx_pixtype t = s->d.sensor == RX_ONI_COLOR ? RX_PIX_U8 : RX_PIX_U16;

	if (!im || !im->data)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: frame %ld: no %s image", w->path,
		                w->frames, rx_oni_sensor_name(s->d.sensor));
	if (im->width != s->d.width || im->height != s->d.height || im->channels != ch ||
	    im->type != t)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "%s: frame %ld: %s image %dx%d, %d-bit %d-channel; the stream "
		                "is %dx%d, %d-bit %d-channel",
		                w->path, w->frames, rx_oni_sensor_name(s->d.sensor), im->width,
		                im->height, 8 * (int)im->type, im->channels, s->d.width,
		                s->d.height, 8 * (int)t, ch);
	return RX_OK;
}

enum rx_status rx_oni_writer_add(struct rx_ctx *ctx, struct rx_oni_writer *w,
                                 const struct rx_image *const *frames)
{
	enum rx_status st;

	if (!w || w->failed || w->finished)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: writer not usable",
		                w ? w->path : "(null)");
	if (w->frames >= (long)MAX_FRAMES)
		return rx_error(ctx, RX_ERR_LIMIT, "%s: more than %ld frames", w->path,
		                (long)MAX_FRAMES);
	for (int i = 0; i < w->n; i++)
		if ((st = check_frame(ctx, w, &w->s[i], frames[i])) != RX_OK)
			return st;
	if (w->frames == w->cap) {
		long cap = w->cap ? 2 * w->cap : 64;
		for (int i = 0; i < w->n; i++) {
			struct seek_entry *e = rx_alloc_array((size_t)cap, sizeof(*e));
			if (!e)
				return rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory", w->path);
			if (w->s[i].seek)
				memcpy(e, w->s[i].seek, (size_t)w->frames * sizeof(*e));
			free(w->s[i].seek);
			w->s[i].seek = e;
		}
		w->cap = cap;
	}
	for (int k = 0; k < w->n; k++) {
		struct wstream *s = &w->s[w->order[k]];
		uint64_t pos = 0,
		         ts = (uint64_t)(w->frames + 1) * w->period_us - ts_offset(s->d.sensor);
		struct rec r;
		if ((st = tell(ctx, w, &pos)) != RX_OK)
			return st;
		rec_begin(&r, RX_ONI_REC_NEW_DATA, s->node, s->last_data);
		rec_u64(&r, ts);
		rec_u32(&r, (uint32_t)w->frames + 1);
		/* Samples go as they lie in memory: little-endian, as the player reads. */
		if ((st = rec_write(ctx, w, &r, (uint32_t)s->bytes)) != RX_OK ||
		    (st = put(ctx, w, frames[w->order[k]]->data, s->bytes)) != RX_OK)
			return st;
		s->last_data = pos;
		s->last_ts = ts;
		s->seek[w->frames].ts = ts;
		s->seek[w->frames].pos = pos;
	}
	w->frames++;
	return RX_OK;
}

/* Rewrites a fixed-size record at pos and returns to the end. */
static enum rx_status patch(struct rx_ctx *ctx, struct rx_oni_writer *w, uint64_t pos,
                            const void *p, size_t n)
{
	if (fseek(w->f, (long)pos, SEEK_SET) != 0 ||
	    (RX_FAULT("fwrite") ? (errno = ENOSPC, 1) : fwrite(p, 1, n, w->f) != n) ||
	    fseek(w->f, 0, SEEK_END) != 0) {
		w->failed = 1;
		return rx_error(ctx, RX_ERR_IO, "%s: rewrite failed: %s", w->path, strerror(errno));
	}
	return RX_OK;
}

static enum rx_status seek_table(struct rx_ctx *ctx, struct rx_oni_writer *w, struct wstream *s,
                                 uint64_t *table_pos)
{
	uint8_t e[RX_ONI_SEEK_ENTRY_SIZE] = {0};
	enum rx_status st;
	struct rec r;

	rec_begin(&r, RX_ONI_REC_NODE_REMOVED, s->node, s->added_pos);
	if ((st = rec_write(ctx, w, &r, 0)) != RX_OK || (st = tell(ctx, w, table_pos)) != RX_OK)
		return st;
	/* Entry 0 is empty: recorded frames are numbered from 1. Every frame has
	 * configuration 0 (no property changes during the recording). */
	rec_begin(&r, RX_ONI_REC_SEEK_TABLE, s->node, 0);
	if ((st = rec_write(ctx, w, &r, (uint32_t)((w->frames + 1) * RX_ONI_SEEK_ENTRY_SIZE))) !=
	            RX_OK ||
	    (st = put(ctx, w, e, sizeof(e))) != RX_OK)
		return st;
	for (long i = 0; i < w->frames; i++) {
		rx_oni_put64(e, s->seek[i].ts);
		rx_oni_put64(e + 12, s->seek[i].pos);
		if ((st = put(ctx, w, e, sizeof(e))) != RX_OK)
			return st;
	}
	return RX_OK;
}

enum rx_status rx_oni_writer_finish(struct rx_ctx *ctx, struct rx_oni_writer *w)
{
	uint8_t hdr[RX_ONI_FILE_HEADER_SIZE] = {'N', 'I', '1', '0', 1, 0};
	uint64_t max_ts = 0;
	enum rx_status st;
	struct rec r;
	FILE *f;

	if (!w || w->failed || w->finished)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: writer not usable",
		                w ? w->path : "(null)");
	if (w->frames == 0)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: a recording needs a frame", w->path);
	for (int i = 0; i < w->n; i++) {
		struct wstream *s = &w->s[i];
		uint64_t table = 0;
		if ((st = seek_table(ctx, w, s, &table)) != RX_OK)
			return st;
		node_added(&r, s, (uint32_t)w->frames, s->last_ts, table);
		rec_close(&r, 0);
		if ((st = patch(ctx, w, s->added_pos, r.buf, r.len)) != RX_OK)
			return st;
		data_begin(&r, s, (uint32_t)w->frames, s->last_ts);
		rec_close(&r, 0);
		if ((st = patch(ctx, w, s->begin_pos, r.buf, r.len)) != RX_OK)
			return st;
		if (s->last_ts > max_ts)
			max_ts = s->last_ts;
	}
	rec_begin(&r, RX_ONI_REC_END, 0, 0);
	if ((st = rec_write(ctx, w, &r, 0)) != RX_OK)
		return st;
	rx_oni_put16(hdr + 6, 1); /* version 1.0.1.0: 64-bit file positions */
	rx_oni_put64(hdr + 12, max_ts);
	rx_oni_put32(hdr + 20, (uint32_t)w->n);
	if ((st = patch(ctx, w, 0, hdr, sizeof(hdr))) != RX_OK)
		return st;
	f = w->f;
	w->f = NULL;
	if (fflush(f) != 0 || fsync(fileno(f)) != 0) {
		fclose(f);
		w->failed = 1;
		return rx_error(ctx, RX_ERR_IO, "%s: flush failed: %s", w->path, strerror(errno));
	}
	if (fclose(f) != 0 || rename(w->tmp, w->path) != 0) {
		w->failed = 1;
		return rx_error(ctx, RX_ERR_IO, "%s: cannot write: %s", w->path, strerror(errno));
	}
	w->tmp[0] = '\0';
	w->finished = 1;
	return RX_OK;
}

void rx_oni_writer_destroy(struct rx_oni_writer *w)
{
	if (!w)
		return;
	if (w->f)
		fclose(w->f);
	if (w->tmp[0])
		unlink(w->tmp);
	for (int i = 0; i < RX_ONI_SENSOR_COUNT; i++)
		free(w->s[i].seek);
	free(w);
}
