/* Core: status strings, context error messages, checked sizes, fs writes,
 * the pair sort, PNG encoding (read back by OpenCV's libpng: every sample
 * type, channel count and a few sizes). */
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/fs.h"
#include "core/image.h"
#include "core/sort.h"
#include "io/imageio.h"
#include "rxtest.h"

static int major_cmp; /* the member qsort's reference compares first */

static int pair_cmp(const void *a, const void *b)
{
	const uint32_t *x = a, *y = b;

	if (x[major_cmp] != y[major_cmp])
		return x[major_cmp] < y[major_cmp] ? -1 : 1;
	return x[!major_cmp] < y[!major_cmp] ? -1 : x[!major_cmp] > y[!major_cmp];
}

/* rx_sort_pairs_u32 against qsort, by either member, with repeated pairs
 * and keys up to nkeys - 1. */
static void check_sort(void)
{
	enum { N = 5000, KEYS = 97 };
	static uint32_t p[2 * N], q[2 * N];
	uint32_t lcg = 12345;

	for (int major = 0; major < 2; major++) {
		for (int k = 0; k < 2 * N; k++) {
			lcg = lcg * 1664525u + 1013904223u;
			p[k] = q[k] = (lcg >> 8) % KEYS;
		}
		p[0] = q[0] = KEYS - 1;
		RXT_CHECK(rx_sort_pairs_u32(p, N, KEYS, major) == 0, "sort");
		major_cmp = major;
		qsort(q, N, 2 * sizeof(uint32_t), pair_cmp);
		RXT_CHECK(memcmp(p, q, sizeof(p)) == 0, "pairs by member %d as qsort", major);
	}
	p[0] = 3;
	p[1] = 1;
	RXT_CHECK(rx_sort_pairs_u32(p, 1, 4, 0) == 0 && p[0] == 3 && p[1] == 1, "one pair");
	RXT_CHECK(rx_sort_pairs_u32(NULL, 0, 4, 0) == 0, "no pairs");
}

/* rx_png_encode's file decodes to the same pixels; the same pixels give
 * the same bytes; two channels and no pixels are refused. */
