/* retex run: the whole pipeline on a scene and one or more garments. The
 * scene's work (segmentation, mesh, geodesic fields) is done once and serves
 * every garment: the catalogue case of a try-on service. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cli/cli.h"
#include "core/registry.h"
#include "cli/run_inputs.h"
#include "core/cl.h"
#include "core/fs.h"
#include "core/limits.h"
#include "core/vk.h"
#include "eval/eval.h"
#include "io/imageio.h"
#include "io/oni.h"
#include "render/render.h"
#include "render/sheet.h"
#include "pipeline/pipeline.h"
#include "pipeline/report.h"
#include "pipeline/tryon.h"
#include "pipeline/map.h"

void rx_usage_run(void)
{
	struct rx_map_opts d; /* the defaults the help states are the ones used */

	rx_map_defaults(&d);
	printf("usage: retex run --scene DIR --garment G [--garment G ...] -o OUT [options]\n"
	       "       retex run --color F --depth F [--ir F] [--mask F] [--intrinsics "
	       "fx,fy,cx,cy]\n"
	       "                 [--depth-unit M] [--joints FILE] --garment G ... -o OUT "
	       "[options]\n"
	       "       retex run --oni FILE [--frames A-B] --garment G ... -o OUT [options]\n"
	       "\n"
	       "A garment G is a bundle folder or a photo (PNG or JPEG) with --type\n"
	       "tshirt|longsleeve|pants (the last --type before it, or after the last photo).\n"
	       "A scene from images: colour (8-bit), depth (16-bit PNG, --depth-unit metres a\n"
	       "step, 0.001 by default), IR (16-bit) and mask (8-bit) of the same size;\n"
	       "--intrinsics may be left out only for Kinect v2's 512x424; --joints FILE holds\n"
	       "scene.json's \"joints\" object (docs/formats.md).\n"
	       "\n"
	       "Segments the scene and each garment, registers the contours, builds the depth\n"
	       "mesh and its geodesic fields (once for all garments), solves the thin-plate\n"
	       "spline, shades from IR and composites. Writes OUT/retextured.png,\n"
	       "OUT/mapping.pfm and OUT/report.json (per-stage times, sizes, devices,\n"
	       "parameters, warnings); with several garments OUT/report.json and one folder\n"
	       "OUT/N-NAME per garment (N from 1, NAME the garment folder's name). Nothing is\n"
	       "written unless every garment succeeds. With --oni each frame of the recording\n"
	       "(A to B, 0-based; all by default) is a scene of its own: OUT/frame-NNNNN/ holds\n"
	       "what OUT holds for one scene, and OUT/report.json lists the frames.\n"
	       "\n"
	       "options:\n"
	       "  --method isometric|default   the default (%s): the straight-distance spline\n"
	       "                               through the partners CPD of the masks' regions\n"
	       "                               gives, refined by the cloth's near-isometry\n"
	       "                               (docs/eval.md; most accurate measured here)\n"
	       "  --method region              the same without the refinement\n"
	       "  --method geodesic|euclidean  the paper's spline (GM-TPS) or its straight twin\n"
	       "  --method cpd|nricp           a baseline instead of the spline: non-rigid CPD of\n"
	       "                               the masks' points or non-rigid ICP of a template\n"
	       "                               mesh (docs/baselines.md; no correspondences)\n"
	       "  --device cpu|opencl          geodesic fields and spline (cpu)\n"
	       "  --render auto|vulkan|cpu     renderer (auto: Vulkan on a GPU, the CPU raster\n"
	       "                               when the only Vulkan device is a CPU one or there\n"
	       "                               is none; vulkan: cpu with a warning if none)\n"
	       "  --lambda X                   spline regulariser, relative (%g; docs/tps.md)\n"
	       "  --segment                    run GrabCut even where a bundle has a mask.png\n"
	       "  --debug                      also write masks, correspondences.png, preview.png\n"
	       "                               and geodesic.png (distance from a contour point)\n",
	       rx_map_method_name(RX_MAP_DEFAULT), d.lambda_rel);
}

