/* retex run on inputs as users have them: a scene as colour, depth, IR and
 * mask files (the same bytes as from its bundle), a garment photo with its
 * type, and the bad forms of each answered with one line and exit 2. */
#include <string.h>
#include <sys/stat.h>

#include "rxtest.h"
#include "rxtest_cli.h"

static int same(const char *a, const char *b)
{
	size_t na = 0, nb = 0;
	char *x = slurp(a, &na), *y = slurp(b, &nb);
	int ok = x && y && na == nb && !memcmp(x, y, na);

	free(x);
	free(y);
	return ok;
}

/* run ARGS must fail with exit 2 and one line naming want. */
static void refused(const char *args, const char *want)
{
	char *err;
	int rc = run(args);

	err = slurp("err", NULL);
	RXT_CHECK(rc == 2 && err && lines(err) == 1 && strstr(err, want), "%s: rc %d, %s", args, rc,
	          err ? err : "");
	free(err);
}

int main(void)
{
	char args[16384], sc[4096];
	char *err, *rep;
	int rc;

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	snprintf(args, sizeof(args), "synth --garment tshirt --seed 7 -o '%s/a'", tmp);
	RXT_REQUIRE(run(args) == 0, "synth");
	snprintf(args, sizeof(args), "synth --garment tshirt --seed 3 --size 256x212 -o '%s/s'",
	         tmp);
	RXT_REQUIRE(run(args) == 0, "synth small");
	snprintf(args, sizeof(args),
	         "run --scene '%s/a/scene' --garment '%s/a/garment' -o '%s/r1' --render cpu", tmp,
	         tmp, tmp);
	RXT_REQUIRE(run(args) == 0, "run on the bundles");

	/* The bundle's own files, Kinect v2's nominal intrinsics as in its scene.json. */
	snprintf(sc, sizeof(sc),
	         "--color '%s/a/scene/color.png' --depth '%s/a/scene/depth.png' --ir "
	         "'%s/a/scene/ir.png' --mask '%s/a/scene/mask.png'",
	         tmp, tmp, tmp, tmp);
	snprintf(args, sizeof(args), "run %s --garment '%s/a/garment' -o '%s/r2' --render cpu", sc,
	         tmp, tmp);
	rc = run(args);
	err = slurp("err", NULL);
	RXT_CHECK(rc == 0, "run on the image files: %s", err ? err : "");
	free(err);
	RXT_CHECK(same("r1/retextured.png", "r2/retextured.png") &&
	                  same("r1/mapping.pfm", "r2/mapping.pfm"),
	          "images give the bundle's bytes");
	snprintf(args, sizeof(args),
	         "run %s --intrinsics 365.456,365.456,254.878,205.395 --depth-unit 0.001 --garment "
	         "'%s/a/garment' -o '%s/r3' --render cpu",
	         sc, tmp, tmp);
	RXT_CHECK(run(args) == 0 && same("r1/retextured.png", "r3/retextured.png"),
	          "explicit intrinsics, the same bytes");

	/* A garment photo with its type (GrabCut finds its mask). */
	snprintf(args, sizeof(args),
	         "run --scene '%s/a/scene' --garment '%s/a/garment/image.png' --type tshirt -o "
	         "'%s/p' --render cpu",
	         tmp, tmp, tmp);
	rc = run(args);
	err = slurp("err", NULL);
	RXT_CHECK(rc == 0, "a garment photo: %s", err ? err : "");
	free(err);
	rep = slurp("p/report.json", NULL);
	RXT_CHECK(rep && strstr(rep, "image.png") && strstr(rep, "mapped_inside_garment"),
	          "its report");
	free(rep);

	snprintf(args, sizeof(args),
	         "run --scene '%s/a/scene' --garment '%s/a/garment/image.png' "
	         "-o '%s/x' --render cpu",
	         tmp, tmp, tmp);
	refused(args, "--type");
	snprintf(args, sizeof(args),
	         "run --scene '%s/a/scene' --garment '%s/a/garment/image.png' "
	         "--type hat -o '%s/x' --render cpu",
	         tmp, tmp, tmp);
	refused(args, "hat");
	snprintf(args, sizeof(args),
	         "run --color '%s/a/scene/color.png' --garment '%s/a/garment' "
	         "-o '%s/x' --render cpu",
	         tmp, tmp, tmp);
	refused(args, "depth");
	snprintf(args, sizeof(args),
	         "run --color '%s/a/scene/color.png' --depth "
	         "'%s/a/scene/mask.png' --garment '%s/a/garment' -o '%s/x' --render cpu",
	         tmp, tmp, tmp, tmp);
	refused(args, "depth");
	snprintf(args, sizeof(args),
	         "run --color '%s/a/scene/color.png' --depth "
	         "'%s/s/scene/depth.png' --garment '%s/a/garment' -o '%s/x' --render cpu",
	         tmp, tmp, tmp, tmp);
	refused(args, "size");
	snprintf(args, sizeof(args),
	         "run --color '%s/s/scene/color.png' --depth "
	         "'%s/s/scene/depth.png' --garment '%s/a/garment' -o '%s/x' --render cpu",
	         tmp, tmp, tmp, tmp);
	refused(args, "intrinsics");
	snprintf(args, sizeof(args),
	         "run %s --intrinsics nan,365,254,205 --garment "
	         "'%s/a/garment' -o '%s/x' --render cpu",
	         sc, tmp, tmp);
	refused(args, "intrinsics");
	snprintf(args, sizeof(args), "run %s --intrinsics 1,2,3 --garment '%s/a/garment' -o '%s/x'",
	         sc, tmp, tmp);
	refused(args, "--intrinsics");
	snprintf(args, sizeof(args),
	         "run %s --scene '%s/a/scene' --garment '%s/a/garment' -o "
	         "'%s/x'",
	         sc, tmp, tmp, tmp);
	refused(args, "one of --scene");
	{
		char jp[1024];
		FILE *f;
		snprintf(jp, sizeof(jp), "%s/joints.json", tmp);
		f = fopen(jp, "w");
		RXT_REQUIRE(f && fputs("{\"Nose\": [1, 2]}", f) >= 0 && fclose(f) == 0, "joints");
		snprintf(args, sizeof(args),
		         "run %s --joints '%s' --garment '%s/a/garment' -o '%s/x' "
		         "--render cpu",
		         sc, jp, tmp, tmp);
		refused(args, "Nose");
	}
	{
		struct stat sb;
		char x[1024];
		snprintf(x, sizeof(x), "%s/x", tmp);
		RXT_CHECK(stat(x, &sb) != 0, "nothing written by a refused run");
	}
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
