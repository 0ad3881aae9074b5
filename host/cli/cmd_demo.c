/* retex demo: the README's main command. Generates a t-shirt and a
 * long-sleeve scene, runs the stages that exist, writes a picture sheet and
 * says which stages are not built yet. */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "core/cl.h"
#include "core/fs.h"
#include "core/vk.h"
#include "io/imageio.h"
#include "render/sheet.h"
#include "synth/synth.h"

void rx_usage_demo(void)
{
	printf("usage: retex demo [-o DIR]\n"
	       "\n"
	       "Generates a t-shirt and a long-sleeve scene with 'retex synth' into DIR (default\n"
	       "out/demo), retextures them with every stage built so far, and writes\n"
	       "DIR/sheet.png: per scene the colour frame, the flat garment, the ground-truth\n"
	       "mapping and the depth. Prints which stages ran and which are not built yet.\n");
}

/* Stages of the pipeline not built yet, with the issue that builds them. */
static const char *const missing[][2] = {
        {"segment", "GrabCut garment masks and contours (issue 3)"},
        {"register", "GMM contour registration (issue 4)"},
        {"mesh+geodesic", "depth mesh and geodesic fields (issue 5)"},
        {"tps", "geodesic thin-plate spline mapping (issue 6)"},
        {"render", "IR shading and compositing on Vulkan (issue 7)"},
};

static void report_devices(struct rx_ctx *ctx)
{
	struct rx_cl *cl;
	struct rx_vk *vk;

	if (rx_cl_get(ctx, &cl) == RX_OK)
		printf("  OpenCL device: %s\n", rx_cl_info(cl)->name);
	else
		printf("  OpenCL device: none (%s)\n", rx_ctx_errmsg(ctx));
	if (rx_vk_get(ctx, &vk) == RX_OK)
		printf("  Vulkan device: %s\n", rx_vk_info(vk)->name);
	else
		printf("  Vulkan device: none (%s)\n", rx_ctx_errmsg(ctx));
	rx_ctx_clear_error(ctx);
}

int rx_cmd_demo(struct rx_ctx *ctx, int argc, char **argv)
{
	static const enum rx_garment_type types[2] = {RX_GARMENT_TSHIRT, RX_GARMENT_LONGSLEEVE};
	struct rx_synth_out out[2];
	struct rx_image pics[2][2], sheet;
	const struct rx_image *cells[8];
	const char *dir = "out/demo";
	char path[4096];
	enum rx_status st = RX_OK;

	memset(out, 0, sizeof(out));
	memset(pics, 0, sizeof(pics));
	memset(&sheet, 0, sizeof(sheet));
	for (int i = 1; i < argc; i++) {
		if ((!strcmp(argv[i], "-o") || !strcmp(argv[i], "--output")) && i + 1 < argc)
			dir = argv[++i];
		else
			return rx_cli_usage_error("demo", "unexpected '%s'", argv[i]);
	}
	printf("retex demo\n");
	report_devices(ctx);
	for (int t = 0; t < 2 && st == RX_OK; t++) {
		struct rx_synth_params p;
		char sub[4096];
		rx_synth_defaults(&p, types[t], (uint64_t)(t + 1));
		st = rx_synth_generate(ctx, &p, &out[t]);
		if (st == RX_OK)
			st = rx_fs_join(ctx, sub, sizeof(sub), dir, rx_garment_type_name(types[t]));
		if (st == RX_OK)
			st = rx_synth_write(ctx, sub, &out[t]);
		if (st == RX_OK)
			st = rx_sheet_uv(ctx, &out[t].truth.uv, out[t].garment.image.width,
			                 out[t].garment.image.height, &pics[t][0]);
		if (st == RX_OK)
			st = rx_sheet_depth(ctx, &out[t].scene.depth, 1000, 4000, &pics[t][1]);
		if (st == RX_OK)
			printf("  synth: %s scene -> %s/{scene,garment,truth}\n",
			       rx_garment_type_name(types[t]), sub);
		cells[4 * t + 0] = &out[t].scene.color;
		cells[4 * t + 1] = &out[t].garment.image;
		cells[4 * t + 2] = &pics[t][0];
		cells[4 * t + 3] = &pics[t][1];
	}
	if (st == RX_OK)
		st = rx_sheet_compose(ctx, cells, 2, 4, 424, &sheet);
	if (st == RX_OK)
		st = rx_fs_join(ctx, path, sizeof(path), dir, "sheet.png");
	if (st == RX_OK)
		st = rx_png_write(ctx, path, &sheet);
	if (st == RX_OK) {
		printf("  not built yet, so not run:\n");
		for (size_t i = 0; i < sizeof(missing) / sizeof(missing[0]); i++)
			printf("    %-14s %s\n", missing[i][0], missing[i][1]);
		printf("  sheet (colour | flat garment | ground-truth mapping | depth): %s\n",
		       path);
	}
	for (int t = 0; t < 2; t++) {
		rx_synth_free(&out[t]);
		rx_image_free(&pics[t][0]);
		rx_image_free(&pics[t][1]);
	}
	rx_image_free(&sheet);
	return st == RX_OK ? 0 : rx_cli_fail(ctx, st);
}