struct run_opts {
	const char *scene_dir, *out_dir, *oni;
	long first, last;     /* --frames A-B of --oni; last -1: to the end */
	struct run_inputs in; /* --garment, --type and the scene's image options */
	int debug;
	enum rx_map_method method;
	enum rx_impl render;
	int render_auto; /* --render auto (the default): the pipeline's rule */
	struct rx_map_opts map;
};

static int parse(int argc, char **argv, struct run_opts *o)
{
	int taken;

	memset(o, 0, sizeof(*o));
	o->render = RX_IMPL_VULKAN;
	o->render_auto = 1;
	o->method = RX_MAP_DEFAULT;
	o->last = -1;
	rx_map_defaults(&o->map);
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (!strcmp(a, "--segment")) {
			o->map.use_given_mask = 0;
			continue;
		}
		if (!strcmp(a, "--debug")) {
			o->debug = 1;
			continue;
		}
		if (!v)
			return rx_cli_usage_error("run", "%s needs a value", a);
		i++;
		if ((taken = rx_run_input_option(&o->in, a, v)) != 0) {
			if (taken < 0)
				return 2;
		} else if (!strcmp(a, "--scene"))
			o->scene_dir = v;
		else if (!strcmp(a, "--oni"))
			o->oni = v;
		else if (!strcmp(a, "--frames")) {
			char *end;
			o->first = strtol(v, &end, 10);
			o->last = *end == '-' ? strtol(end + 1, &end, 10) : o->first;
			if (*end || o->first < 0 || o->last < o->first)
				return rx_cli_usage_error("run",
				                          "--frames takes A-B (0-based, A <= B)");
		} else if (!strcmp(a, "-o") || !strcmp(a, "--output"))
			o->out_dir = v;
		else if (!strcmp(a, "--method") && !rx_map_method_parse(v, &o->method))
			;
		else if (!strcmp(a, "--device")) {
			/* The compute path: geodesic fields and spline alike. */
			const struct rx_impl_entry *e;
			if (rx_cli_impl("run", a, &rx_tps_registry, v, &e))
				return 2;
			o->map.impl = (enum rx_impl)e->impl;
		} else if (!strcmp(a, "--render") && !strcmp(v, "auto"))
			o->render = RX_IMPL_VULKAN, o->render_auto = 1;
		else if (!strcmp(a, "--render")) {
			const struct rx_impl_entry *e;
			if (rx_cli_impl("run", a, &rx_render_registry, v, &e))
				return 2;
			o->render = (enum rx_impl)e->impl, o->render_auto = 0;
		} else if (!strcmp(a, "--lambda") && !rx_cli_parse_double(v, &o->map.lambda_rel))
			;
		else
			return rx_cli_usage_error("run", "bad option or value: %s %s", a, v);
	}
	if (!!o->scene_dir + !!o->oni + rx_run_scene_from_images(&o->in) != 1 ||
	    !o->in.n_garments || !o->out_dir)
		return rx_cli_usage_error("run",
		                          "one of --scene, --oni or --color with --depth, at least "
		                          "one --garment and -o are required");
	return 0;
}

/* Where garment k's files go inside the staging folder. */
static enum rx_status garment_dir(struct rx_ctx *ctx, const struct run_opts *o, int k,
                                  const char *stage, char *out, size_t n)
{
	char name[512];
	const char *base = strrchr(o->in.garments[k], '/');
	size_t len;

	if (o->in.n_garments == 1) {
		snprintf(out, n, "%s", stage);
		return RX_OK;
	}
	base = base && base[1] ? base + 1 : o->in.garments[k];
	len = strcspn(base, "/");
	snprintf(name, sizeof(name), "%d-%.*s", k + 1, (int)(len < 200 ? len : 200), base);
	if (rx_fs_join(ctx, out, n, stage, name) != RX_OK)
		return rx_ctx_errstatus(ctx);
	return rx_fs_mkdir_p(ctx, out);
}

