/* Bundles and PFM: what the writers write, the readers read back exactly. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core/fs.h"
#include "io/bundle.h"
#include "io/imageio.h"
#include "rxtest.h"

/* An 8x6 progressive JPEG (SOF2) made with OpenCV: BGR pixel (x, y) was
 * (30x, 40y, 100). */
static const uint8_t jpeg8x6[] = {
        0xff, 0xd8, 0xff, 0xe0, 0x00, 0x10, 0x4a, 0x46, 0x49, 0x46, 0x00, 0x01, 0x01, 0x00, 0x00,
        0x01, 0x00, 0x01, 0x00, 0x00, 0xff, 0xdb, 0x00, 0x43, 0x00, 0x02, 0x01, 0x01, 0x01, 0x01,
        0x01, 0x02, 0x01, 0x01, 0x01, 0x02, 0x02, 0x02, 0x02, 0x02, 0x04, 0x03, 0x02, 0x02, 0x02,
        0x02, 0x05, 0x04, 0x04, 0x03, 0x04, 0x06, 0x05, 0x06, 0x06, 0x06, 0x05, 0x06, 0x06, 0x06,
        0x07, 0x09, 0x08, 0x06, 0x07, 0x09, 0x07, 0x06, 0x06, 0x08, 0x0b, 0x08, 0x09, 0x0a, 0x0a,
        0x0a, 0x0a, 0x0a, 0x06, 0x08, 0x0b, 0x0c, 0x0b, 0x0a, 0x0c, 0x09, 0x0a, 0x0a, 0x0a, 0xff,
        0xdb, 0x00, 0x43, 0x01, 0x02, 0x02, 0x02, 0x02, 0x02, 0x02, 0x05, 0x03, 0x03, 0x05, 0x0a,
        0x07, 0x06, 0x07, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a,
        0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a,
        0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a,
        0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0x0a, 0xff, 0xc2, 0x00, 0x11, 0x08, 0x00, 0x06,
        0x00, 0x08, 0x03, 0x01, 0x22, 0x00, 0x02, 0x11, 0x01, 0x03, 0x11, 0x01, 0xff, 0xc4, 0x00,
        0x15, 0x00, 0x01, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        0x00, 0x00, 0x00, 0x00, 0x05, 0xff, 0xc4, 0x00, 0x15, 0x01, 0x01, 0x01, 0x00, 0x00, 0x00,
        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x05, 0x06, 0xff, 0xda,
        0x00, 0x0c, 0x03, 0x01, 0x00, 0x02, 0x10, 0x03, 0x10, 0x00, 0x00, 0x01, 0x8a, 0x18, 0x8c,
        0xff, 0xc4, 0x00, 0x17, 0x10, 0x00, 0x03, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x04, 0x05, 0x07, 0xff, 0xda, 0x00, 0x08, 0x01,
        0x01, 0x00, 0x01, 0x05, 0x02, 0x43, 0x2c, 0x9a, 0x7f, 0xff, 0xc4, 0x00, 0x1a, 0x11, 0x00,
        0x00, 0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        0x00, 0x01, 0x04, 0x05, 0x06, 0x13, 0x33, 0xff, 0xda, 0x00, 0x08, 0x01, 0x03, 0x01, 0x01,
        0x3f, 0x01, 0x55, 0x21, 0x7a, 0xb7, 0x73, 0x1f, 0xff, 0xc4, 0x00, 0x1a, 0x11, 0x00, 0x01,
        0x05, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x05,
        0x00, 0x01, 0x03, 0x06, 0x16, 0x23, 0xff, 0xda, 0x00, 0x08, 0x01, 0x02, 0x01, 0x01, 0x3f,
        0x01, 0xa1, 0x1a, 0x2b, 0x9e, 0x8f, 0xab, 0xaf, 0xff, 0xc4, 0x00, 0x18, 0x10, 0x00, 0x02,
        0x03, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        0x01, 0x02, 0x21, 0x91, 0xff, 0xda, 0x00, 0x08, 0x01, 0x01, 0x00, 0x06, 0x3f, 0x02, 0x57,
        0x0c, 0x3f, 0xff, 0xc4, 0x00, 0x14, 0x10, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xff, 0xda, 0x00, 0x08, 0x01, 0x01,
        0x00, 0x01, 0x3f, 0x21, 0x70, 0xff, 0xda, 0x00, 0x0c, 0x03, 0x01, 0x00, 0x02, 0x00, 0x03,
        0x00, 0x00, 0x00, 0x10, 0xfb, 0xff, 0xc4, 0x00, 0x18, 0x11, 0x00, 0x02, 0x03, 0x00, 0x00,
        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x11, 0xb1,
        0xd1, 0xff, 0xda, 0x00, 0x08, 0x01, 0x03, 0x01, 0x01, 0x3f, 0x10, 0x93, 0xb5, 0x61, 0xff,
        0xc4, 0x00, 0x18, 0x11, 0x00, 0x02, 0x03, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x51, 0x61, 0xd1, 0xff, 0xda, 0x00, 0x08, 0x01,
        0x02, 0x01, 0x01, 0x3f, 0x10, 0xc9, 0x70, 0xa8, 0xff, 0xc4, 0x00, 0x18, 0x10, 0x00, 0x02,
        0x03, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        0x11, 0x41, 0x61, 0xd1, 0xff, 0xda, 0x00, 0x08, 0x01, 0x01, 0x00, 0x01, 0x3f, 0x10, 0x4a,
        0x84, 0xf0, 0xff, 0xd9,
};

