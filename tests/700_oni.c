/* .oni recordings: what retex writes, OpenNI2's own file driver plays back
 * byte for byte (depth, colour, IR), with the right frame count and seeking;
 * truncated and corrupted recordings, one without depth, a frame past the
 * end are each refused with a clear message. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/fs.h"
#include "io/oni.h"
#include "rxtest.h"

#define W      64
#define H      48
#define FRAMES 5

static char tmp[] = "/tmp/rx050.XXXXXX";
static struct rx_image frames[FRAMES][RX_ONI_SENSOR_COUNT];

/* Frame contents from a small generator, different in every frame, stream
 * and pixel, so a frame from the wrong set or stream cannot match. */
static uint32_t next(uint32_t *s)
{
	*s ^= *s << 13;
	*s ^= *s >> 17;
	*s ^= *s << 5;
	return *s;
}

static void make_frames(struct rx_ctx *ctx)
{
	uint32_t seed = 12345;

	for (int f = 0; f < FRAMES; f++) {
		RXT_OK(ctx, rx_image_alloc(ctx, &frames[f][RX_ONI_DEPTH], W, H, 1, RX_PIX_U16));
		RXT_OK(ctx, rx_image_alloc(ctx, &frames[f][RX_ONI_COLOR], W, H, 3, RX_PIX_U8));
		RXT_OK(ctx, rx_image_alloc(ctx, &frames[f][RX_ONI_IR], W, H, 1, RX_PIX_U16));
		for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++) {
			uint8_t *p = frames[f][s].data;
			for (size_t i = 0; i < rx_image_bytes(&frames[f][s]); i++)
				p[i] = (uint8_t)next(&seed);
		}
	}
}

static void path(char *out, const char *name)
{
	snprintf(out, 4096, "%s/%s", tmp, name);
}

static struct rx_oni_stream_desc desc(enum rx_oni_sensor s)
{
	struct rx_oni_stream_desc d = {s, W, H, 30, 1.2, 0.9};
	return d;
}

/* Writes frames[0..n) of the given streams (in that order) to name. */
static enum rx_status record(struct rx_ctx *ctx, const char *name, const enum rx_oni_sensor *ss,
                             int ns, int n)
{
	struct rx_oni_stream_desc d[RX_ONI_SENSOR_COUNT];
	struct rx_oni_writer *w = NULL;
	enum rx_status st;
	char p[4096];

	path(p, name);
	for (int i = 0; i < ns; i++)
		d[i] = desc(ss[i]);
	st = rx_oni_writer_create(ctx, p, d, ns, &w);
	for (int f = 0; f < n && st == RX_OK; f++) {
		const struct rx_image *im[RX_ONI_SENSOR_COUNT];
		for (int i = 0; i < ns; i++)
			im[i] = &frames[f][ss[i]];
		st = rx_oni_writer_add(ctx, w, im);
	}
	if (st == RX_OK)
		st = rx_oni_writer_finish(ctx, w);
	rx_oni_writer_destroy(w);
	return st;
}

static int same(const struct rx_image *a, const struct rx_image *b)
{
	return a->data && b->data && a->width == b->width && a->height == b->height &&
	       a->channels == b->channels && a->type == b->type &&
	       memcmp(a->data, b->data, rx_image_bytes(a)) == 0;
}

static void check_frame(struct rx_ctx *ctx, struct rx_oni *o, long f)
{
	struct rx_oni_frameset fs;
	enum rx_status st = rx_oni_read(ctx, o, f, &fs);

	RXT_CHECK(st == RX_OK, "read frame %ld: %s", f, rx_ctx_errmsg(ctx));
	if (st != RX_OK)
		return;
	RXT_CHECK(fs.index == f, "index %ld", fs.index);
	for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++)
		RXT_CHECK(same(&fs.img[s], &frames[f][s]), "frame %ld %s byte-identical", f,
		          rx_oni_sensor_name((enum rx_oni_sensor)s));
	RXT_CHECK(fs.timestamp[RX_ONI_DEPTH] == (uint64_t)(f + 1) * 33333, "timestamp %llu",
	          (unsigned long long)fs.timestamp[RX_ONI_DEPTH]);
	rx_oni_frameset_free(&fs);
}