static enum rx_status write_png(struct rx_ctx *ctx, const char *dir, const char *name,
                                const struct rx_image *img)
{
	char path[4096];
	enum rx_status st = rx_fs_join(ctx, path, sizeof(path), dir, name);
	return st == RX_OK ? rx_png_write(ctx, path, img) : st;
}

/* A heat map of the geodesic distance from the first contour point over the
 * garment (the scene elsewhere, darkened), iso-lines every 5 cm. */
static enum rx_status heat_map(struct rx_ctx *ctx, const char *dir, const struct rx_scene *s,
                               struct rx_map_scene *ms)
{
	const struct rx_mesh *m = rx_map_scene_mesh(ms);
	struct rx_image img = {0};
	float *d = rx_alloc_array(m->n_vertices, sizeof(float)), dmax = 0;
	enum rx_status st;

	if (!d)
		return rx_error(ctx, RX_ERR_NOMEM, "run: out of memory");
	if ((st = rx_map_scene_field(ms, 0, d)) != RX_OK ||
	    (st = rx_image_alloc(ctx, &img, s->width, s->height, 3, RX_PIX_U8)) != RX_OK)
		goto out;
	for (uint32_t v = 0; v < m->n_vertices; v++)
		if (isfinite(d[v]) && d[v] > dmax)
			dmax = d[v];
	for (size_t i = 0; i < rx_image_bytes(&img); i++)
		((uint8_t *)img.data)[i] = ((const uint8_t *)s->color.data)[i] / 3;
	for (uint32_t v = 0; v < m->n_vertices; v++) {
		uint8_t *o = (uint8_t *)img.data + 3 * (size_t)m->vertex_pixel[v];
		double t = isfinite(d[v]) && dmax > 0 ? d[v] / dmax : 1;
		int iso = isfinite(d[v]) && fmod(d[v], 0.05) < 0.004;
		o[0] = iso ? 255 : (uint8_t)lround(255 * t);
		o[1] = iso ? 255 : (uint8_t)lround(255 * (1 - fabs(2 * t - 1)));
		o[2] = iso ? 255 : (uint8_t)lround(255 * (1 - t));
	}
	st = write_png(ctx, dir, "geodesic.png", &img);
out:
	rx_image_free(&img);
	free(d);
	return st;
}

/* The debug pictures of one garment. */
static enum rx_status debug_pictures(struct rx_ctx *ctx, const char *dir, const struct rx_scene *s,
                                     const struct rx_garment *g, struct rx_map_scene *ms,
                                     const struct rx_map_garment *mg, const struct rx_map_result *r)
{
	struct rx_image corr = {0}, prev = {0};
	const double(*sc)[2], (*gc)[2];
	size_t ns, ng;
	enum rx_status st;

	sc = rx_map_scene_contour(ms, &ns);
	gc = rx_map_garment_contour(mg, &ng);
	if ((st = write_png(ctx, dir, "scene_mask.png", rx_map_scene_mask(ms))) == RX_OK &&
	    (st = heat_map(ctx, dir, s, ms)) == RX_OK &&
	    (st = write_png(ctx, dir, "garment_mask.png", rx_map_garment_mask(mg))) == RX_OK &&
	    (st = rx_sheet_correspondences(ctx, sc, ns, gc, ng, (const double(*)[2])r->scene_pts,
	                                   (const double(*)[2])r->garment_pts, r->n_corr, 640,
	                                   &corr)) == RX_OK &&
	    (st = write_png(ctx, dir, "correspondences.png", &corr)) == RX_OK &&
	    (st = rx_map_preview(ctx, s, &g->image, &r->mapping, &prev)) == RX_OK)
		st = write_png(ctx, dir, "preview.png", &prev);
	rx_image_free(&corr);
	rx_image_free(&prev);
	return st;
}

static void add_times(cJSON *o, const char *const *names, const double *ms, int n)
{
	cJSON *t = cJSON_AddObjectToObject(o, "stages_ms");
	for (int i = 0; i < n; i++)
		cJSON_AddNumberToObject(t, names[i], ms[i]);
}

