/* The default method, "region" (docs/eval.md): a thin-plate spline on
 * straight 3D distances, as the paper's Euclidean variant, but through
 * partners that a registration of the masks' regions gives (non-rigid CPD
 * of the mask points, map_baseline.c) instead of the outer contours' TPS-L2
 * registration. A flat photo whose sleeves lie along the torso has no
 * armpit notch in its outline while the worn garment has one; the contour
 * registration then fans a third of the scene points onto a sleeve end. The
 * regions know which pixels are sleeve. Each contour source's partner is
 * where CPD puts it, left where it lands: a silhouette point's partner lies
 * inside the flat outline by the width the wrap hides (snapping it onto the
 * outline measured worse: 15.4 against 9.7 px with this kernel, 17.5 against
 * 12.2 with the geodesic one; long sleeves along the torso, seeds 1-10). The
 * geodesic kernel measured worse than the straight one with these partners
 * (docs/eval.md).
 *
 * "isometric", the default, refines the region spline's mapping with the
 * cloth's near-isometry (map_refine.c): an as-rigid-as-possible flattening of
 * the worn mesh held to the flat outline at the garment's own edges and
 * inside the flat mask elsewhere (docs/eval.md). */
#include <stdlib.h>
#include <string.h>

#include "pipeline/map_baseline.h"
#include "pipeline/map_impl.h"

enum rx_status rx_map_region_warped(struct rx_ctx *ctx, struct rx_map_scene *ms,
                                    const struct rx_map_garment *mg, enum rx_map_method method,
                                    const struct rx_map_opts *o, const struct rx_map_cpd *c,
                                    struct rx_map_result *out)
{
	struct rx_map_opts o2;
	double(*partners)[2] = NULL;
	enum rx_status st;
	double t0 = rx_now_ms();

	memset(out, 0, sizeof(*out));
	if (!(partners = rx_alloc_array(ms->n_src, sizeof(*partners))))
		return rx_error(ctx, RX_ERR_NOMEM, "map: out of memory");
	/* each source's partner: CPD's blend at its pixel, where it lands */
	for (size_t i = 0; i < ms->n_src; i++) {
		uint32_t p = ms->mesh.vertex_pixel[ms->src[i]];
		rx_map_cpd_at(c, p % (uint32_t)ms->mesh.width, p / (uint32_t)ms->mesh.width,
		              partners[i]);
	}
	/* isometric: the spline raw, refined, then projected as usual */
	o2 = *o;
	if (method == RX_MAP_ISOMETRIC)
		o2.project_inside = 0;
	if ((st = rx_map_spline(ctx, ms, mg, RX_MAP_EUCLIDEAN, &o2, (const double(*)[2])partners,
	                        out)) != RX_OK)
		goto out;
	out->register_ms = c->ms + (rx_now_ms() - t0 - out->tps_ms);
	if (method == RX_MAP_ISOMETRIC) {
		t0 = rx_now_ms();
		if ((st = rx_map_refine(ctx, ms, mg, out->uv)) != RX_OK)
			goto out;
		rx_map_project_inside(&mg->mask, mg->nearest, out->n_vertices, out->uv,
		                      o->project_inside, &out->n_outside);
		out->inside_raw = 1.0 - (double)out->n_outside /
		                                (double)(out->n_vertices ? out->n_vertices : 1);
		rx_image_free(&out->mapping);
		if ((st = rx_map_result_image(ctx, &ms->mesh, out)) != RX_OK)
			goto out;
		out->tps_ms += rx_now_ms() - t0;
	}
out:
	if (st != RX_OK)
		rx_map_result_free(out);
	free(partners);
	return st;
}

enum rx_status rx_map_region(struct rx_ctx *ctx, struct rx_map_scene *ms,
                             const struct rx_map_garment *mg, enum rx_map_method method,
                             const struct rx_map_opts *o, struct rx_map_result *out)
{
	struct rx_map_cpd c;
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	if ((st = rx_map_cpd_register(ctx, ms, mg, rx_map_cpd_iterations(method), &c)) != RX_OK)
		return st;
	st = rx_map_region_warped(ctx, ms, mg, method, o, &c, out);
	rx_map_cpd_free(&c);
	return st;
}
