/* retex register: match two contours (GMM L2 registration with a TPS warp)
 * and write the partners of the resampled scene contour on the garment's. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "core/registry.h"
#include "render/sheet.h"
#include "core/fs.h"
#include "io/imageio.h"
#include "register/register.h"
#include "segment/contour.h"
#include "segment/segment.h"

#define PIC 640 /* the picture's side */

void rx_usage_register(void)
{
	printf("usage: retex register --scene DIR --garment DIR -o OUT [options]\n"
	       "       retex register --scene-contour FILE --garment-contour FILE -o OUT "
	       "[options]\n"
	       "\n"
	       "Registers the worn garment's outer contour (C_R) onto the flat garment's (C_F)\n"
	       "and writes DIR/correspondences.json ({\"scene\": [[x, y], ...], \"garment\": "
	       "[...]},\n"
	       "pixel coordinates: the resampled scene contour and each point's partner) and\n"
	       "DIR/correspondences.png (both contours normalised to one frame, red C_R, blue "
	       "C_F,\n"
	       "a line per pair). Contour files are contour.json as `retex segment` writes them:\n"
	       "{\"points\": [[x, y], ...]}, a closed polygon in order. With --scene and\n"
	       "--garment (bundles) the contours come from segmenting them (a bundle's\n"
	       "mask.png is used where there is one, unless --segment).\n"
	       "\n"
	       "options:\n"
	       "  --points K           scene contour points to match (120)\n"
	       "  --reg-points N       points of each contour in the registration (400)\n"
	       "  --impl cpu|opencl    where the Gaussian sums run (cpu)\n"
	       "  --isotropic          normalise with one scale per contour, not x and y apart\n"
	       "  --stop-delta D       end a level once its cost falls by less than D over 5\n"
	       "                       iterations; 0: only the evaluation caps (1e-3)\n"
	       "  --segment            run GrabCut even where a bundle has a mask.png\n");
}

static enum rx_status picture(struct rx_ctx *ctx, const char *path, const double (*scene)[2],
                              size_t ns, const double (*garment)[2], size_t ng,
                              const double (*sp)[2], const double (*gp)[2], size_t k)
{
	struct rx_image img = {0};
	enum rx_status st =
	        rx_sheet_correspondences(ctx, scene, ns, garment, ng, sp, gp, k, PIC, &img);

	if (st == RX_OK)
		st = rx_png_write(ctx, path, &img);
	rx_image_free(&img);
	return st;
}

/* The outer contour of a scene or garment bundle's garment, as a malloc'ed
 * array (caller frees). */
static enum rx_status bundle_contour(struct rx_ctx *ctx, const char *dir, int is_scene,
                                     int use_given, double (**pts)[2], size_t *n)
{
	struct rx_scene s = {0};
	struct rx_garment g = {0};
	struct rx_segment_opts o;
	struct rx_image mask = {0};
	struct rx_segment_contour c = {0};
	enum rx_status st;

	rx_segment_defaults(&o);
	o.use_given_mask = use_given;
	if (is_scene)
		st = rx_scene_read(ctx, dir, &s);
	else
		st = rx_garment_read(ctx, dir, &g);
	if (st == RX_OK)
		st = is_scene ? rx_segment_scene(ctx, &s, &o, &mask, NULL)
		              : rx_segment_garment(ctx, &g, &o, &mask, NULL);
	if (st == RX_OK)
		st = rx_segment_contour(ctx, &mask, &c);
	if (st == RX_OK) {
		/* The contour's array is handed over as is. */
		*pts = c.pts;
		*n = c.n;
		c.pts = NULL;
	}
	rx_segment_contour_free(&c);
	rx_image_free(&mask);
	rx_scene_free(&s);
	rx_garment_free(&g);
	return st;
}