/* Garment k's files under dir and its entry gj in the report, from its
 * try-on t. */
static enum rx_status garment_outputs(struct rx_ctx *ctx, const struct run_opts *o, int k,
                                      const char *dir, const struct rx_scene *s,
                                      const struct rx_garment *g, struct rx_map_scene *ms,
                                      struct rx_tryon *t, cJSON *gj, cJSON *warn)
{
	char gdir[4096], path[4096];
	double inside;
	enum rx_render_shading shading;
	enum rx_status st;

	if ((st = garment_dir(ctx, o, k, dir, gdir, sizeof(gdir))) != RX_OK ||
	    (st = write_png(ctx, gdir, "retextured.png", &t->image)) != RX_OK ||
	    (st = rx_fs_join(ctx, path, sizeof(path), gdir, "mapping.pfm")) != RX_OK ||
	    (st = rx_pfm_write(ctx, path, &t->map.mapping)) != RX_OK)
		return st;
	if (o->debug && (st = debug_pictures(ctx, gdir, s, g, ms, t->mg, &t->map)) != RX_OK)
		return st;
	cJSON_AddStringToObject(gj, "garment", o->in.garments[k]);
	inside = rx_report_garment(gj, warn, t);
	shading = t->info.shading;
	if (!o->oni)
		printf("retex run: %s: %s, %zu correspondences, %s shading, %.1f%% inside\n",
		       o->in.garments[k], rx_map_method_name(o->method), t->map.n_corr,
		       shading == RX_RENDER_SHADE_IR ? "IR" : "Lambert", 100 * inside);
	return RX_OK;
}

/* The scene's entries in the report. */
static void scene_report(cJSON *rep, const struct rx_scene *s, const struct rx_map_scene *ms,
                         int side_by_side)
{
	static const char *const scene_stages[] = {"segment", "mesh", "geodesic"};

	cJSON_AddNumberToObject(rep, "width", s->width);
	cJSON_AddNumberToObject(rep, "height", s->height);
	add_times(rep, scene_stages, rx_map_scene_times(ms), 3);
	cJSON_AddNumberToObject(rep, "mesh_vertices", rx_map_scene_mesh(ms)->n_vertices);
	cJSON_AddNumberToObject(rep, "mesh_triangles", rx_map_scene_mesh(ms)->n_triangles);
	cJSON_AddNumberToObject(rep, "garments_side_by_side", side_by_side);
}

/* What the pipeline's callbacks of one scene need. */
struct run_scene_io {
	const struct run_opts *o;
	struct rx_pipeline *p;
	const struct rx_scene *s;
	const char *dir;
	cJSON *rep, *warn, *garments;
};

static enum rx_status load_garment(void *arg, struct rx_ctx *ctx, size_t k, struct rx_garment *g)
{
	const struct run_scene_io *r = arg;
	return rx_run_read_garment(ctx, &r->o->in, k, g);
}

/* Garment k's files and report entry; the scene's entries come first. */
static enum rx_status sink_garment(void *arg, struct rx_ctx *ctx, size_t k,
                                   const struct rx_garment *g, struct rx_map_scene *ms,
                                   struct rx_tryon *t)
{
	struct run_scene_io *r = arg;
	cJSON *gj;

	if (k == 0) {
		scene_report(r->rep, r->s, ms, rx_pipeline_side_by_side(r->p));
		r->garments = cJSON_AddArrayToObject(r->rep, "garments");
	}
	gj = cJSON_CreateObject();
	cJSON_AddItemToArray(r->garments, gj);
	return garment_outputs(ctx, r->o, (int)k, r->dir, r->s, g, ms, t, gj, r->warn);
}

/* One scene with every garment: files under dir (made), entries in rep, in
 * the order given; the pipeline picks how they run (pipeline/pipeline.h). */