static uint32_t rng = 12345;

static uint32_t next(void)
{
	rng = rng * 1664525u + 1013904223u;
	return rng >> 8;
}

static void fill_random(struct rx_image *img)
{
	uint8_t *p = img->data;
	for (size_t i = 0; i < rx_image_bytes(img); i++)
		p[i] = (uint8_t)next();
}

static int same_image(const struct rx_image *a, const struct rx_image *b)
{
	if (a->width != b->width || a->height != b->height || a->channels != b->channels ||
	    a->type != b->type || !a->data != !b->data)
		return 0;
	return !a->data || memcmp(a->data, b->data, rx_image_bytes(a)) == 0;
}

static int same_double(double a, double b)
{
	return memcmp(&a, &b, sizeof(a)) == 0;
}

static int exists(const char *dir, const char *name)
{
	char p[4096];
	struct stat sb;
	return rx_fs_join(NULL, p, sizeof(p), dir, name) == RX_OK && stat(p, &sb) == 0;
}

static char *slurp(struct rx_ctx *ctx, const char *dir, const char *name)
{
	char p[4096];
	void *buf = NULL;
	size_t len;
	if (rx_fs_join(ctx, p, sizeof(p), dir, name) != RX_OK ||
	    rx_fs_read(ctx, p, 1 << 20, &buf, &len) != RX_OK)
		return NULL;
	return buf;
}