int rx_cmd_register(struct rx_ctx *ctx, int argc, char **argv)
{
	const char *scene_dir = NULL, *garment_dir = NULL;
	int use_given = 1;
	const char *scene_path = NULL, *garment_path = NULL, *dir = NULL;
	double(*scene)[2] = NULL, (*garment)[2] = NULL, (*sr)[2] = NULL, (*gr)[2] = NULL;
	double(*pts)[2] = NULL, (*partners)[2] = NULL;
	size_t ns = 0, ng = 0;
	long k = 120, nreg = 400;
	struct rx_register_opts o;
	struct rx_register *r = NULL;
	struct rx_register_stats stats;
	enum rx_impl impl = RX_IMPL_CPU;
	char path[4096];
	enum rx_status st;
	int rc = 0, evals = 0;

	rx_register_defaults(&o);
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		int used = 1;
		if (!strcmp(a, "--scene") && v) {
			scene_dir = scene_path = v;
		} else if (!strcmp(a, "--garment") && v) {
			garment_dir = garment_path = v;
		} else if (!strcmp(a, "--segment")) {
			use_given = 0;
			used = 0;
		} else if (!strcmp(a, "--scene-contour") && v) {
			scene_path = v;
		} else if (!strcmp(a, "--garment-contour") && v) {
			garment_path = v;
		} else if ((!strcmp(a, "-o") || !strcmp(a, "--output")) && v && *v) {
			dir = v;
		} else if (!strcmp(a, "--points")) {
			if (rx_cli_parse_long(v, 3, 10000, &k))
				return rx_cli_usage_error("register", "--points takes 3..10000");
		} else if (!strcmp(a, "--reg-points")) {
			if (rx_cli_parse_long(v, RX_REGISTER_MIN_POINTS, 2000, &nreg))
				return rx_cli_usage_error("register", "--reg-points takes %d..2000",
				                          RX_REGISTER_MIN_POINTS);
		} else if (!strcmp(a, "--impl")) {
			const struct rx_impl_entry *e;
			if (rx_cli_impl("register", a, &rx_register_registry, v, &e))
				return 2;
			impl = (enum rx_impl)e->impl;
		} else if (!strcmp(a, "--stop-delta")) {
			if (rx_cli_parse_double(v, &o.stop_delta) || !(o.stop_delta >= 0) ||
			    !(o.stop_delta < 1))
				return rx_cli_usage_error("register", "--stop-delta takes [0, 1)");
		} else if (!strcmp(a, "--isotropic")) {
			o.norm = RX_REGISTER_NORM_ISOTROPIC;
			used = 0;
		} else {
			return rx_cli_usage_error("register", "unknown or incomplete option '%s'",
			                          a);
		}
		i += used;
	}
	if (!scene_path || !garment_path || !dir)
		return rx_cli_usage_error("register",
		                          "a scene (--scene or --scene-contour), a garment "
		                          "(--garment or --garment-contour) and -o are "
		                          "required");
	if (rx_cli_parse_only)
		return 0;
	sr = rx_alloc_array((size_t)nreg, sizeof(*sr));
	gr = rx_alloc_array((size_t)nreg, sizeof(*gr));
	pts = rx_alloc_array((size_t)k, sizeof(*pts));
	partners = rx_alloc_array((size_t)k, sizeof(*partners));
	if (!sr || !gr || !pts || !partners) {
		st = rx_error(ctx, RX_ERR_NOMEM, "register: out of memory");
		goto fail;
	}
	st = scene_dir ? bundle_contour(ctx, scene_dir, 1, use_given, &scene, &ns)
	               : rx_register_load_contour(ctx, scene_path, &scene, &ns);
	if (st == RX_OK)
		st = garment_dir ? bundle_contour(ctx, garment_dir, 0, use_given, &garment, &ng)
		                 : rx_register_load_contour(ctx, garment_path, &garment, &ng);
	if (st != RX_OK)
		goto fail;
	/* The paper registers 400-point contours and matches 120 scene points. */
	if ((st = rx_segment_resample_points(ctx, (const double(*)[2])scene, ns, (size_t)nreg,
	                                     sr)) ||
	    (st = rx_segment_resample_points(ctx, (const double(*)[2])scene, ns, (size_t)k, pts))) {
		rx_ctx_prefix_error(ctx, "%s: ", scene_path);
		goto fail;
	}
	if ((st = rx_segment_resample_points(ctx, (const double(*)[2])garment, ng, (size_t)nreg,
	                                     gr))) {
		rx_ctx_prefix_error(ctx, "%s: ", garment_path);
		goto fail;
	}
	if ((st = rx_register_create(ctx, impl, &r)) != RX_OK ||
	    (st = rx_register_run(r, (const double(*)[2])sr, (size_t)nreg, (const double(*)[2])gr,
	                          (size_t)nreg, &o, &stats)) != RX_OK ||
	    (st = rx_register_correspond(r, (const double(*)[2])pts, (size_t)k,
	                                 (const double(*)[2])garment, ng, partners, NULL)) != RX_OK)
		goto fail;
	if ((st = rx_fs_mkdir_p(ctx, dir)) != RX_OK ||
	    (st = rx_fs_join(ctx, path, sizeof(path), dir, "correspondences.json")) != RX_OK ||
	    (st = rx_register_save_correspondences(ctx, path, (const double(*)[2])pts,
	                                           (const double(*)[2])partners, (size_t)k)) ||
	    (st = rx_fs_join(ctx, path, sizeof(path), dir, "correspondences.png")) != RX_OK ||
	    (st = picture(ctx, path, (const double(*)[2])scene, ns, (const double(*)[2])garment, ng,
	                  (const double(*)[2])pts, (const double(*)[2])partners, (size_t)k)))
		goto fail;
	for (int l = 0; l < stats.n_levels; l++)
		evals += stats.evals[l];
	fprintf(stderr, "register (%s): %d levels, %d evaluations, cost %.6g; %ld pairs in %s\n",
	        rx_register_name(r), stats.n_levels, evals, stats.final_cost, k, dir);
	goto done;
fail:
	rc = rx_cli_fail(ctx, st);
done:
	rx_register_destroy(r);
	free(scene);
	free(garment);
	free(sr);
	free(gr);
	free(pts);
	free(partners);
	return rc;
}