static enum rx_status run_scene(struct rx_ctx *ctx, const struct run_opts *o,
                                const struct rx_scene *s, struct rx_pipeline *p, const char *dir,
                                cJSON *rep, cJSON *warn)
{
	struct run_scene_io r = {o, p, s, dir, rep, warn, NULL};
	struct rx_pipeline_io io = {load_garment, NULL, sink_garment, &r};
	size_t failed = 0;
	enum rx_status st;

	if ((st = rx_fs_mkdir_p(ctx, dir)) != RX_OK)
		return st;
	st = rx_pipeline_run(p, s, (size_t)o->in.n_garments, &io, &failed);
	/* The input the problem is about: the garment's, or the scene's
	 * folder (an --oni frame is named by run_oni). */
	if (st != RX_OK && failed != SIZE_MAX)
		rx_ctx_prefix_error(ctx, "%s: ", o->in.garments[failed]);
	else if (st != RX_OK && o->scene_dir)
		rx_ctx_prefix_error(ctx, "%s: ", o->scene_dir);
	return st;
}

/* --oni: every frame asked for, each a scene of its own. */
static enum rx_status run_oni(struct rx_ctx *ctx, const struct run_opts *o, struct rx_pipeline *p,
                              const char *stage, cJSON *report, cJSON *warn)
{
	struct rx_oni *oni = NULL;
	cJSON *frames;
	long n, last;
	int tty = isatty(fileno(stderr));
	enum rx_status st;

	if ((st = rx_oni_open(ctx, o->oni, &oni)) != RX_OK)
		return st;
	n = rx_oni_frame_count(oni);
	last = o->last < 0 ? n - 1 : o->last;
	if (o->first >= n || last >= n) {
		st = rx_error(ctx, RX_ERR_INVALID_ARG, "%s: frames %ld-%ld asked for, it has %ld",
		              o->oni, o->first, last, n);
		goto out;
	}
	cJSON_AddStringToObject(report, "oni", o->oni);
	frames = cJSON_AddArrayToObject(report, "frames");
	for (long f = o->first; f <= last && st == RX_OK; f++) {
		struct rx_scene s = {0};
		char dir[4096], name[32];
		cJSON *fr = cJSON_CreateObject();
		cJSON_AddItemToArray(frames, fr);
		cJSON_AddNumberToObject(fr, "frame", (double)f);
		snprintf(name, sizeof(name), "frame-%05ld", f);
		if ((st = rx_oni_scene(ctx, oni, f, NULL, &s)) == RX_OK &&
		    (st = rx_fs_join(ctx, dir, sizeof(dir), stage, name)) == RX_OK)
			st = run_scene(ctx, o, &s, p, dir, fr, warn);
		if (st != RX_OK)
			rx_ctx_prefix_error(ctx, "%s: frame %ld: ", o->oni, f);
		rx_scene_free(&s);
		if (tty)
			fprintf(stderr, "\rretex run: frame %ld of %ld-%ld", f, o->first, last);
	}
	if (tty)
		fputc('\n', stderr);
	if (st == RX_OK)
		printf("retex run: %ld frames of %s\n", last - o->first + 1, o->oni);
out:
	rx_oni_close(oni);
	return st;
}

