/* Damaged recordings: one byte of a valid recording inverted at a time, over
 * every structure retex and OpenNI2 read (the file header, node and property
 * records, frame record headers, seek tables, the end), then opened and every
 * frame read. Each must either play or fail with a one-line message; none may
 * crash or hang (run under the sanitizer build too). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/fs.h"
#include "io/oni.h"
#include "io/oni_format.h"
#include "rxtest.h"

#define W      64
#define H      48
#define FRAMES 2

static char tmp[] = "/tmp/rx052.XXXXXX";

static void make(struct rx_ctx *ctx, const char *path)
{
	static const enum rx_oni_sensor ss[] = {RX_ONI_DEPTH, RX_ONI_COLOR, RX_ONI_IR};
	struct rx_image im[RX_ONI_SENSOR_COUNT];
	struct rx_oni_stream_desc d[RX_ONI_SENSOR_COUNT];
	struct rx_oni_writer *w = NULL;

	for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++) {
		struct rx_oni_stream_desc x = {ss[s], W, H, 30, 1.2, 0.9};
		d[s] = x;
	}
	RXT_OK(ctx, rx_image_alloc(ctx, &im[0], W, H, 1, RX_PIX_U16));
	RXT_OK(ctx, rx_image_alloc(ctx, &im[1], W, H, 3, RX_PIX_U8));
	RXT_OK(ctx, rx_image_alloc(ctx, &im[2], W, H, 1, RX_PIX_U16));
	RXT_OK(ctx, rx_oni_writer_create(ctx, path, d, RX_ONI_SENSOR_COUNT, &w));
	for (int f = 0; f < FRAMES && w; f++) {
		const struct rx_image *p[RX_ONI_SENSOR_COUNT] = {&im[0], &im[1], &im[2]};
		for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++)
			memset(im[s].data, 17 * (f + 1) + s, rx_image_bytes(&im[s]));
		RXT_OK(ctx, rx_oni_writer_add(ctx, w, p));
	}
	if (w)
		RXT_OK(ctx, rx_oni_writer_finish(ctx, w));
	rx_oni_writer_destroy(w);
	for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++)
		rx_image_free(&im[s]);
}

/* Opens path and reads every frame; the status of the first failure. */
static enum rx_status play(struct rx_ctx *ctx, const char *path)
{
	struct rx_oni *o = NULL;
	struct rx_oni_frameset fs;
	enum rx_status st = rx_oni_open(ctx, path, &o);

	for (long f = 0; st == RX_OK && f < rx_oni_frame_count(o); f++) {
		st = rx_oni_read(ctx, o, f, &fs);
		rx_oni_frameset_free(&fs);
	}
	rx_oni_close(o);
	return st;
}

static void damaged(struct rx_ctx *ctx, const uint8_t *good, size_t n, size_t off, int *played,
                    int *refused)
{
	char path[4096];
	uint8_t *b = malloc(n);
	enum rx_status st;
	const char *m;

	RXT_CHECK(b != NULL, "malloc");
	if (!b)
		return;
	memcpy(b, good, n);
	b[off] ^= 0xff;
	snprintf(path, sizeof(path), "%s/bad.oni", tmp);
	RXT_OK(NULL, rx_fs_write(NULL, path, b, n));
	free(b);
	st = play(ctx, path);
	m = rx_ctx_errmsg(ctx);
	if (st == RX_OK) {
		++*played;
		return;
	}
	++*refused;
	RXT_CHECK((st == RX_ERR_FORMAT || st == RX_ERR_IO || st == RX_ERR_UNSUPPORTED) && *m &&
	                  !strchr(m, '\n') && strstr(m, "bad.oni"),
	          "byte %zu: %s: %s", off, rx_status_str(st), m);
	rx_ctx_clear_error(ctx);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	char path[4096];
	void *buf = NULL;
	size_t n = 0, first_data = 0, tail;
	int played = 0, refused = 0;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "ctx");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	snprintf(path, sizeof(path), "%s/good.oni", tmp);
	make(ctx, path);
	RXT_REQUIRE(rx_fs_read(ctx, path, 16u << 20, &buf, &n) == RX_OK, "read back");
	RXT_CHECK(play(ctx, path) == RX_OK, "the good recording plays: %s", rx_ctx_errmsg(ctx));

	/* Where the first frame record starts: everything before is header,
	 * node and property records. */
	for (size_t pos = RX_ONI_FILE_HEADER_SIZE; pos + RX_ONI_RECORD_HEADER_SIZE <= n;) {
		const uint8_t *r = (const uint8_t *)buf + pos;
		if (rx_oni_get32(r + 4) == RX_ONI_REC_NEW_DATA) {
			first_data = pos;
			break;
		}
		pos += (size_t)rx_oni_get32(r + 12) + rx_oni_get32(r + 16);
	}
	RXT_REQUIRE(first_data > 100, "found the first frame at %zu", first_data);

	/* The header and declarations; the first frame record's header; the
	 * seek tables and the end (the last 3 * (28 + 28 + 3 * 20) + 28 bytes). */
	for (size_t off = 0; off < first_data; off += 3)
		damaged(ctx, buf, n, off, &played, &refused);
	for (size_t off = first_data; off < first_data + RX_ONI_RECORD_HEADER_SIZE + 12; off++)
		damaged(ctx, buf, n, off, &played, &refused);
	tail = 3 * (28 + 28 + (FRAMES + 1) * RX_ONI_SEEK_ENTRY_SIZE) + 28;
	for (size_t off = n - tail; off < n; off += 2)
		damaged(ctx, buf, n, off, &played, &refused);
	fprintf(stderr, "%d damaged recordings refused, %d still play\n", refused, played);
	RXT_CHECK(refused > played, "most damage is caught: %d refused, %d played", refused,
	          played);

	free(buf);
	rx_fs_remove_tree(NULL, tmp);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