static void check_png(struct rx_ctx *ctx)
{
	static const int sizes[][2] = {{1, 1}, {7, 5}, {513, 3}, {64, 64}};
	static const int chans[] = {1, 3, 4};
	uint32_t lcg = 99;

	for (int t = 1; t <= 2; t++)
		for (size_t c = 0; c < 3; c++)
			for (size_t z = 0; z < 4; z++) {
				struct rx_image im, back;
				void *b1 = NULL, *b2 = NULL;
				size_t n1 = 0, n2 = 0;
				uint8_t *px;
				RXT_OK(ctx, rx_image_alloc(ctx, &im, sizes[z][0], sizes[z][1],
				                           chans[c], (enum rx_pixtype)t));
				px = im.data;
				/* half noise, half smooth ramps: both of deflate's cases */
				for (size_t i = 0; i < rx_image_bytes(&im); i++) {
					lcg = lcg * 1664525u + 1013904223u;
					px[i] = i % 7 < 3 ? (uint8_t)(lcg >> 24) : (uint8_t)(i / 5);
				}
				RXT_OK(ctx, rx_png_encode(ctx, &im, &b1, &n1));
				RXT_OK(ctx, rx_png_encode(ctx, &im, &b2, &n2));
				RXT_CHECK(n1 == n2 && b1 && b2 && !memcmp(b1, b2, n1),
				          "png: the same pixels, other bytes");
				RXT_OK(ctx, rx_png_decode(ctx, b1, n1, "png", &back));
				RXT_CHECK(back.width == im.width && back.height == im.height &&
				                  back.channels == im.channels &&
				                  back.type == im.type &&
				                  !memcmp(back.data, im.data, rx_image_bytes(&im)),
				          "png %d-bit %d channels %dx%d: not the pixels back",
				          8 * t, chans[c], sizes[z][0], sizes[z][1]);
				free(b1);
				free(b2);
				rx_image_free(&back);
				rx_image_free(&im);
			}
	{
		struct rx_image im;
		void *b = NULL;
		size_t n = 0;
		RXT_OK(ctx, rx_image_alloc(ctx, &im, 4, 4, 2, RX_PIX_U8));
		RXT_CHECK(rx_png_encode(ctx, &im, &b, &n) == RX_ERR_INVALID_ARG && !b && !n,
		          "png: two channels");
		rx_image_free(&im);
		RXT_CHECK(rx_png_encode(ctx, &im, &b, &n) == RX_ERR_INVALID_ARG && !b,
		          "png: no pixels");
	}
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_image img;
	size_t s;
	char dir[] = "/tmp/rx001.XXXXXX";
	char path[4096];
	void *buf;
	size_t len;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_CHECK(strcmp(rx_ctx_errmsg(ctx), "") == 0, "fresh context has no message");
	for (int st = RX_OK; st >= RX_ERR_INTERNAL; st--)
		RXT_CHECK(strncmp(rx_status_str((enum rx_status)st), "RX_", 3) == 0,
		          "status %d has a name", st);
	RXT_CHECK(rx_error(ctx, RX_ERR_FORMAT, "x.json: width: %d", -1) == RX_ERR_FORMAT, "ret");
	RXT_CHECK(strcmp(rx_ctx_errmsg(ctx), "x.json: width: -1") == 0, "msg %s",
	          rx_ctx_errmsg(ctx));
	RXT_CHECK(strstr(rx_ctx_errplace(ctx), "001_core.c") != NULL, "place %s",
	          rx_ctx_errplace(ctx));
	rx_ctx_prefix_error(ctx, "scene: ");
	RXT_CHECK(strcmp(rx_ctx_errmsg(ctx), "scene: x.json: width: -1") == 0, "prefix");

	RXT_CHECK(rx_mul_size(SIZE_MAX / 2, 3, &s) != 0, "overflow detected");
	RXT_CHECK(rx_mul_size(1000, 1000, &s) == 0 && s == 1000000, "product");
	RXT_CHECK(rx_alloc_array(SIZE_MAX / 4, 8) == NULL, "overflowing alloc refused");
	RXT_CHECK(rx_image_alloc(ctx, &img, RX_IMAGE_MAX_SIDE + 1, 4, 1, RX_PIX_U8) == RX_ERR_LIMIT,
	          "oversized image refused");
	RXT_OK(ctx, rx_image_alloc(ctx, &img, 7, 5, 3, RX_PIX_U16));
	RXT_CHECK(rx_image_bytes(&img) == 7 * 5 * 3 * 2, "bytes");
	rx_image_free(&img);

	RXT_REQUIRE(mkdtemp(dir) != NULL, "tmpdir");
	RXT_OK(ctx, rx_fs_join(ctx, path, sizeof(path), dir, "a/b/c"));
	RXT_OK(ctx, rx_fs_mkdir_p(ctx, path));
	RXT_OK(ctx, rx_fs_join(ctx, path, sizeof(path), dir, "a/b/c/f.txt"));
	RXT_OK(ctx, rx_fs_write(ctx, path, "hello", 5));
	RXT_OK(ctx, rx_fs_read(ctx, path, 100, &buf, &len));
	RXT_CHECK(len == 5 && memcmp(buf, "hello", 5) == 0, "roundtrip");
	free(buf);
	RXT_CHECK(rx_fs_read(ctx, path, 4, &buf, &len) == RX_ERR_LIMIT, "size limit");
	{
		/* A staged folder appears whole and replaces the old one. */
		struct rx_fs_stage stg;
		char final[4096], f2[4096];
		struct stat sb;
		RXT_OK(ctx, rx_fs_join(ctx, final, sizeof(final), dir, "bundle"));
		RXT_OK(ctx, rx_fs_stage_begin(ctx, final, &stg));
		RXT_CHECK(stat(final, &sb) != 0, "final absent while staging");
		RXT_OK(ctx, rx_fs_join(ctx, f2, sizeof(f2), stg.tmp, "x"));
		RXT_OK(ctx, rx_fs_write(ctx, f2, "1", 1));
		RXT_OK(ctx, rx_fs_stage_commit(ctx, &stg));
		RXT_OK(ctx, rx_fs_stage_begin(ctx, final, &stg));
		RXT_OK(ctx, rx_fs_join(ctx, f2, sizeof(f2), stg.tmp, "y"));
		RXT_OK(ctx, rx_fs_write(ctx, f2, "2", 1));
		RXT_OK(ctx, rx_fs_stage_commit(ctx, &stg));
		RXT_OK(ctx, rx_fs_join(ctx, f2, sizeof(f2), final, "x"));
		RXT_CHECK(stat(f2, &sb) != 0, "old content replaced");
		RXT_OK(ctx, rx_fs_join(ctx, f2, sizeof(f2), final, "y"));
		RXT_CHECK(stat(f2, &sb) == 0, "new content there");
		RXT_OK(ctx, rx_fs_stage_begin(ctx, final, &stg));
		rx_fs_stage_abort(&stg);
		RXT_CHECK(stat(stg.tmp, &sb) != 0 || stg.tmp[0] == 0, "abort removes staging");
	}
	RXT_OK(ctx, rx_fs_remove_tree(ctx, dir));
	check_sort();
	check_png(ctx);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