int rx_cmd_run(struct rx_ctx *ctx, int argc, char **argv)
{
	struct run_opts o;
	struct rx_scene s = {0};
	struct rx_pipeline *pl = NULL;
	struct rx_pipeline_opts po;
	struct rx_fs_stage stage = {{0}, {0}};
	cJSON *report = NULL, *warn, *p, *d;
	char *text = NULL, path[4096];
	enum rx_status st;
	struct rx_vk *vk = NULL;
	struct rx_cl *cl;
	double t_all = rx_now_ms();
	unsigned long json_fails;
	int rc;

	if ((rc = parse(argc, argv, &o)) != 0)
		return rc;
	if (rx_cli_parse_only)
		return 0;
	/* The report's nodes are added unchecked; a failed allocation is seen
	 * at the end by the count moving. */
	json_fails = rx_json_alloc_failures();
	report = cJSON_CreateObject();
	if (!report)
		return rx_cli_fail(ctx, rx_error(ctx, RX_ERR_NOMEM, "run: out of memory"));
	warn = cJSON_AddArrayToObject(report, "warnings");
	rx_pipeline_defaults(&po);
	po.render = o.render;
	po.render_auto = o.render_auto;
	po.method = o.method;
	po.map = o.map;
	if ((st = rx_pipeline_create(ctx, &po, &pl)) != RX_OK)
		goto out;
	if (*rx_pipeline_warning(pl))
		cJSON_AddItemToArray(warn, cJSON_CreateString(rx_pipeline_warning(pl)));
	o.render = rx_pipeline_options(pl)->render;
	if ((o.scene_dir && (st = rx_scene_read(ctx, o.scene_dir, &s)) != RX_OK) ||
	    (rx_run_scene_from_images(&o.in) &&
	     (st = rx_run_read_scene(ctx, &o.in, &s)) != RX_OK) ||
	    (st = rx_fs_stage_begin(ctx, o.out_dir, &stage)) != RX_OK)
		goto out;
	d = cJSON_AddObjectToObject(report, "devices");
	cJSON_AddStringToObject(d, "render", rx_render_name(rx_pipeline_renderer(pl)));
	cJSON_AddStringToObject(d, "render_rule", rx_pipeline_render_rule(pl));
	/* --device opencl has no CPU fallback: a device that does not open is
	 * the error (a later stage would only retry it). */
	if (o.map.impl == RX_IMPL_OPENCL) {
		if ((st = rx_cl_get(ctx, &cl)) != RX_OK)
			goto out;
		cJSON_AddStringToObject(d, "opencl", rx_cl_info(cl)->name);
	} else {
		cJSON_AddStringToObject(d, "compute", "cpu");
	}
	if (o.render == RX_IMPL_VULKAN && rx_vk_get(ctx, &vk) == RX_OK)
		cJSON_AddStringToObject(d, "vulkan", rx_vk_info(vk)->name);
	rx_cli_report_cpu(ctx, d);
	p = cJSON_AddObjectToObject(report, "params");
	cJSON_AddStringToObject(p, "method", rx_map_method_name(o.method));
	/* Which method "default" was, so a report stays readable when it changes. */
	cJSON_AddBoolToObject(p, "method_is_default", o.method == RX_MAP_DEFAULT);
	cJSON_AddNumberToObject(p, "lambda_rel", o.map.lambda_rel);
	cJSON_AddNumberToObject(p, "reg_points", o.map.reg_points);
	cJSON_AddNumberToObject(p, "inner_points", o.map.inner_points);
	cJSON_AddBoolToObject(p, "use_given_mask", o.map.use_given_mask);
	if (o.oni) {
		st = run_oni(ctx, &o, pl, stage.tmp, report, warn);
	} else {
		cJSON_AddStringToObject(report, "scene",
		                        o.scene_dir ? o.scene_dir : o.in.scene.color.path);
		st = run_scene(ctx, &o, &s, pl, stage.tmp, report, warn);
	}
	if (st != RX_OK)
		goto out;
	cJSON_AddNumberToObject(report, "total_ms", rx_now_ms() - t_all);
	text = rx_json_alloc_failures() == json_fails ? cJSON_Print(report) : NULL;
	if (!text) {
		st = rx_error(ctx, RX_ERR_NOMEM, "run: out of memory building report.json");
		goto out;
	}
	if ((st = rx_fs_join(ctx, path, sizeof(path), stage.tmp, "report.json")) != RX_OK ||
	    (st = rx_fs_write(ctx, path, text, strlen(text))) != RX_OK ||
	    (st = rx_fs_stage_commit(ctx, &stage)) != RX_OK)
		goto out;
	printf("retex run: -> %s (report.json)\n", o.out_dir);
out:
	rx_fs_stage_abort(&stage);
	free(text);
	cJSON_Delete(report);
	rx_pipeline_destroy(pl);
	rx_scene_free(&s);
	return st == RX_OK ? 0 : rx_cli_fail(ctx, st);
}
