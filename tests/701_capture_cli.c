/* retex synth --oni and retex capture: a synthetic recording holds exactly
 * the generated frames of a slowly moving scene, as OpenNI2 plays them back;
 * capture writes the frame set asked for as a scene bundle; bad recordings,
 * frames past the end and bad usage give one line and exit code 2. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "core/fs.h"
#include "io/oni.h"
#include "rxtest.h"
#include "rxtest_cli.h"
#include "synth/synth.h"

#define FRAMES 3
#define SYNTH  "--garment tshirt --seed 4 --size 128x106 --supersample 1"

static int same(const struct rx_image *a, const struct rx_image *b)
{
	return a->data && b->data && a->width == b->width && a->height == b->height &&
	       a->channels == b->channels && a->type == b->type &&
	       memcmp(a->data, b->data, rx_image_bytes(a)) == 0;
}

/* A usage or input error: exit 2, one line on stderr containing what. */
static void fails(const char *args, int code, const char *what)
{
	int rc = run(args);
	char *err = slurp("err", NULL);

	RXT_CHECK(rc == code && lines(err) == 1 && err && strstr(err, what),
	          "%s: exit %d (want %d), stderr: %s", args, rc, code, err ? err : "(none)");
	free(err);
}

static void exists_not(const char *name)
{
	char p[4096];
	struct stat sb;

	snprintf(p, sizeof(p), "%s/%s", tmp, name);
	RXT_CHECK(stat(p, &sb) != 0, "%s not written", name);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_synth_params p;
	struct rx_synth_out gen[FRAMES];
	struct rx_oni *o = NULL;
	char args[8192], path[4096];
	size_t na = 0, nb = 0;
	char *a, *b;

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "ctx");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");

	/* The same command twice writes the same bytes. */
	for (int i = 0; i < 2; i++) {
		snprintf(args, sizeof(args), "synth " SYNTH " --oni '%s/s%d.oni' --frames %d", tmp,
		         i, FRAMES);
		RXT_CHECK(run(args) == 0, "synth --oni %d", i);
	}
	a = slurp("s0.oni", &na);
	b = slurp("s1.oni", &nb);
	RXT_CHECK(a && b && na == nb && memcmp(a, b, na) == 0, "recordings identical");
	free(a);
	free(b);

	/* OpenNI2 plays back exactly the scenes the generator makes, frame by
	 * frame, and the scene moves. */
	rx_synth_defaults(&p, RX_GARMENT_TSHIRT, 4);
	p.intrinsics.fx *= 128.0 / p.width;
	p.intrinsics.cx = (p.intrinsics.cx + 0.5) * 128 / p.width - 0.5;
	p.intrinsics.fy *= 106.0 / p.height;
	p.intrinsics.cy = (p.intrinsics.cy + 0.5) * 106 / p.height - 0.5;
	p.width = 128;
	p.height = 106;
	p.supersample = 1;
	for (int f = 0; f < FRAMES; f++) {
		p.frame = f;
		RXT_REQUIRE(rx_synth_generate(ctx, &p, &gen[f]) == RX_OK, "synth %d: %s", f,
		            rx_ctx_errmsg(ctx));
	}
	RXT_CHECK(!same(&gen[0].scene.depth, &gen[FRAMES - 1].scene.depth), "the scene moves");
	snprintf(path, sizeof(path), "%s/s0.oni", tmp);
	RXT_OK(ctx, rx_oni_open(ctx, path, &o));
	if (o) {
		RXT_CHECK(rx_oni_frame_count(o) == FRAMES, "%ld frames", rx_oni_frame_count(o));
		for (int f = FRAMES - 1; f >= 0; f--) {
			struct rx_oni_frameset fs;
			RXT_OK(ctx, rx_oni_read(ctx, o, f, &fs));
			RXT_CHECK(same(&fs.img[RX_ONI_DEPTH], &gen[f].scene.depth) &&
			                  same(&fs.img[RX_ONI_COLOR], &gen[f].scene.color) &&
			                  same(&fs.img[RX_ONI_IR], &gen[f].scene.ir),
			          "frame %d as generated", f);
			rx_oni_frameset_free(&fs);
		}
		rx_oni_close(o);
	}

	/* capture: the frame set asked for, intrinsics from the field of view
	 * or as given. */
	snprintf(args, sizeof(args), "capture --oni '%s/s0.oni' --frame 1 -o '%s/cap'", tmp, tmp);
	RXT_CHECK(run(args) == 0, "capture");
	{
		struct rx_scene s;
		snprintf(path, sizeof(path), "%s/cap", tmp);
		RXT_OK(ctx, rx_scene_read(ctx, path, &s));
		RXT_CHECK(same(&s.depth, &gen[1].scene.depth) &&
		                  same(&s.color, &gen[1].scene.color) &&
		                  same(&s.ir, &gen[1].scene.ir) && s.depth_unit_m == 0.001,
		          "captured frame 1");
		RXT_CHECK(fabs(s.intrinsics.fx / p.intrinsics.fx - 1) < 1e-6 &&
		                  fabs(s.intrinsics.fy / p.intrinsics.fy - 1) < 1e-6 &&
		                  s.intrinsics.cx == 63.5 && s.intrinsics.cy == 52.5,
		          "intrinsics from the field of view: %g %g %g %g", s.intrinsics.fx,
		          s.intrinsics.fy, s.intrinsics.cx, s.intrinsics.cy);
		rx_scene_free(&s);
	}
	snprintf(args, sizeof(args),
	         "capture --oni '%s/s0.oni' --intrinsics 100,101.5,60.25,50 -o '%s/cap2'", tmp,
	         tmp);
	RXT_CHECK(run(args) == 0, "capture --intrinsics");
	{
		struct rx_scene s;
		snprintf(path, sizeof(path), "%s/cap2", tmp);
		RXT_OK(ctx, rx_scene_read(ctx, path, &s));
		RXT_CHECK(s.intrinsics.fx == 100 && s.intrinsics.fy == 101.5 &&
		                  s.intrinsics.cx == 60.25 && s.intrinsics.cy == 50 &&
		                  same(&s.depth, &gen[0].scene.depth),
		          "given intrinsics, frame 0 by default");
		rx_scene_free(&s);
	}
	snprintf(args, sizeof(args), "capture --oni '%s/s0.oni' --list", tmp);
	RXT_CHECK(run(args) == 0, "capture --list");
	a = slurp("out", NULL);
	RXT_CHECK(a && strstr(a, "3 frame sets") && strstr(a, "depth 128x106 @ 30 fps") &&
	                  strstr(a, "registration:"),
	          "list: %s", a ? a : "");
	free(a);

	/* The pipeline's input from a recording is the scene's bundle, less what a
	 * camera does not record (mask, joints, garment type): synth -o and --oni
	 * in one run, captured with the scene's intrinsics. */
	snprintf(args, sizeof(args), "synth " SYNTH " -o '%s/b' --oni '%s/b.oni' --frames 2", tmp,
	         tmp);
	RXT_CHECK(run(args) == 0, "synth -o and --oni");
	snprintf(args, sizeof(args),
	         "capture --oni '%s/b.oni' --intrinsics %.17g,%.17g,%.17g,%.17g -o '%s/bc'", tmp,
	         p.intrinsics.fx, p.intrinsics.fy, p.intrinsics.cx, p.intrinsics.cy, tmp);
	RXT_CHECK(run(args) == 0, "capture frame 0");
	{
		struct rx_scene s1, s2;
		snprintf(path, sizeof(path), "%s/b/scene", tmp);
		RXT_OK(ctx, rx_scene_read(ctx, path, &s1));
		snprintf(path, sizeof(path), "%s/bc", tmp);
		RXT_OK(ctx, rx_scene_read(ctx, path, &s2));
		RXT_CHECK(same(&s1.depth, &s2.depth) && same(&s1.color, &s2.color) &&
		                  same(&s1.ir, &s2.ir) && s1.depth_unit_m == s2.depth_unit_m &&
		                  s1.intrinsics.fx == s2.intrinsics.fx &&
		                  s1.intrinsics.fy == s2.intrinsics.fy &&
		                  s1.intrinsics.cx == s2.intrinsics.cx &&
		                  s1.intrinsics.cy == s2.intrinsics.cy,
		          "scene from the recording = scene from the bundle");
		rx_scene_free(&s1);
		rx_scene_free(&s2);
	}

	/* Errors: one line each, nothing written. */
	snprintf(args, sizeof(args), "capture --oni '%s/s0.oni' --frame 3 -o '%s/c3'", tmp, tmp);
	fails(args, 2, "frames 0..2");
	exists_not("c3");
	a = slurp("s0.oni", &na);
	if (a) {
		snprintf(path, sizeof(path), "%s/cut.oni", tmp);
		RXT_OK(NULL, rx_fs_write(NULL, path, a, na - 100));
	}
	free(a);
	snprintf(args, sizeof(args), "capture --oni '%s/cut.oni' -o '%s/c4'", tmp, tmp);
	fails(args, 2, "truncated");
	exists_not("c4");
	snprintf(args, sizeof(args), "capture --oni '%s/none.oni' -o '%s/c5'", tmp, tmp);
	fails(args, 2, "cannot open");
	fails("capture -o x", 2, "--oni");
	fails("capture --oni a.oni --device any -o x", 2, "one of");
	fails("capture --device any --frame 2 -o x", 2, "--frame");
	fails("capture --oni a.oni --intrinsics 1,2,3 -o x", 2, "--intrinsics");
	fails("capture --oni a.oni", 2, "-o");
	snprintf(args, sizeof(args), "synth " SYNTH " --oni '%s/f.oni' --frames 0", tmp);
	fails(args, 2, "--frames");
	exists_not("f.oni");

	/* A camera: none is attached here, so a one-line error (exit 3); with one
	 * attached, a scene. */
	snprintf(args, sizeof(args), "capture --device any -o '%s/dev'", tmp);
	{
		int rc = run(args);
		char *err = slurp("err", NULL);
		char p2[4096];
		struct stat sb;
		snprintf(p2, sizeof(p2), "%s/dev/scene.json", tmp);
		RXT_CHECK((rc == 3 && lines(err) == 1 && strstr(err, "OpenNI2 cannot open")) ||
		                  (rc == 0 && stat(p2, &sb) == 0),
		          "device: exit %d, %s", rc, err ? err : "");
		free(err);
	}

	for (int f = 0; f < FRAMES; f++)
		rx_synth_free(&gen[f]);
	rx_fs_remove_tree(NULL, tmp);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
