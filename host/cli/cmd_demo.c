/* retex demo: the README's main command. Generates a t-shirt and a
 * long-sleeve scene, retextures each with its own flat garment through the
 * whole pipeline (GrabCut, contour registration, depth mesh, geodesic
 * fields, thin-plate spline, IR shading and compositing), writes a picture
 * sheet and reports the landmark error against the ground truth. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "core/registry.h"
#include "core/cl.h"
#include "core/fs.h"
#include "core/vk.h"
#include "eval/eval.h"
#include "io/imageio.h"
#include "render/render.h"
#include "render/sheet.h"
#include "synth/synth.h"
#include "pipeline/map.h"

void rx_usage_demo(void)
{
	printf("usage: retex demo [-o DIR] [--render cpu|vulkan]\n"
	       "\n"
	       "Generates a t-shirt and a long-sleeve scene with 'retex synth' into DIR (default\n"
	       "out/demo), retextures each through the whole pipeline and writes\n"
	       "DIR/TYPE/retextured.png, DIR/TYPE/other-garment.png and DIR/sheet.png: per scene\n"
	       "the colour frame, the flat garment, the contour correspondences, the result and\n"
	       "the scene in another garment of its type (sleeves laid as shops lay them), all\n"
	       "by the default method. Prints its landmark error against the ground truth beside\n"
	       "the paper's geodesic spline's. --render picks the renderer (vulkan where a Vulkan\n"
	       "device opens, else cpu).\n");
}

struct scene_run {
	struct rx_synth_out syn, other; /* other: another garment of the same type */
	struct rx_image corr, result, retextured;
};

/* The landmark error of method on the pair (own garment: the truth applies). */
static enum rx_status lm_error(struct rx_ctx *ctx, struct rx_map_scene *ms,
                               const struct rx_map_garment *mg, const struct rx_synth_out *syn,
                               enum rx_map_method method, const struct rx_map_opts *o,
                               struct rx_eval_landmarks *lm)
{
	struct rx_map_result r;
	enum rx_status st = rx_map_pair(ctx, ms, mg, method, o, &r);

	if (st == RX_OK)
		st = rx_eval_landmarks(ctx, &r.mapping, &syn->garment, &syn->truth, 20, lm);
	rx_map_result_free(&r);
	return st;
}

/* The scene worn in another garment: the point of a retexturing. */
static enum rx_status other_garment(struct rx_ctx *ctx, struct rx_map_scene *ms,
                                    const struct rx_map_opts *o, struct rx_render *rd,
                                    const struct rx_render_params *rp, enum rx_garment_type type,
                                    uint64_t seed, struct scene_run *sr)
{
	struct rx_synth_params p;
	struct rx_map_garment *mg = NULL;
	struct rx_map_result r = {0};
	struct rx_render_info info;
	enum rx_status st;

	rx_synth_defaults(&p, type, seed);
	p.layout = RX_SYNTH_LAYOUT_SEEDED; /* the sleeves as shops lay them */
	if ((st = rx_synth_generate(ctx, &p, &sr->other)) == RX_OK &&
	    (st = rx_map_garment_create(ctx, &sr->other.garment, o, &mg)) == RX_OK &&
	    (st = rx_map_pair(ctx, ms, mg, RX_MAP_DEFAULT, o, &r)) == RX_OK &&
	    (st = rx_render_set_garment(rd, &sr->other.garment.image)) == RX_OK)
		st = rx_render_mapping(rd, &sr->syn.scene, ms, &r, rp, &sr->retextured, &info);
	rx_map_result_free(&r);
	rx_map_garment_destroy(mg);
	return st;
}

