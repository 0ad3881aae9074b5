/* Bad bundles: each case is a good written bundle with one mutation, and
 * must fail with the expected status and a message naming the file and the
 * field. Also writer failures leave nothing behind. */
#include <dirent.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/fs.h"
#include "io/bundle.h"
#include "io/imageio.h"
#include "rxtest.h"

#define W 40
#define H 30

static char root[] = "/tmp/rx021.XXXXXX";
static char sdir[4096], gdir[4096], tdir[4096];

static const char *at(const char *dir, const char *name)
{
	static char p[2][4096];
	static int k;
	k ^= 1;
	if (rx_fs_join(NULL, p[k], sizeof(p[k]), dir, name) != RX_OK)
		p[k][0] = '\0';
	return p[k];
}

static int is_zero(const void *p, size_t n)
{
	const uint8_t *b = p;
	for (size_t i = 0; i < n; i++)
		if (b[i])
			return 0;
	return 1;
}

/* Replaces the first occurrence of from with to in dir/name. */
static void edit(struct rx_ctx *ctx, const char *dir, const char *name, const char *from,
                 const char *to)
{
	void *buf = NULL;
	size_t len;
	char *text, *hit, *out;

	RXT_OK(ctx, rx_fs_read(ctx, at(dir, name), 1 << 20, &buf, &len));
	text = buf;
	hit = text ? strstr(text, from) : NULL;
	RXT_CHECK(hit != NULL, "'%s' not in %s/%s", from, dir, name);
	if (hit) {
		size_t a = (size_t)(hit - text), nf = strlen(from), nt = strlen(to);
		out = malloc(len - nf + nt);
		memcpy(out, text, a);
		memcpy(out + a, to, nt);
		memcpy(out + a + nt, hit + nf, len - a - nf);
		RXT_OK(ctx, rx_fs_write(ctx, at(dir, name), out, len - nf + nt));
		free(out);
	}
	free(buf);
}

static void put(struct rx_ctx *ctx, const char *dir, const char *name, const void *b, size_t n)
{
	RXT_OK(ctx, rx_fs_write(ctx, at(dir, name), b, n));
}

static void put_png(struct rx_ctx *ctx, const char *dir, const char *name, int w, int h, int ch,
                    enum rx_pixtype t)
{
	struct rx_image img;
	RXT_OK(ctx, rx_image_alloc(ctx, &img, w, h, ch, t));
	RXT_OK(ctx, rx_png_write(ctx, at(dir, name), &img));
	rx_image_free(&img);
}

static void make_good(struct rx_ctx *ctx)
{
	struct rx_scene s;
	struct rx_garment g;
	struct rx_truth t;
	double glm[3][2] = {{1, 2}, {3, 4}, {5, 6}};
	double tlm[2][3] = {{1, 2, 1}, {3, 4, 0}};

	memset(&s, 0, sizeof(s));
	s.width = W;
	s.height = H;
	s.intrinsics = (struct rx_intrinsics){RX_KINECT2_FX, RX_KINECT2_FY, 20, 15};
	s.depth_unit_m = 0.001;
	rx_image_alloc(ctx, &s.color, W, H, 3, RX_PIX_U8);
	rx_image_alloc(ctx, &s.depth, W, H, 1, RX_PIX_U16);
	rx_image_alloc(ctx, &s.ir, W, H, 1, RX_PIX_U16);
	rx_image_alloc(ctx, &s.mask, W, H, 1, RX_PIX_U8);
	s.joints[RX_JOINT_SPINE_SHOULDER][0] = 10;
	s.joints[RX_JOINT_SPINE_SHOULDER][1] = 20;
	s.joints[RX_JOINT_ELBOW_LEFT][0] = 1.5;
	s.joints[RX_JOINT_ELBOW_LEFT][1] = 2.5;
	s.joints_present = 1u << RX_JOINT_SPINE_SHOULDER | 1u << RX_JOINT_ELBOW_LEFT;
	s.garment_type = RX_GARMENT_TSHIRT;
	RXT_OK(ctx, rx_scene_write(ctx, sdir, &s));
	rx_scene_free(&s);

	memset(&g, 0, sizeof(g));
	g.type = RX_GARMENT_TSHIRT;
	rx_image_alloc(ctx, &g.image, 50, 40, 3, RX_PIX_U8);
	rx_image_alloc(ctx, &g.mask, 50, 40, 1, RX_PIX_U8);
	g.landmarks = glm;
	g.n_landmarks = 3;
	RXT_OK(ctx, rx_garment_write(ctx, gdir, &g));
	g.landmarks = NULL;
	rx_garment_free(&g);

	memset(&t, 0, sizeof(t));
	rx_image_alloc(ctx, &t.uv, W, H, 3, RX_PIX_F32);
	for (int y = 5; y < 20; y++)
		for (int x = 5; x < 30; x++) {
			float *p = rx_image_f32(&t.uv, x, y);
			p[0] = (float)x * 2;
			p[1] = (float)y * 2;
			p[2] = 1;
		}
	t.landmarks = tlm;
	t.n_landmarks = 2;
	RXT_OK(ctx, rx_truth_write(ctx, tdir, &t));
	t.landmarks = NULL;
	rx_truth_free(&t);
}

