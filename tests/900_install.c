/* The installed library as an embedder meets it: cmake --install into a
 * prefix inside the build tree, examples/tryon.c built against that copy
 * with pkg-config and with find_package(retex), the public header standing
 * alone, and the program's PNG byte for byte `retex run`'s retextured.png,
 * from the bundles and from the bundles' image files. */
#include <string.h>

#include "rxtest.h"
#include "rxtest_cli.h"

/* Runs a shell command with its output in tmp/log; returns the exit code. */
static int sh(const char *cmd)
{
	char full[16500];
	int rc;

	snprintf(full, sizeof(full), "( %.16000s ) >'%s/log' 2>&1", cmd, tmp);
	rc = system(full);
	return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static int same_file(const char *a, const char *b)
{
	size_t na = 0, nb = 0;
	char *x = slurp(a, &na), *y = slurp(b, &nb);
	int same = x && y && na == nb && memcmp(x, y, na) == 0;

	free(x);
	free(y);
	return same;
}

static const char *log_text(void)
{
	static char buf[4096];
	char *l = slurp("log", NULL);

	snprintf(buf, sizeof(buf), "%s", l ? l : "");
	free(l);
	return buf;
}

int main(void)
{
	const char *build = getenv("RETEX_BUILD_DIR"), *cm = getenv("RETEX_CMAKE");
	const char *src = getenv("RETEX_SOURCE_DIR"), *cc = getenv("RETEX_CC");
	const char *xf = getenv("RETEX_EXAMPLE_CFLAGS");
	char cmd[16384], prefix[1024], pc[1200];
	char *hdr;

	bin = getenv("RETEX_BIN");
	if (!bin || !build || !cm || !src || !cc)
		RXT_SKIP("RETEX_BIN, RETEX_BUILD_DIR, RETEX_CMAKE, RETEX_CC not set (run through "
		         "ctest)");
	xf = xf ? xf : "";
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	snprintf(prefix, sizeof(prefix), "%s/install-test", build);
	snprintf(cmd, sizeof(cmd), "rm -rf '%s' && '%s' --install '%s' --prefix '%s'", prefix, cm,
	         build, prefix);
	RXT_REQUIRE(sh(cmd) == 0, "cmake --install: %s", log_text());

	/* The header is the whole API: nothing but the C library's headers. */
	snprintf(cmd, sizeof(cmd),
	         "grep '^#include' '%s/include/retex.h' | grep -v -e '<stddef.h>' "
	         "-e '<stdint.h>'",
	         prefix);
	RXT_CHECK(sh(cmd) == 1, "retex.h includes only stddef.h and stdint.h: %s", log_text());
	snprintf(cmd, sizeof(cmd), "cp '%s/include/retex.h' '%s/h.h'", prefix, tmp);
	RXT_REQUIRE(sh(cmd) == 0, "copy header");
	hdr = slurp("h.h", NULL);
	RXT_CHECK(hdr && !strstr(hdr, "cl_") && !strstr(hdr, "Vk") && !strstr(hdr, "cJSON *") &&
	                  !strstr(hdr, "struct cJSON") && !strstr(hdr, "cv::"),
	          "no OpenCL, Vulkan, cJSON or OpenCV names in retex.h");
	free(hdr);
	(void)lines;

	/* pkg-config: the compile and link line an embedder's Makefile uses. */
	snprintf(pc, sizeof(pc), "PKG_CONFIG_PATH=\"$(dirname \"$(find '%s' -name retex.pc)\")\"",
	         prefix);
	snprintf(cmd, sizeof(cmd),
	         "export %s && '%s' -std=c11 -Wall -Wextra -Werror %s '%s/examples/tryon.c' "
	         "$(pkg-config --cflags --libs retex) "
	         "-Wl,-rpath,\"$(pkg-config --variable=libdir retex)\" -o '%s/ex_pc'",
	         pc, cc, xf, src, tmp);
	RXT_CHECK(sh(cmd) == 0, "build with pkg-config: %s", log_text());
	/* CMake: find_package(retex) and retex::retex. */
	snprintf(
	        cmd, sizeof(cmd),
	        "'%s' -S '%s/examples' -B '%s/cm' -DCMAKE_PREFIX_PATH='%s' -DCMAKE_C_COMPILER='%s' "
	        "-DCMAKE_C_FLAGS='-Werror %s' && '%s' --build '%s/cm'",
	        cm, src, tmp, prefix, cc, xf, cm, tmp);
	RXT_CHECK(sh(cmd) == 0, "build with find_package: %s", log_text());

	snprintf(cmd, sizeof(cmd), "synth --garment tshirt --seed 7 -o '%s/a'", tmp);
	RXT_REQUIRE(run(cmd) == 0, "synth");
	snprintf(cmd, sizeof(cmd),
	         "run --scene '%s/a/scene' --garment '%s/a/garment' -o '%s/r' "
	         "--render cpu",
	         tmp, tmp, tmp);
	RXT_REQUIRE(run(cmd) == 0, "retex run");
	snprintf(cmd, sizeof(cmd), "'%s/ex_pc' --render cpu '%s/a/scene' '%s/a/garment' '%s/b.png'",
	         tmp, tmp, tmp, tmp);
	RXT_CHECK(sh(cmd) == 0, "example on the bundles: %s", log_text());
	RXT_CHECK(same_file("b.png", "r/retextured.png"), "bundles: the PNG of retex run");
	snprintf(cmd, sizeof(cmd),
	         "'%s/ex_pc' --prepare --render cpu '%s/a/scene' '%s/a/garment' '%s/p.png'", tmp,
	         tmp, tmp, tmp);
	RXT_CHECK(sh(cmd) == 0 && strstr(log_text(), "\"garment_part\":\"prepared\""),
	          "a prepared item: %s", log_text());
	RXT_CHECK(same_file("p.png", "r/retextured.png"), "prepared: the PNG of retex run");
	snprintf(cmd, sizeof(cmd),
	         "'%s/cm/tryon_example' --render cpu --images '%s/a/scene/color.png' "
	         "'%s/a/scene/depth.png' '%s/a/scene/ir.png' '%s/a/scene/mask.png' "
	         "'%s/a/garment/image.png' tshirt '%s/a/garment/mask.png' '%s/i.png'",
	         tmp, tmp, tmp, tmp, tmp, tmp, tmp, tmp);
	RXT_CHECK(sh(cmd) == 0, "example on the images: %s", log_text());
	RXT_CHECK(same_file("i.png", "r/retextured.png"), "images: the PNG of retex run");
	RXT_CHECK(strstr(log_text(), "\"correspondences\":") != NULL, "the report is printed");

	/* An error reaches the embedder as status, message and place. */
	snprintf(cmd, sizeof(cmd), "'%s/ex_pc' '%s/nowhere' '%s/a/garment' '%s/x.png'", tmp, tmp,
	         tmp, tmp);
	RXT_CHECK(sh(cmd) == 1, "a missing scene fails");
	RXT_CHECK(strstr(log_text(), "scene.json") && strstr(log_text(), "RX_ERR_IO") &&
	                  strstr(log_text(), ".c:"),
	          "message, status and place: %s", log_text());
	snprintf(cmd, sizeof(cmd),
	         "'%s/ex_pc' --images '%s/a/scene/color.png' '%s/a/scene/color.png' - - "
	         "'%s/a/garment/image.png' tshirt - '%s/x.png'",
	         tmp, tmp, tmp, tmp, tmp);
	RXT_CHECK(sh(cmd) == 1 && strstr(log_text(), "depth"), "an 8-bit depth is refused: %s",
	          log_text());
	snprintf(cmd, sizeof(cmd),
	         "'%s/ex_pc' --images '%s/a/scene/color.png' '%s/a/scene/depth.png' - - "
	         "'%s/a/garment/image.png' hat - '%s/x.png'",
	         tmp, tmp, tmp, tmp, tmp);
	RXT_CHECK(sh(cmd) == 1 && strstr(log_text(), "hat"), "an unknown type is refused: %s",
	          log_text());
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