/* Opening must fail with st and a message containing what. */
static void refused(struct rx_ctx *ctx, const char *name, enum rx_status want, const char *what)
{
	struct rx_oni *o = NULL;
	char p[4096];
	enum rx_status st;

	path(p, name);
	st = rx_oni_open(ctx, p, &o);
	RXT_CHECK(st == want && o == NULL && strstr(rx_ctx_errmsg(ctx), what) &&
	                  strstr(rx_ctx_errmsg(ctx), name),
	          "%s: %s, want %s with '%s': %s", name, rx_status_str(st), rx_status_str(want),
	          what, rx_ctx_errmsg(ctx));
	rx_oni_close(o);
}

static void write_bytes(const char *name, const void *buf, size_t n)
{
	char p[4096];
	path(p, name);
	RXT_OK(NULL, rx_fs_write(NULL, p, buf, n));
}

static void bad_files(struct rx_ctx *ctx, const uint8_t *good, size_t n)
{
	uint8_t *b = malloc(n);
	/* Cuts: inside the header, the first record, a frame, the seek tables,
	 * the end record. */
	size_t cuts[] = {10, 30, n / 2, n - 200, n - 28, n - 1};

	RXT_CHECK(b != NULL, "malloc");
	if (!b)
		return;
	for (size_t i = 0; i < sizeof(cuts) / sizeof(cuts[0]); i++) {
		char name[64];
		snprintf(name, sizeof(name), "cut%zu.oni", i);
		write_bytes(name, good, cuts[i]);
		refused(ctx, name, RX_ERR_FORMAT, "truncated");
	}
	memcpy(b, good, n);
	b[1] = 'X';
	write_bytes("magic.oni", b, n);
	refused(ctx, "magic.oni", RX_ERR_FORMAT, "not an OpenNI recording");
	memcpy(b, good, n);
	b[24] ^= 0xff; /* first record's magic */
	write_bytes("rec.oni", b, n);
	refused(ctx, "rec.oni", RX_ERR_FORMAT, "corrupted");
	memcpy(b, good, n);
	b[24 + 19] = 0x7f; /* first record's payload size: 2 GB */
	write_bytes("size.oni", b, n);
	refused(ctx, "size.oni", RX_ERR_FORMAT, "corrupted");
	memcpy(b, good, n);
	b[n - 28 - 20 + 12] ^= 0x10; /* the last seek table's last frame position */
	write_bytes("seek.oni", b, n);
	refused(ctx, "seek.oni", RX_ERR_FORMAT, "seek table");
	memcpy(b, good, n);
	b[20] = 200; /* node count */
	write_bytes("nodes.oni", b, n);
	refused(ctx, "nodes.oni", RX_ERR_FORMAT, "nodes");
	free(b);
}