/* Reads the bundle of kind k ('s', 'g', 't') and checks status and message. */
static void expect(struct rx_ctx *ctx, int line, char k, enum rx_status want, const char *file,
                   const char *field)
{
	enum rx_status st;
	const char *msg;
	int zero;

	rx_ctx_clear_error(ctx);
	if (k == 's') {
		struct rx_scene s;
		st = rx_scene_read(ctx, sdir, &s);
		zero = is_zero(&s, sizeof(s));
		rx_scene_free(&s);
	} else if (k == 'g') {
		struct rx_garment g;
		st = rx_garment_read(ctx, gdir, &g);
		zero = is_zero(&g, sizeof(g));
		rx_garment_free(&g);
	} else {
		struct rx_truth t;
		st = rx_truth_read(ctx, tdir, W, H, &t);
		zero = is_zero(&t, sizeof(t));
		rx_truth_free(&t);
	}
	msg = rx_ctx_errmsg(ctx);
	RXT_CHECK(st == want, "case at line %d: got %s, want %s: %s", line, rx_status_str(st),
	          rx_status_str(want), msg);
	RXT_CHECK(zero, "case at line %d: output not zeroed on error", line);
	RXT_CHECK(strstr(msg, file) && strstr(msg, field) && !strchr(msg, '\n'),
	          "case at line %d: message lacks '%s' / '%s' (or is not one line): %s", line, file,
	          field, msg);
	if (getenv("RX_SHOW_ERRORS"))
		fprintf(stderr, "line %d: %s\n", line, msg);
}

#define SCENE(st, file, field)   expect(ctx, __LINE__, 's', st, file, field)
#define GARMENT(st, file, field) expect(ctx, __LINE__, 'g', st, file, field)
#define TRUTH(st, file, field)   expect(ctx, __LINE__, 't', st, file, field)
#define SJSON(from, to)          (make_good(ctx), edit(ctx, sdir, "scene.json", from, to))
#define GJSON(from, to)          (make_good(ctx), edit(ctx, gdir, "garment.json", from, to))
#define TJSON(from, to)          (make_good(ctx), edit(ctx, tdir, "truth.json", from, to))