static void make_scene(struct rx_ctx *ctx, struct rx_scene *s, int full)
{
	memset(s, 0, sizeof(*s));
	s->width = RX_KINECT2_WIDTH;
	s->height = RX_KINECT2_HEIGHT;
	/* Values whose shortest decimal needs 17 digits or that cJSON's own
	 * printer would round (0.1 + 0.2). */
	s->intrinsics.fx = RX_KINECT2_FX;
	s->intrinsics.fy = 365.456 + 1e-12;
	s->intrinsics.cx = 0.1 + 0.2;
	s->intrinsics.cy = 1.0 / 3.0;
	s->depth_unit_m = 0.001;
	rx_image_alloc(ctx, &s->color, s->width, s->height, 3, RX_PIX_U8);
	rx_image_alloc(ctx, &s->depth, s->width, s->height, 1, RX_PIX_U16);
	fill_random(&s->color);
	fill_random(&s->depth);
	for (int i = 0; i < 1000; i++)
		*rx_image_u16(&s->depth, (int)(next() % 512), (int)(next() % 424)) = 0;
	if (!full)
		return;
	rx_image_alloc(ctx, &s->ir, s->width, s->height, 1, RX_PIX_U16);
	rx_image_alloc(ctx, &s->mask, s->width, s->height, 1, RX_PIX_U8);
	fill_random(&s->ir);
	for (int y = 0; y < s->height; y++)
		for (int x = 0; x < s->width; x++)
			*rx_image_u8(&s->mask, x, y) = (x > 100 && x < 400 && y > 80) ? 255 : 0;
	for (int j = 0; j < RX_JOINT_COUNT; j += 2) {
		s->joints[j][0] = 100.0 + j / 7.0;
		s->joints[j][1] = -3.25e-5 * (j + 1);
		s->joints_present |= 1u << j;
	}
	s->garment_type = RX_GARMENT_LONGSLEEVE;
}

static void check_scene_equal(const struct rx_scene *a, const struct rx_scene *b)
{
	RXT_CHECK(a->width == b->width && a->height == b->height, "size");
	RXT_CHECK(same_double(a->intrinsics.fx, b->intrinsics.fx) &&
	                  same_double(a->intrinsics.fy, b->intrinsics.fy) &&
	                  same_double(a->intrinsics.cx, b->intrinsics.cx) &&
	                  same_double(a->intrinsics.cy, b->intrinsics.cy),
	          "intrinsics bit-exact (cx %.17g vs %.17g)", a->intrinsics.cx, b->intrinsics.cx);
	RXT_CHECK(same_double(a->depth_unit_m, b->depth_unit_m), "depth_unit_m");
	RXT_CHECK(same_image(&a->color, &b->color), "color");
	RXT_CHECK(same_image(&a->depth, &b->depth), "depth");
	RXT_CHECK(same_image(&a->ir, &b->ir), "ir");
	RXT_CHECK(same_image(&a->mask, &b->mask), "mask");
	RXT_CHECK(a->joints_present == b->joints_present, "joints_present %x vs %x",
	          a->joints_present, b->joints_present);
	RXT_CHECK(memcmp(a->joints, b->joints, sizeof(a->joints)) == 0, "joints bit-exact");
	RXT_CHECK(a->garment_type == b->garment_type, "garment_type");
}

static void test_scene(struct rx_ctx *ctx, const char *root)
{
	struct rx_scene s, r;
	char dir[4096], *json;

	snprintf(dir, sizeof(dir), "%s/scene", root);
	make_scene(ctx, &s, 1);
	RXT_OK(ctx, rx_scene_write(ctx, dir, &s));
	RXT_OK(ctx, rx_scene_read(ctx, dir, &r));
	check_scene_equal(&s, &r);
	json = slurp(ctx, dir, "scene.json");
	RXT_CHECK(json && strstr(json, "\"garment_type\":\t\"longsleeve\""), "garment_type key");
	RXT_CHECK(json && strstr(json, "\"ir\":\t\"ir.png\"") && strstr(json, "\"ElbowLeft\"") &&
	                  !strstr(json, "\"ShoulderLeft\""),
	          "files and joints: %s", json ? json : "");
	free(json);
	rx_scene_free(&r);
	rx_scene_free(&s);

	/* Only the required parts. */
	make_scene(ctx, &s, 0);
	RXT_OK(ctx, rx_scene_write(ctx, dir, &s));
	RXT_OK(ctx, rx_scene_read(ctx, dir, &r));
	check_scene_equal(&s, &r);
	RXT_CHECK(!r.ir.data && !r.mask.data && !r.joints_present &&
	                  r.garment_type == RX_GARMENT_NONE,
	          "optional parts absent");
	RXT_CHECK(!exists(dir, "ir.png") && !exists(dir, "mask.png"), "old files replaced");
	json = slurp(ctx, dir, "scene.json");
	RXT_CHECK(json && !strstr(json, "\"ir\"") && !strstr(json, "\"mask\"") &&
	                  !strstr(json, "\"joints\"") && !strstr(json, "garment_type"),
	          "minimal JSON: %s", json ? json : "");
	free(json);
	rx_scene_free(&r);
	rx_scene_free(&s);
}

