/* retex map: the garment coordinate of every garment pixel of a scene. */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "core/registry.h"
#include "core/fs.h"
#include "io/imageio.h"
#include "pipeline/map.h"

void rx_usage_map(void)
{
	struct rx_map_opts d; /* the defaults the help states are the ones used */

	rx_map_defaults(&d);
	printf("usage: retex map --scene DIR --garment DIR -o OUT [options]\n"
	       "\n"
	       "Segments both, registers the contours, builds the depth mesh and its geodesic\n"
	       "fields, solves the thin-plate spline and writes OUT/mapping.pfm (per scene pixel\n"
	       "the photo pixel x, y it shows and 1; 0 elsewhere, like truth/uv.pfm) and\n"
	       "OUT/preview.png (the photo pulled through the mapping, no shading).\n"
	       "\n"
	       "options:\n"
	       "  --method isometric|default   the default (%s): the straight-distance spline\n"
	       "                               through CPD's partners, refined by the cloth's\n"
	       "                               near-isometry (docs/eval.md)\n"
	       "  --method region              the same without the refinement\n"
	       "  --method geodesic|euclidean  the paper's spline (GM-TPS) or its straight twin\n"
	       "  --method cpd|nricp           a baseline instead of the spline "
	       "(docs/baselines.md)\n"
	       "  --lambda X                   regulariser, relative to the kernel (%g; "
	       "docs/tps.md)\n"
	       "  --device cpu|opencl          geodesic fields and spline (cpu)\n"
	       "  --segment                    run GrabCut even where a bundle has a mask.png\n",
	       rx_map_method_name(RX_MAP_DEFAULT), d.lambda_rel);
}

int rx_cmd_map(struct rx_ctx *ctx, int argc, char **argv)
{
	const char *scene_dir = NULL, *garment_dir = NULL, *out_dir = NULL;
	enum rx_map_method method = RX_MAP_DEFAULT;
	struct rx_map_opts o;
	struct rx_scene s = {0};
	struct rx_garment g = {0};
	struct rx_map_scene *ms = NULL;
	struct rx_map_garment *mg = NULL;
	struct rx_map_result r = {0};
	struct rx_image preview = {0};
	struct rx_fs_stage stage = {{0}, {0}};
	char path[4096];
	enum rx_status st;

	rx_map_defaults(&o);
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (!strcmp(a, "--segment")) {
			o.use_given_mask = 0;
			continue;
		}
		if (!v)
			return rx_cli_usage_error("map", "%s needs a value", a);
		i++;
		if (!strcmp(a, "--scene"))
			scene_dir = v;
		else if (!strcmp(a, "--garment"))
			garment_dir = v;
		else if (!strcmp(a, "-o") || !strcmp(a, "--output"))
			out_dir = v;
		else if (!strcmp(a, "--method") && !rx_map_method_parse(v, &method))
			;
		else if (!strcmp(a, "--lambda") && !rx_cli_parse_double(v, &o.lambda_rel))
			;
		else if (!strcmp(a, "--device")) {
			/* The compute path: geodesic fields and spline alike. */
			const struct rx_impl_entry *e;
			if (rx_cli_impl("map", a, &rx_tps_registry, v, &e))
				return 2;
			o.impl = (enum rx_impl)e->impl;
		} else
			return rx_cli_usage_error("map", "bad option or value: %s %s", a, v);
	}
	if (!scene_dir || !garment_dir || !out_dir)
		return rx_cli_usage_error("map", "--scene, --garment and -o are required");
	if (rx_cli_parse_only)
		return 0;
	o.geodesic_fields = method == RX_MAP_GEODESIC;
	if ((st = rx_scene_read(ctx, scene_dir, &s)) != RX_OK ||
	    (st = rx_garment_read(ctx, garment_dir, &g)) != RX_OK ||
	    (st = rx_map_scene_create(ctx, &s, &o, &ms)) != RX_OK ||
	    (st = rx_map_garment_create(ctx, &g, &o, &mg)) != RX_OK ||
	    (st = rx_map_pair(ctx, ms, mg, method, &o, &r)) != RX_OK ||
	    (st = rx_map_preview(ctx, &s, &g.image, &r.mapping, &preview)) != RX_OK)
		goto out;
	/* Everything is computed before anything is written, and OUT appears whole. */
	if ((st = rx_fs_stage_begin(ctx, out_dir, &stage)) != RX_OK ||
	    (st = rx_fs_join(ctx, path, sizeof(path), stage.tmp, "mapping.pfm")) != RX_OK ||
	    (st = rx_pfm_write(ctx, path, &r.mapping)) != RX_OK ||
	    (st = rx_fs_join(ctx, path, sizeof(path), stage.tmp, "preview.png")) != RX_OK ||
	    (st = rx_png_write(ctx, path, &preview)) != RX_OK ||
	    (st = rx_fs_stage_commit(ctx, &stage)) != RX_OK)
		goto out;
	printf("retex map: %s, %zu correspondences, %zu vertices, condition %.3g -> "
	       "%s/{mapping.pfm,"
	       "preview.png}\n",
	       rx_map_method_name(method), r.n_corr, r.n_vertices, r.tps.cond, out_dir);
out:
	rx_fs_stage_abort(&stage);
	rx_image_free(&preview);
	rx_map_result_free(&r);
	rx_map_garment_destroy(mg);
	rx_map_scene_destroy(ms);
	rx_garment_free(&g);
	rx_scene_free(&s);
	return st == RX_OK ? 0 : rx_cli_fail(ctx, st);
}