static enum rx_status one(struct rx_ctx *ctx, enum rx_garment_type type, uint64_t seed,
                          const char *dir, enum rx_impl render_impl, struct scene_run *sr)
{
	struct rx_synth_params p;
	struct rx_map_opts o;
	struct rx_map_scene *ms = NULL;
	struct rx_map_garment *mg = NULL;
	struct rx_map_result r = {0};
	struct rx_render *rd = NULL;
	struct rx_render_info info;
	struct rx_render_params rp;
	struct rx_eval_landmarks lm, paper;
	const struct rx_mesh *m;
	char sub[2048], path[4096];
	const double(*sc)[2], (*gc)[2];
	size_t ns, ng;
	enum rx_status st;
	double t0;

	rx_synth_defaults(&p, type, seed);
	if ((st = rx_synth_generate(ctx, &p, &sr->syn)) != RX_OK ||
	    (st = rx_fs_join(ctx, sub, sizeof(sub), dir, rx_garment_type_name(type))) != RX_OK ||
	    (st = rx_synth_write(ctx, sub, &sr->syn)) != RX_OK)
		return st;
	t0 = rx_now_ms();
	rx_map_defaults(&o);
	o.use_given_mask = 0; /* segment for real: the synthetic mask is ground truth */
	if ((st = rx_map_scene_create(ctx, &sr->syn.scene, &o, &ms)) != RX_OK ||
	    (st = rx_map_garment_create(ctx, &sr->syn.garment, &o, &mg)) != RX_OK ||
	    (st = rx_map_pair(ctx, ms, mg, RX_MAP_DEFAULT, &o, &r)) != RX_OK ||
	    (st = lm_error(ctx, ms, mg, &sr->syn, RX_MAP_GEODESIC, &o, &paper)) != RX_OK)
		goto out;
	m = rx_map_scene_mesh(ms);
	rx_render_defaults(&rp);
	if ((st = rx_render_create(ctx, render_impl, &rd)) != RX_OK ||
	    (st = rx_render_set_garment(rd, &sr->syn.garment.image)) != RX_OK ||
	    (st = rx_render_mapping(rd, &sr->syn.scene, ms, &r, &rp, &sr->result, &info)) != RX_OK)
		goto out;
	sc = rx_map_scene_contour(ms, &ns);
	gc = rx_map_garment_contour(mg, &ng);
	if ((st = rx_sheet_correspondences(ctx, sc, ns, gc, ng, (const double(*)[2])r.scene_pts,
	                                   (const double(*)[2])r.garment_pts, r.n_corr, 424,
	                                   &sr->corr)) != RX_OK ||
	    (st = rx_fs_join(ctx, path, sizeof(path), sub, "retextured.png")) != RX_OK ||
	    (st = rx_png_write(ctx, path, &sr->result)) != RX_OK ||
	    (st = rx_eval_landmarks(ctx, &r.mapping, &sr->syn.garment, &sr->syn.truth, 20, &lm)) !=
	            RX_OK)
		goto out;
	printf("  %-10s %u vertices, %zu correspondences, %s render (%s shading) in %.0f ms -> "
	       "%s\n",
	       rx_garment_type_name(type), m->n_vertices, r.n_corr, rx_render_name(rd),
	       info.shading == RX_RENDER_SHADE_IR ? "IR" : "Lambert", rx_now_ms() - t0, path);
	printf("  %-10s landmark error against the ground truth: mean %.1f px over %zu landmarks "
	       "(%s, the default); the paper's geodesic spline %.1f px over %zu\n",
	       "", lm.mean_px, lm.n, rx_map_method_name(RX_MAP_DEFAULT), paper.mean_px, paper.n);
	if ((st = other_garment(ctx, ms, &o, rd, &rp, type, seed + 100, sr)) != RX_OK ||
	    (st = rx_fs_join(ctx, path, sizeof(path), sub, "other-garment.png")) != RX_OK ||
	    (st = rx_png_write(ctx, path, &sr->retextured)) != RX_OK)
		goto out;
	printf("  %-10s retextured with another %s (seed %llu, no truth for it): %s\n", "",
	       rx_garment_type_name(type), (unsigned long long)(seed + 100), path);
out:
	rx_render_destroy(rd);
	rx_map_result_free(&r);
	rx_map_garment_destroy(mg);
	rx_map_scene_destroy(ms);
	return st;
}

int rx_cmd_demo(struct rx_ctx *ctx, int argc, char **argv)
{
	static const enum rx_garment_type types[2] = {RX_GARMENT_TSHIRT, RX_GARMENT_LONGSLEEVE};
	struct scene_run sr[2];
	struct rx_image sheet = {0};
	const struct rx_image *cells[10];
	const char *dir = "out/demo";
	enum rx_impl render_impl = RX_IMPL_VULKAN;
	struct rx_vk *vk;
	char path[4096];
	enum rx_status st = RX_OK;

	memset(sr, 0, sizeof(sr));
	for (int i = 1; i < argc; i++) {
		if ((!strcmp(argv[i], "-o") || !strcmp(argv[i], "--output")) && i + 1 < argc)
			dir = argv[++i];
		else if (!strcmp(argv[i], "--render") && i + 1 < argc) {
			const struct rx_impl_entry *e;
			if (rx_cli_impl("demo", argv[i], &rx_render_registry, argv[i + 1], &e))
				return 2;
			render_impl = (enum rx_impl)e->impl;
			i++;
		} else
			return rx_cli_usage_error("demo", "unexpected '%s'", argv[i]);
	}
	if (rx_cli_parse_only)
		return 0;
	if (render_impl == RX_IMPL_VULKAN && rx_vk_get(ctx, &vk) != RX_OK) {
		printf("retex demo: no Vulkan device (%s): rendering on the CPU\n",
		       rx_ctx_errmsg(ctx));
		rx_ctx_clear_error(ctx);
		render_impl = RX_IMPL_CPU;
	}
	printf("retex demo\n");
	for (int t = 0; t < 2 && st == RX_OK; t++) {
		st = one(ctx, types[t], (uint64_t)(t + 1), dir, render_impl, &sr[t]);
		cells[5 * t + 0] = &sr[t].syn.scene.color;
		cells[5 * t + 1] = &sr[t].syn.garment.image;
		cells[5 * t + 2] = &sr[t].corr;
		cells[5 * t + 3] = &sr[t].result;
		cells[5 * t + 4] = &sr[t].retextured;
	}
	if (st == RX_OK)
		st = rx_sheet_compose(ctx, cells, 2, 5, 424, &sheet);
	if (st == RX_OK)
		st = rx_fs_join(ctx, path, sizeof(path), dir, "sheet.png");
	if (st == RX_OK)
		st = rx_png_write(ctx, path, &sheet);
	if (st == RX_OK)
		printf("  sheet (original | flat garment | correspondences | retextured | another "
		       "garment): %s\n",
		       path);
	for (int t = 0; t < 2; t++) {
		rx_synth_free(&sr[t].syn);
		rx_synth_free(&sr[t].other);
		rx_image_free(&sr[t].retextured);
		rx_image_free(&sr[t].corr);
		rx_image_free(&sr[t].result);
	}
	rx_image_free(&sheet);
	return st == RX_OK ? 0 : rx_cli_fail(ctx, st);
}