static void test_garment(struct rx_ctx *ctx, const char *root)
{
	struct rx_garment g, r;
	char dir[4096], path[4096];
	double lm[16][2];

	memset(&g, 0, sizeof(g));
	snprintf(dir, sizeof(dir), "%s/garment", root);
	g.type = RX_GARMENT_PANTS;
	rx_image_alloc(ctx, &g.image, 301, 203, 3, RX_PIX_U8);
	rx_image_alloc(ctx, &g.mask, 301, 203, 1, RX_PIX_U8);
	fill_random(&g.image);
	fill_random(&g.mask);
	for (int i = 0; i < 16; i++) {
		lm[i][0] = 10.5 + i * 0.1;
		lm[i][1] = 200.0 / (i + 3);
	}
	g.landmarks = lm;
	g.n_landmarks = 16;
	RXT_OK(ctx, rx_garment_write(ctx, dir, &g));
	RXT_OK(ctx, rx_garment_read(ctx, dir, &r));
	RXT_CHECK(r.type == RX_GARMENT_PANTS, "type");
	RXT_CHECK(same_image(&g.image, &r.image) && same_image(&g.mask, &r.mask), "images");
	RXT_CHECK(r.n_landmarks == 16 && r.landmarks && memcmp(r.landmarks, lm, sizeof(lm)) == 0,
	          "landmarks bit-exact");
	rx_garment_free(&r);

	/* Without mask and landmarks. */
	rx_image_free(&g.mask);
	g.landmarks = NULL;
	g.n_landmarks = 0;
	RXT_OK(ctx, rx_garment_write(ctx, dir, &g));
	RXT_OK(ctx, rx_garment_read(ctx, dir, &r));
	RXT_CHECK(same_image(&g.image, &r.image) && !r.mask.data && !r.landmarks && !r.n_landmarks,
	          "minimal garment");
	rx_garment_free(&r);

	/* Gray and RGBA photos come back as RGB. */
	for (int ch = 1; ch <= 4; ch += 3) {
		struct rx_image src;
		rx_image_alloc(ctx, &src, 301, 203, ch, RX_PIX_U8);
		fill_random(&src);
		rx_fs_join(ctx, path, sizeof(path), dir, "image.png");
		RXT_OK(ctx, rx_png_write(ctx, path, &src));
		RXT_OK(ctx, rx_garment_read(ctx, dir, &r));
		RXT_CHECK(r.image.channels == 3 && r.image.type == RX_PIX_U8, "RGB from %d", ch);
		if (r.image.data) {
			int ok = 1;
			for (int y = 0; y < src.height; y++)
				for (int x = 0; x < src.width; x++)
					for (int c = 0; c < 3; c++)
						ok &= rx_image_u8(&r.image, x, y)[c] ==
						      rx_image_u8(&src, x, y)[ch == 1 ? 0 : c];
			RXT_CHECK(ok, "converted pixels from %d channels", ch);
		}
		rx_garment_free(&r);
		rx_image_free(&src);
	}
	rx_garment_free(&g);
}