int main(void)
{
	static const enum rx_oni_sensor all[] = {RX_ONI_DEPTH, RX_ONI_COLOR, RX_ONI_IR};
	static const enum rx_oni_sensor no_depth[] = {RX_ONI_COLOR, RX_ONI_IR};
	struct rx_ctx *ctx = NULL;
	struct rx_oni *o = NULL;
	struct rx_oni_frameset fs;
	struct rx_intrinsics k;
	char p[4096];
	void *good = NULL;
	size_t n = 0;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "ctx");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	make_frames(ctx);

	/* Streams in another order than the sensors: the order must not matter. */
	{
		static const enum rx_oni_sensor mixed[] = {RX_ONI_IR, RX_ONI_DEPTH, RX_ONI_COLOR};
		RXT_OK(ctx, record(ctx, "all.oni", mixed, 3, FRAMES));
	}
	path(p, "all.oni");
	RXT_OK(ctx, rx_oni_open(ctx, p, &o));
	RXT_REQUIRE(o != NULL, "opened: %s", rx_ctx_errmsg(ctx));
	RXT_CHECK(rx_oni_is_recording(o), "a recording");
	RXT_CHECK(rx_oni_frame_count(o) == FRAMES, "%ld frames", rx_oni_frame_count(o));
	for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++) {
		const struct rx_oni_stream_info *in = rx_oni_stream(o, (enum rx_oni_sensor)s);
		RXT_CHECK(in->present && in->mode.width == W && in->mode.height == H &&
		                  in->mode.fps == 30 && in->n_modes == 1 &&
		                  in->modes[0].width == W && fabs(in->hfov - 1.2) < 1e-6 &&
		                  fabs(in->vfov - 0.9) < 1e-6,
		          "%s stream %dx%d@%d, %d modes, fov %g %g",
		          rx_oni_sensor_name((enum rx_oni_sensor)s), in->mode.width,
		          in->mode.height, in->mode.fps, in->n_modes, in->hfov, in->vfov);
	}
	{
		const char *what = NULL;
		RXT_CHECK(rx_oni_registration(o, &what) == 0 && what && strstr(what, "recording"),
		          "registration reported: %s", what ? what : "(none)");
	}
	RXT_OK(ctx, rx_oni_intrinsics(ctx, o, &k));
	RXT_CHECK(fabs(k.fx - W / (2 * tan(0.6))) < 1e-4 && fabs(k.cx - (W - 1) / 2.0) < 1e-12,
	          "intrinsics from the field of view: fx %g cx %g", k.fx, k.cx);
	/* In order, then seeking back and forth, the same frame twice, the ends. */
	for (long f = 0; f < FRAMES; f++)
		check_frame(ctx, o, f);
	{
		static const long order[] = {3, 1, 1, 4, 0, 0, 2, 4, 4};
		for (size_t i = 0; i < sizeof(order) / sizeof(order[0]); i++)
			check_frame(ctx, o, order[i]);
	}
	RXT_CHECK(rx_oni_read(ctx, o, FRAMES, &fs) == RX_ERR_INVALID_ARG &&
	                  strstr(rx_ctx_errmsg(ctx), "frames 0..4"),
	          "past the end: %s", rx_ctx_errmsg(ctx));
	RXT_CHECK(rx_oni_read(ctx, o, -1, &fs) == RX_ERR_INVALID_ARG, "negative index");
	check_frame(ctx, o, 2); /* still usable */
	rx_oni_close(o);
	o = NULL;

	/* One frame set only: seeking to it again and again. */
	RXT_OK(ctx, record(ctx, "one.oni", all, 3, 1));
	path(p, "one.oni");
	RXT_OK(ctx, rx_oni_open(ctx, p, &o));
	if (o) {
		RXT_CHECK(rx_oni_frame_count(o) == 1, "1 frame");
		check_frame(ctx, o, 0);
		check_frame(ctx, o, 0);
		rx_oni_close(o);
		o = NULL;
	}

	/* Depth only is a recording; colour and IR without depth is not one retex reads. */
	RXT_OK(ctx, record(ctx, "depth.oni", all, 1, 2));
	path(p, "depth.oni");
	RXT_OK(ctx, rx_oni_open(ctx, p, &o));
	if (o) {
		RXT_CHECK(rx_oni_read(ctx, o, 1, &fs) == RX_OK &&
		                  same(&fs.img[RX_ONI_DEPTH], &frames[1][RX_ONI_DEPTH]) &&
		                  !fs.img[RX_ONI_COLOR].data && !fs.img[RX_ONI_IR].data,
		          "depth only: %s", rx_ctx_errmsg(ctx));
		rx_oni_frameset_free(&fs);
		rx_oni_close(o);
		o = NULL;
	}
	RXT_OK(ctx, record(ctx, "nodepth.oni", no_depth, 2, 2));
	refused(ctx, "nodepth.oni", RX_ERR_FORMAT, "no depth stream");
	refused(ctx, "missing.oni", RX_ERR_IO, "cannot open");

	path(p, "all.oni");
	RXT_OK(ctx, rx_fs_read(ctx, p, 64u << 20, &good, &n));
	if (good)
		bad_files(ctx, good, n);
	free(good);

	/* The writer refuses what the player could not play and leaves nothing. */
	{
		struct rx_oni_stream_desc d = desc(RX_ONI_DEPTH);
		struct rx_oni_writer *w = NULL;
		const struct rx_image *im[1] = {&frames[0][RX_ONI_COLOR]};
		struct stat sb;
		path(p, "w.oni");
		RXT_OK(ctx, rx_oni_writer_create(ctx, p, &d, 1, &w));
		RXT_CHECK(w && rx_oni_writer_add(ctx, w, im) == RX_ERR_INVALID_ARG,
		          "colour image for a depth stream");
		RXT_CHECK(w && rx_oni_writer_finish(ctx, w) == RX_ERR_INVALID_ARG, "no frames: %s",
		          rx_ctx_errmsg(ctx));
		rx_oni_writer_destroy(w);
		RXT_CHECK(stat(p, &sb) != 0, "nothing written");
		d.sensor = RX_ONI_COLOR;
		d.width = 1601;
		d.height = 1200;
		w = NULL;
		RXT_CHECK(rx_oni_writer_create(ctx, p, &d, 1, &w) == RX_ERR_LIMIT && !w,
		          "too large for the player: %s", rx_ctx_errmsg(ctx));
	}

	for (int f = 0; f < FRAMES; f++)
		for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++)
			rx_image_free(&frames[f][s]);
	rx_fs_remove_tree(NULL, tmp);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
