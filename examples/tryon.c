/* An embedder of retex: include/retex.h alone, linked against the installed
 * library (tests/900_install.c builds it with pkg-config and with CMake).
 *
 *   tryon_example [--prepare] [--render cpu|vulkan] SCENE_DIR GARMENT_DIR OUT.png
 *       the scene and garment bundles (as `retex run --scene --garment`)
 *   tryon_example [--render ...] --images COLOR DEPTH IR MASK PHOTO TYPE PHOTO_MASK OUT.png
 *       the same from image files (IR, MASK, PHOTO_MASK may be "-": none)
 *
 * Writes the retextured frame as PNG and prints the report. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <retex.h>

static int fail(struct rx_ctx *ctx, enum rx_status st)
{
	fprintf(stderr, "tryon_example: %s (%s; at %s)\n", rx_ctx_errmsg(ctx), rx_status_str(st),
	        rx_ctx_errplace(ctx));
	return 1;
}

static struct rx_blob file(const char *path)
{
	struct rx_blob b = {0};
	if (strcmp(path, "-") != 0)
		b.path = path;
	return b;
}

int main(int argc, char **argv)
{
	struct rx_ctx *ctx = NULL;
	struct rx_capture *cap = NULL;
	struct rx_item *item = NULL;
	struct rx_engine *eng = NULL;
	struct rx_result *res = NULL;
	struct rx_engine_opts eo;
	const char *out;
	void *png = NULL;
	size_t size = 0;
	FILE *f;
	enum rx_status st;
	int rc = 1, a = 1, prepare = 0;

	rx_engine_defaults(&eo);
	if (argc > a && !strcmp(argv[a], "--prepare")) {
		prepare = 1; /* the item's own part made before the try-on */
		a++;
	}
	if (argc > a + 1 && !strcmp(argv[a], "--render")) {
		eo.render = !strcmp(argv[a + 1], "cpu") ? RX_IMPL_CPU : RX_IMPL_VULKAN;
		eo.render_auto = 0; /* as given */
		a += 2;
	}
	if ((st = rx_ctx_create(&ctx)) != RX_OK)
		return 1;
	if (argc - a == 3) {
		if ((st = rx_capture_load(ctx, argv[a], &cap)) != RX_OK ||
		    (st = rx_item_load(ctx, argv[a + 1], &item)) != RX_OK)
			goto done;
		out = argv[a + 2];
	} else if (argc - a == 9 && !strcmp(argv[a], "--images")) {
		struct rx_capture_desc d;
		struct rx_blob photo = file(argv[a + 5]), pmask = file(argv[a + 7]);
		memset(&d, 0, sizeof(d));
		d.color = file(argv[a + 1]);
		d.depth = file(argv[a + 2]);
		d.ir = file(argv[a + 3]);
		d.mask = file(argv[a + 4]);
		if ((st = rx_capture_create(ctx, &d, &cap)) != RX_OK ||
		    (st = rx_item_from_photo(ctx, &photo, argv[a + 6], &pmask, &item)) != RX_OK)
			goto done;
		out = argv[a + 8];
	} else {
		fprintf(stderr, "usage: see examples/tryon.c\n");
		rx_ctx_destroy(ctx);
		return 2;
	}
	if ((prepare && (st = rx_item_prepare(ctx, item, &eo)) != RX_OK) ||
	    (st = rx_engine_create(ctx, &eo, &eng)) != RX_OK ||
	    (st = rx_engine_tryon(eng, cap, (const struct rx_item *const *)&item, 1, &res)) !=
	            RX_OK ||
	    (st = rx_result_png(ctx, res, &png, &size)) != RX_OK)
		goto done;
	if (!(f = fopen(out, "wb"))) {
		fprintf(stderr, "tryon_example: %s: cannot open\n", out);
		goto done;
	}
	if ((fwrite(png, 1, size, f) != size) | (fclose(f) != 0)) {
		fprintf(stderr, "tryon_example: %s: cannot write\n", out);
		goto done;
	}
	printf("%s\n", rx_result_report(res));
	rc = 0;
done:
	if (rc && st != RX_OK)
		fail(ctx, st);
	rx_free(png);
	rx_result_destroy(res);
	rx_engine_destroy(eng);
	rx_item_destroy(item);
	rx_capture_destroy(cap);
	rx_ctx_destroy(ctx);
	return rc;
}