static void test_truth(struct rx_ctx *ctx, const char *root)
{
	struct rx_truth t, r;
	char dir[4096];
	double lm[5][3] = {
	        {1, 2, 1}, {3.5, 4.25, 0}, {0.1 + 0.2, 1e-300, 1}, {511, 423, 1}, {-2, -3, 0}};

	memset(&t, 0, sizeof(t));
	snprintf(dir, sizeof(dir), "%s/truth", root);
	rx_image_alloc(ctx, &t.uv, 512, 424, 3, RX_PIX_F32);
	for (int y = 100; y < 300; y++)
		for (int x = 50; x < 250; x++) {
			float *p = rx_image_f32(&t.uv, x, y);
			p[0] = (float)x * 1.37f + 0.001f * (float)y;
			p[1] = (float)y / 3.0f;
			p[2] = 1;
		}
	t.landmarks = lm;
	t.n_landmarks = 5;
	RXT_OK(ctx, rx_truth_write(ctx, dir, &t));
	RXT_OK(ctx, rx_truth_read(ctx, dir, 512, 424, &r));
	RXT_CHECK(same_image(&t.uv, &r.uv), "uv");
	RXT_CHECK(r.n_landmarks == 5 && r.landmarks && memcmp(r.landmarks, lm, sizeof(lm)) == 0,
	          "truth landmarks");
	rx_truth_free(&r);
	t.landmarks = NULL;
	t.n_landmarks = 0;
	RXT_OK(ctx, rx_truth_write(ctx, dir, &t));
	RXT_OK(ctx, rx_truth_read(ctx, dir, 512, 424, &r));
	RXT_CHECK(r.n_landmarks == 0 && !r.landmarks, "no landmarks");
	rx_truth_free(&r);
	rx_truth_free(&t);
}

static void put_be(uint8_t *p, float f)
{
	uint32_t u;
	memcpy(&u, &f, 4);
	p[0] = (uint8_t)(u >> 24);
	p[1] = (uint8_t)(u >> 16);
	p[2] = (uint8_t)(u >> 8);
	p[3] = (uint8_t)u;
}

static void test_pfm(struct rx_ctx *ctx, const char *root)
{
	struct rx_image a, b;
	char path[4096];
	uint8_t buf[64];
	size_t n;

	for (int ch = 1; ch <= 3; ch += 2) {
		snprintf(path, sizeof(path), "%s/t%d.pfm", root, ch);
		rx_image_alloc(ctx, &a, 37, 11, ch, RX_PIX_F32);
		for (size_t i = 0; i < (size_t)37 * 11 * (size_t)ch; i++)
			((float *)a.data)[i] = (float)i * 0.37f - 50.0f;
		RXT_OK(ctx, rx_pfm_write(ctx, path, &a));
		RXT_OK(ctx, rx_pfm_read(ctx, path, &b));
		RXT_CHECK(same_image(&a, &b), "PFM %d-channel round trip", ch);
		rx_image_free(&a);
		rx_image_free(&b);
	}
	/* Big-endian (positive scale), 1 channel, 2x2: rows bottom-up, so the
	 * file's first row is the image's last. Extra whitespace between the
	 * header fields is allowed; exactly one byte ends the header. */
	n = (size_t)snprintf((char *)buf, sizeof(buf), "Pf\n 2\t2\r\n1.0\n");
	put_be(buf + n, 3.0f);
	put_be(buf + n + 4, 4.0f);
	put_be(buf + n + 8, 1.0f);
	put_be(buf + n + 12, 2.0f);
	RXT_OK(ctx, rx_pfm_decode(ctx, buf, n + 16, "be.pfm", &a));
	RXT_CHECK(a.width == 2 && a.height == 2 && a.channels == 1 && a.type == RX_PIX_F32,
	          "big-endian header");
	if (a.data) {
		const float *f = a.data;
		RXT_CHECK(f[0] == 1 && f[1] == 2 && f[2] == 3 && f[3] == 4,
		          "big-endian values top-down: %g %g %g %g", f[0], f[1], f[2], f[3]);
	}
	rx_image_free(&a);
	/* A 3-channel big-endian 1x1 "PF". */
	n = (size_t)snprintf((char *)buf, sizeof(buf), "PF\n1 1\n2.5\n");
	put_be(buf + n, -1.5f);
	put_be(buf + n + 4, 1e-20f);
	put_be(buf + n + 8, 7.0f);
	RXT_OK(ctx, rx_pfm_decode(ctx, buf, n + 12, "be3.pfm", &a));
	RXT_CHECK(a.data && a.channels == 3 && ((float *)a.data)[0] == -1.5f &&
	                  ((float *)a.data)[1] == 1e-20f && ((float *)a.data)[2] == 7.0f,
	          "PF big-endian");
	rx_image_free(&a);
}