static void scene_cases(struct rx_ctx *ctx)
{
	static const uint8_t huge_png[24] = {0x89, 'P', 'N',  'G',  '\r', '\n', 0x1A, '\n',
	                                     0,    0,   0,    13,   'I',  'H',  'D',  'R',
	                                     0,    1,   0x86, 0xA0, 0,    1,    0x86, 0xA0};
	struct rx_scene s;

	make_good(ctx);
	RXT_OK(ctx, rx_scene_read(ctx, sdir, &s));
	rx_scene_free(&s);
	/* Unknown keys are ignored, at any level (forward compatibility). */
	SJSON("\"width\":", "\"future\": {\"x\": [1, {\"y\": null}]}, \"width\":");
	edit(ctx, sdir, "scene.json", "\"fx\":", "\"skew\": 0, \"fx\":");
	RXT_OK(ctx, rx_scene_read(ctx, sdir, &s));
	rx_scene_free(&s);

	make_good(ctx);
	unlink(at(sdir, "scene.json"));
	SCENE(RX_ERR_IO, "scene.json", "cannot open");
	SJSON("\"version\":", "\"version\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "line 3: JSON syntax error");
	make_good(ctx);
	put(ctx, sdir, "scene.json", "[1, 2]", 6);
	SCENE(RX_ERR_FORMAT, "scene.json", "expected an object");
	SJSON("\"width\":", "\"width\": 1, \"width\":");
	SCENE(RX_ERR_FORMAT, "scene.json", "width: given 2 times");
	SJSON("\"retex-scene\"", "\"retex-garment\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "format: expected \"retex-scene\"");
	SJSON("\"version\":\t1", "\"version\":\t2");
	SCENE(RX_ERR_UNSUPPORTED, "scene.json", "version 2: unsupported");
	SJSON("\"version\":\t1", "\"version\":\t\"1\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "version");
	SJSON("\"width\":", "\"wdith\":");
	SCENE(RX_ERR_FORMAT, "scene.json", "width: missing");
	SJSON("\"width\":\t40", "\"width\":\t-1");
	SCENE(RX_ERR_FORMAT, "scene.json", "width");
	SJSON("\"width\":\t40", "\"width\":\t0");
	SCENE(RX_ERR_FORMAT, "scene.json", "width");
	SJSON("\"width\":\t40", "\"width\":\t1.5");
	SCENE(RX_ERR_FORMAT, "scene.json", "width");
	SJSON("\"width\":\t40", "\"width\":\t\"512\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "width: must be a number");
	SJSON("\"width\":\t40", "\"width\":\t99999");
	SCENE(RX_ERR_LIMIT, "scene.json", "width");
	SJSON("\"height\":\t30", "\"height\":\t1e999");
	SCENE(RX_ERR_FORMAT, "scene.json", "height");
	SJSON("\"fx\":\t365.456", "\"fx\":\t1e999");
	SCENE(RX_ERR_FORMAT, "scene.json", "intrinsics.fx: inf: must be a finite number > 0");
	SJSON("\"fx\":\t365.456", "\"fx\":\t0");
	SCENE(RX_ERR_FORMAT, "scene.json", "intrinsics.fx");
	SJSON("\"fy\":\t365.456", "\"fy\":\t-1");
	SCENE(RX_ERR_FORMAT, "scene.json", "intrinsics.fy");
	SJSON("\"cy\":", "\"cyy\":");
	SCENE(RX_ERR_FORMAT, "scene.json", "intrinsics.cy: missing");
	SJSON("\"cx\":\t20", "\"cx\":\t-1e999");
	SCENE(RX_ERR_FORMAT, "scene.json", "intrinsics.cx");
	SJSON("\"intrinsics\":", "\"intrinsics\": [], \"x\":");
	SCENE(RX_ERR_FORMAT, "scene.json", "intrinsics: must be an object");
	SJSON("\"depth_unit_m\":\t0.001", "\"depth_unit_m\":\t2");
	SCENE(RX_ERR_FORMAT, "scene.json", "depth_unit_m");
	SJSON("\"depth_unit_m\":\t0.001", "\"depth_unit_m\":\t0");
	SCENE(RX_ERR_FORMAT, "scene.json", "depth_unit_m");
	SJSON("\"files\":", "\"file\":");
	SCENE(RX_ERR_FORMAT, "scene.json", "files: missing");
	SJSON("\"depth\":\t\"depth.png\"", "\"dpeth\":\t\"depth.png\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "files.depth: missing");
	SJSON("\"color.png\"", "\"/etc/passwd\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "files.color");
	SJSON("\"color.png\"", "\"../x.png\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "files.color");
	SJSON("\"mask.png\"", "\"a/../../mask.png\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "files.mask");
	SJSON("\"ir.png\"", "\"\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "files.ir");
	SJSON("\"ir.png\"", "7");
	SCENE(RX_ERR_FORMAT, "scene.json", "files.ir: must be a string");
	SJSON("\"SpineShoulder\"", "\"Foo\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "joints.Foo: unknown joint (known: SpineShoulder,");
	/* A Kinect v2 skeleton as the SDK writes it: all 25 joints, the 13 retex
	 * does not use read and dropped (a misspelt one is still refused). */
	SJSON("\"SpineShoulder\"",
	      "\"SpineMid\": [1, 2], \"Neck\": [1, 2], \"Head\": [1, 2], \"HandLeft\": [1, 2], "
	      "\"HandRight\": [1, 2], \"AnkleLeft\": [1, 2], \"FootLeft\": [1, 2], "
	      "\"AnkleRight\": [1, 2], \"FootRight\": [1, 2], \"HandTipLeft\": [1, 2], "
	      "\"ThumbLeft\": [1, 2], \"HandTipRight\": [1, 2], \"ThumbRight\": [1, 2], "
	      "\"ShoulderLeft\": [3, 4], \"WristLeft\": [5, 6], \"ShoulderRight\": [7, 8], "
	      "\"ElbowRight\": [9, 10], \"WristRight\": [11, 12], \"SpineBase\": [13, 14], "
	      "\"HipLeft\": [15, 16], \"HipRight\": [17, 18], \"KneeLeft\": [19, 20], "
	      "\"KneeRight\": [21, 22], \"SpineShoulder\"");
	RXT_OK(ctx, rx_scene_read(ctx, sdir, &s));
	RXT_CHECK(s.joints_present == (1u << RX_JOINT_COUNT) - 1 &&
	                  s.joints[RX_JOINT_KNEE_RIGHT][0] == 21 &&
	                  s.joints[RX_JOINT_SPINE_SHOULDER][1] == 20,
	          "all 25 Kinect v2 joints: used ones 0x%x", s.joints_present);
	rx_scene_free(&s);
	SJSON("\"SpineShoulder\"", "\"Neck\": [1, 2], \"Neck\": [1, 2], \"SpineShoulder\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "joints.Neck: given twice");
	SJSON("\"SpineShoulder\"", "\"Neck\": [1], \"SpineShoulder\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "joints.Neck");
	SJSON("\"SpineShoulder\"", "\"spineshoulder\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "joints.spineshoulder: unknown joint");
	SJSON("[10, 20]", "[10, 20, 30]");
	SCENE(RX_ERR_FORMAT, "scene.json", "joints.SpineShoulder");
	SJSON("[10, 20]", "[10, \"20\"]");
	SCENE(RX_ERR_FORMAT, "scene.json", "joints.SpineShoulder");
	SJSON("[10, 20]", "[10, 20], \"SpineShoulder\": [1, 2]");
	SCENE(RX_ERR_FORMAT, "scene.json", "joints.SpineShoulder: given twice");
	SJSON("\"joints\":", "\"joints\": 3, \"x\":");
	SCENE(RX_ERR_FORMAT, "scene.json", "joints: must be an object");
	SJSON("\"tshirt\"", "\"dress\"");
	SCENE(RX_ERR_FORMAT, "scene.json", "garment_type: \"dress\" unknown (tshirt, longsleeve");

	make_good(ctx);
	unlink(at(sdir, "depth.png"));
	SCENE(RX_ERR_IO, "depth.png", "files.depth");
	make_good(ctx);
	put_png(ctx, sdir, "depth.png", W, H, 1, RX_PIX_U8);
	SCENE(RX_ERR_FORMAT, "depth.png", "8-bit 1-channel, expected 16-bit 1-channel");
	make_good(ctx);
	put_png(ctx, sdir, "color.png", W, H, 3, RX_PIX_U16);
	SCENE(RX_ERR_FORMAT, "color.png", "16-bit 3-channel, expected 8-bit 3-channel");
	make_good(ctx);
	put_png(ctx, sdir, "color.png", W + 1, H, 3, RX_PIX_U8);
	SCENE(RX_ERR_FORMAT, "color.png", "size 41x30, scene.json says 40x30");
	make_good(ctx);
	put_png(ctx, sdir, "mask.png", W, H, 3, RX_PIX_U8);
	SCENE(RX_ERR_FORMAT, "mask.png", "8-bit 3-channel, expected 8-bit 1-channel");
	make_good(ctx);
	put_png(ctx, sdir, "ir.png", W, H, 1, RX_PIX_U8);
	SCENE(RX_ERR_FORMAT, "ir.png", "expected 16-bit 1-channel");
	make_good(ctx);
	put(ctx, sdir, "color.png", "hello, not an image\n", 20);
	SCENE(RX_ERR_FORMAT, "color.png", "not a PNG or JPEG");
	make_good(ctx);
	put(ctx, sdir, "color.png", huge_png, sizeof(huge_png));
	SCENE(RX_ERR_LIMIT, "color.png", "100000x100000");
	{
		/* A real PNG cut short. */
		void *buf;
		size_t len;
		make_good(ctx);
		RXT_OK(ctx, rx_fs_read(ctx, at(sdir, "depth.png"), 1 << 20, &buf, &len));
		put(ctx, sdir, "depth.png", buf, len / 2);
		free(buf);
		SCENE(RX_ERR_FORMAT, "depth.png", "files.depth");
	}
}

static void garment_cases(struct rx_ctx *ctx)
{
	char many[20000];
	size_t n;

	make_good(ctx);
	unlink(at(gdir, "garment.json"));
	GARMENT(RX_ERR_IO, "garment.json", "cannot open");
	GJSON("\"retex-garment\"", "\"retex-scene\"");
	GARMENT(RX_ERR_FORMAT, "garment.json", "format: expected \"retex-garment\"");
	GJSON("\"tshirt\"", "\"dress\"");
	GARMENT(RX_ERR_FORMAT, "garment.json",
	        "type: \"dress\" unknown (tshirt, longsleeve, pants)");
	GJSON("\"type\":", "\"typ\":");
	GARMENT(RX_ERR_FORMAT, "garment.json", "type: missing");
	GJSON("\"image.png\"", "\"/tmp/image.png\"");
	GARMENT(RX_ERR_FORMAT, "garment.json", "image");
	GJSON("\"mask.png\"", "\"x/../../mask.png\"");
	GARMENT(RX_ERR_FORMAT, "garment.json", "mask");
	GJSON("[3, 4]", "[3]");
	GARMENT(RX_ERR_FORMAT, "garment.json", "landmarks[1]: must be an array of 2 finite");
	GJSON("[3, 4]", "[3, \"4\"]");
	GARMENT(RX_ERR_FORMAT, "garment.json", "landmarks[1]");
	GJSON("[3, 4]", "[3, 1e999]");
	GARMENT(RX_ERR_FORMAT, "garment.json", "landmarks[1]");
	GJSON("[3, 4]", "5");
	GARMENT(RX_ERR_FORMAT, "garment.json", "landmarks[1]");
	GJSON("\"landmarks\":", "\"landmarks\": {}, \"x\":");
	GARMENT(RX_ERR_FORMAT, "garment.json", "landmarks: must be an array");
	n = (size_t)snprintf(many, sizeof(many), "[[1, 2]");
	for (int i = 0; i < RX_LANDMARKS_MAX; i++)
		n += (size_t)snprintf(many + n, sizeof(many) - n, ", [0, 0]");
	GJSON("[[1, 2]", many);
	GARMENT(RX_ERR_LIMIT, "garment.json", "landmarks");
	make_good(ctx);
	put_png(ctx, gdir, "mask.png", 51, 40, 1, RX_PIX_U8);
	GARMENT(RX_ERR_FORMAT, "mask.png", "size 51x40");
	make_good(ctx);
	put_png(ctx, gdir, "mask.png", 50, 40, 3, RX_PIX_U8);
	GARMENT(RX_ERR_FORMAT, "mask.png", "expected 8-bit 1-channel");
	make_good(ctx);
	put_png(ctx, gdir, "image.png", 50, 40, 3, RX_PIX_U16);
	GARMENT(RX_ERR_FORMAT, "image.png", "16-bit 3-channel, expected 8-bit");
	make_good(ctx);
	unlink(at(gdir, "image.png"));
	GARMENT(RX_ERR_IO, "image.png", "image");
}

static void put_pfm_raw(struct rx_ctx *ctx, const char *head, size_t payload)
{
	size_t hn = strlen(head);
	char *b = calloc(1, hn + payload + 1);
	memcpy(b, head, hn);
	put(ctx, tdir, "uv.pfm", b, hn + payload);
	free(b);
}

static void truth_cases(struct rx_ctx *ctx)
{
	struct rx_image uv;
	void *buf;
	size_t len;

	TJSON("[3, 4, 0]", "[3, 4, 2]");
	TRUTH(RX_ERR_FORMAT, "truth.json", "landmarks[1]: visible 2: must be 0 or 1");
	TJSON("[3, 4, 0]", "[3, 4, 0.5]");
	TRUTH(RX_ERR_FORMAT, "truth.json", "landmarks[1]: visible");
	TJSON("[3, 4, 0]", "[3, 4]");
	TRUTH(RX_ERR_FORMAT, "truth.json", "landmarks[1]: must be an array of 3 finite");
	TJSON("\"landmarks\":", "\"landmark\":");
	TRUTH(RX_ERR_FORMAT, "truth.json", "landmarks: missing");
	TJSON("\"uv.pfm\"", "\"../uv.pfm\"");
	TRUTH(RX_ERR_FORMAT, "truth.json", "uv");
	TJSON("\"version\":\t1", "\"version\":\t2");
	TRUTH(RX_ERR_UNSUPPORTED, "truth.json", "version 2");
	make_good(ctx);
	unlink(at(tdir, "uv.pfm"));
	TRUTH(RX_ERR_IO, "uv.pfm", "truth.json: uv:");

	make_good(ctx);
	rx_image_alloc(ctx, &uv, W + 1, H, 3, RX_PIX_F32);
	RXT_OK(ctx, rx_pfm_write(ctx, at(tdir, "uv.pfm"), &uv));
	rx_image_free(&uv);
	TRUTH(RX_ERR_FORMAT, "uv.pfm", "size 41x30, the scene is 40x30");
	rx_image_alloc(ctx, &uv, W, H, 1, RX_PIX_F32);
	RXT_OK(ctx, rx_pfm_write(ctx, at(tdir, "uv.pfm"), &uv));
	rx_image_free(&uv);
	TRUTH(RX_ERR_FORMAT, "uv.pfm", "float 1-channel, expected float 3-channel");
	rx_image_alloc(ctx, &uv, W, H, 3, RX_PIX_F32);
	rx_image_f32(&uv, 3, 4)[2] = 0.5f;
	RXT_OK(ctx, rx_pfm_write(ctx, at(tdir, "uv.pfm"), &uv));
	TRUTH(RX_ERR_FORMAT, "uv.pfm", "pixel (3, 4): third channel 0.5");
	rx_image_f32(&uv, 3, 4)[2] = 0;
	rx_image_f32(&uv, 7, 8)[0] = NAN;
	RXT_OK(ctx, rx_pfm_write(ctx, at(tdir, "uv.pfm"), &uv));
	TRUTH(RX_ERR_FORMAT, "uv.pfm", "pixel (7, 8): not finite");
	rx_image_f32(&uv, 7, 8)[0] = 3;
	RXT_OK(ctx, rx_pfm_write(ctx, at(tdir, "uv.pfm"), &uv));
	TRUTH(RX_ERR_FORMAT, "uv.pfm", "pixel (7, 8): off garment");
	rx_image_free(&uv);

	make_good(ctx);
	RXT_OK(ctx, rx_fs_read(ctx, at(tdir, "uv.pfm"), 1 << 20, &buf, &len));
	put(ctx, tdir, "uv.pfm", buf, len - 10);
	TRUTH(RX_ERR_FORMAT, "uv.pfm", "PFM data is");
	put(ctx, tdir, "uv.pfm", buf, len + 1); /* the NUL rx_fs_read appends */
	TRUTH(RX_ERR_FORMAT, "uv.pfm", "PFM data is");
	free(buf);
	/* Declared sizes far beyond the data: refused before allocating. */
	put_pfm_raw(ctx, "PF\n100000 100000\n-1.0\n", 12);
	TRUTH(RX_ERR_LIMIT, "uv.pfm", "100000x100000");
	put_pfm_raw(ctx, "PF\n16000 16000\n-1.0\n", 12);
	TRUTH(RX_ERR_FORMAT, "uv.pfm", "PFM data is 12 bytes");
	put_pfm_raw(ctx, "PF\n40 30\nnan\n", 40 * 30 * 12);
	TRUTH(RX_ERR_FORMAT, "uv.pfm", "scale");
	put_pfm_raw(ctx, "PF\n40 30\n1e999\n", 40 * 30 * 12);
	TRUTH(RX_ERR_FORMAT, "uv.pfm", "scale");
	put(ctx, tdir, "uv.pfm", "P6\n40 30\n255\n", 13);
	TRUTH(RX_ERR_FORMAT, "uv.pfm", "not a PFM");
	{
		struct rx_truth t;
		RXT_CHECK(rx_truth_read(ctx, tdir, 0, H, &t) == RX_ERR_INVALID_ARG, "size 0");
	}
}

static void pfm_header_cases(struct rx_ctx *ctx)
{
	static const struct {
		const char *head;
		enum rx_status st;
	} bad[] = {
	        {"", RX_ERR_FORMAT},
	        {"PF", RX_ERR_FORMAT},
	        {"PF2 2\n-1\n", RX_ERR_FORMAT},    /* no whitespace after the magic */
	        {"PF\n2\n", RX_ERR_FORMAT},        /* no height */
	        {"PF\n-2 2\n-1\n", RX_ERR_FORMAT}, /* signed size */
	        {"PF\n+2 2\n-1\n", RX_ERR_FORMAT},
	        {"PF\n0 2\n-1\n", RX_ERR_FORMAT},
	        {"PF\n2 2\n-1", RX_ERR_FORMAT},      /* no byte ends the header */
	        {"PF\n2 2\n0\n", RX_ERR_FORMAT},     /* zero scale: no byte order */
	        {"PF\n2 2\n0x1p0\n", RX_ERR_FORMAT}, /* hex float */
	        {"PF\n2 2\ninf\n", RX_ERR_FORMAT},
	        {"PF\n2 2\n-1.0x\n", RX_ERR_FORMAT},
	        {"PF\n2 2 # c\n-1\n", RX_ERR_FORMAT}, /* no comments in PFM */
	        {"PF\n99999999999999999999999 1\n-1\n", RX_ERR_LIMIT},
	        {"PF\n1 16385\n-1\n", RX_ERR_LIMIT},
	};
	struct rx_image img;
	char buf[256];

	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		size_t n = strlen(bad[i].head);
		memset(buf, 0, sizeof(buf));
		memcpy(buf, bad[i].head, n);
		/* Enough payload for a 2x2 PF so only the header is wrong. */
		enum rx_status st = rx_pfm_decode(ctx, buf, n + 48, "mem.pfm", &img);
		RXT_CHECK(st == bad[i].st && !img.data && strstr(rx_ctx_errmsg(ctx), "mem.pfm"),
		          "PFM header %zu '%s': %s: %s", i, bad[i].head, rx_status_str(st),
		          rx_ctx_errmsg(ctx));
		rx_image_free(&img);
	}
	/* Two whitespace bytes after the scale: the second is data, so the
	 * payload is one byte too long. */
	memset(buf, 0, sizeof(buf));
	memcpy(buf, "PF\n2 2\n-1\n\n", 11);
	RXT_CHECK(rx_pfm_decode(ctx, buf, 11 + 48, "mem.pfm", &img) == RX_ERR_FORMAT, "ws");
	RXT_OK(ctx, rx_pfm_decode(ctx, buf, 10 + 48, "mem.pfm", &img));
	rx_image_free(&img);
}

static int count_entries(const char *dir)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	int n = 0;
	if (!d)
		return -1;
	while ((e = readdir(d)) != NULL)
		n += strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0;
	closedir(d);
	return n;
}

static void writer_cases(struct rx_ctx *ctx)
{
	char wf[4096], plain[4096], b[4096];
	struct rx_scene s;
	struct stat sb;
	void *buf;
	size_t len;

	RXT_OK(ctx, rx_fs_join(ctx, wf, sizeof(wf), root, "wf"));
	RXT_OK(ctx, rx_fs_mkdir_p(ctx, wf));
	RXT_OK(ctx, rx_fs_join(ctx, plain, sizeof(plain), wf, "plain"));
	RXT_OK(ctx, rx_fs_write(ctx, plain, "x", 1));
	make_good(ctx);
	RXT_OK(ctx, rx_scene_read(ctx, sdir, &s));

	/* Parent is a regular file: fails, nothing created. */
	RXT_CHECK(rx_scene_write(ctx, at(plain, "scene"), &s) == RX_ERR_IO, "%s",
	          rx_ctx_errmsg(ctx));
	/* The bundle path itself is a regular file: not replaced. */
	RXT_CHECK(rx_scene_write(ctx, plain, &s) == RX_ERR_IO, "%s", rx_ctx_errmsg(ctx));
	RXT_CHECK(count_entries(wf) == 1, "nothing left behind: %d entries", count_entries(wf));
	RXT_OK(ctx, rx_fs_read(ctx, plain, 10, &buf, &len));
	RXT_CHECK(len == 1 && memcmp(buf, "x", 1) == 0, "file untouched");
	free(buf);

	/* Writing over a bundle replaces it whole (stray files go too). */
	RXT_OK(ctx, rx_fs_join(ctx, b, sizeof(b), wf, "b"));
	RXT_OK(ctx, rx_scene_write(ctx, b, &s));
	put(ctx, b, "stray.txt", "s", 1);
	rx_image_free(&s.ir);
	rx_image_free(&s.mask);
	RXT_OK(ctx, rx_scene_write(ctx, b, &s));
	RXT_CHECK(stat(at(b, "stray.txt"), &sb) != 0 && stat(at(b, "ir.png"), &sb) != 0 &&
	                  stat(at(b, "mask.png"), &sb) != 0 && stat(at(b, "depth.png"), &sb) == 0,
	          "replaced whole");
	RXT_CHECK(count_entries(wf) == 2, "no staging leftovers: %d entries", count_entries(wf));
	rx_scene_free(&s);
	RXT_OK(ctx, rx_scene_read(ctx, b, &s));
	RXT_CHECK(!s.ir.data && !s.mask.data && s.color.data, "new bundle read");

	/* A scene the reader would refuse is not written. */
	rx_image_free(&s.depth);
	rx_image_alloc(ctx, &s.depth, W, H, 1, RX_PIX_U8);
	RXT_CHECK(rx_scene_write(ctx, at(wf, "c"), &s) == RX_ERR_INVALID_ARG &&
	                  strstr(rx_ctx_errmsg(ctx), "depth"),
	          "bad scene refused: %s", rx_ctx_errmsg(ctx));
	rx_image_free(&s.depth);
	rx_image_alloc(ctx, &s.depth, W, H, 1, RX_PIX_U16);
	s.intrinsics.fx = NAN;
	RXT_CHECK(rx_scene_write(ctx, at(wf, "c"), &s) == RX_ERR_INVALID_ARG, "NaN fx refused");
	RXT_CHECK(count_entries(wf) == 2, "nothing written: %d entries", count_entries(wf));
	rx_scene_free(&s);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_REQUIRE(mkdtemp(root) != NULL, "tmpdir");
	RXT_REQUIRE(rx_fs_join(ctx, sdir, sizeof(sdir), root, "scene") == RX_OK &&
	                    rx_fs_join(ctx, gdir, sizeof(gdir), root, "garment") == RX_OK &&
	                    rx_fs_join(ctx, tdir, sizeof(tdir), root, "truth") == RX_OK,
	            "paths");
	scene_cases(ctx);
	garment_cases(ctx);
	truth_cases(ctx);
	pfm_header_cases(ctx);
	writer_cases(ctx);
	RXT_OK(ctx, rx_fs_remove_tree(ctx, root));
	rx_ctx_destroy(ctx);
	return rxt_done();
}