static void test_jpeg(struct rx_ctx *ctx, const char *root)
{
	struct rx_image img;
	char path[4096];
	uint8_t big[sizeof(jpeg8x6)];
	int ok = 1;

	RXT_OK(ctx, rx_fs_join(ctx, path, sizeof(path), root, "t.jpg"));
	RXT_OK(ctx, rx_fs_write(ctx, path, jpeg8x6, sizeof(jpeg8x6)));
	RXT_OK(ctx, rx_png_read(ctx, path, &img));
	RXT_CHECK(img.width == 8 && img.height == 6 && img.channels == 3 && img.type == RX_PIX_U8,
	          "JPEG 8x6 RGB");
	for (int y = 0; img.data && y < 6; y++)
		for (int x = 0; x < 8; x++) {
			const uint8_t *p = rx_image_u8(&img, x, y);
			/* Lossy, chroma subsampled: near, and surely not BGR. */
			ok &= abs(p[0] - 100) < 32 && abs(p[1] - 40 * y) < 32 &&
			      abs(p[2] - 30 * x) < 32;
		}
	RXT_CHECK(ok, "JPEG pixels, RGB order");
	rx_image_free(&img);
	/* The same file declaring 65535x65535: refused before decoding. */
	memcpy(big, jpeg8x6, sizeof(big));
	for (size_t i = 2; i + 9 < sizeof(big); i++)
		if (big[i] == 0xFF && big[i + 1] == 0xC2) {
			memset(big + i + 5, 0xFF, 4);
			break;
		}
	RXT_OK(ctx, rx_fs_write(ctx, path, big, sizeof(big)));
	RXT_CHECK(rx_png_read(ctx, path, &img) == RX_ERR_LIMIT && !img.data, "JPEG size limit: %s",
	          rx_ctx_errmsg(ctx));
}

static void test_names(struct rx_ctx *ctx)
{
	enum rx_garment_type t;

	RXT_CHECK(strcmp(rx_joint_name(RX_JOINT_SPINE_SHOULDER), "SpineShoulder") == 0, "joint");
	RXT_CHECK(strcmp(rx_joint_name(RX_JOINT_KNEE_RIGHT), "KneeRight") == 0, "joint");
	RXT_CHECK(strcmp(rx_garment_type_name(RX_GARMENT_NONE), "") == 0, "none");
	RXT_CHECK(strcmp(rx_garment_type_name(RX_GARMENT_LONGSLEEVE), "longsleeve") == 0, "ls");
	RXT_OK(ctx, rx_garment_type_parse(ctx, "pants", &t));
	RXT_CHECK(t == RX_GARMENT_PANTS, "parse");
	RXT_CHECK(
	        rx_garment_type_parse(ctx, "dress", &t) == RX_ERR_INVALID_ARG &&
	                strstr(rx_ctx_errmsg(ctx), "\"dress\" unknown (tshirt, longsleeve, pants)"),
	        "unknown type: %s", rx_ctx_errmsg(ctx));
	RXT_CHECK(rx_garment_type_parse(ctx, "", &t) == RX_ERR_INVALID_ARG, "empty type");
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	char root[] = "/tmp/rx020.XXXXXX";

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_REQUIRE(mkdtemp(root) != NULL, "tmpdir");
	test_scene(ctx, root);
	test_garment(ctx, root);
	test_truth(ctx, root);
	test_pfm(ctx, root);
	test_jpeg(ctx, root);
	test_names(ctx);
	RXT_OK(ctx, rx_fs_remove_tree(ctx, root));
	rx_ctx_destroy(ctx);
	return rxt_done();
}
