/* Rendering a mapping: the scene's garment mesh with each vertex's photo
 * coordinate from the spline, into the scene as segmented. */
#include <stdlib.h>

#include "render/render_impl.h"
#include "pipeline/map.h"

enum rx_status rx_render_mapping(struct rx_render *r, const struct rx_scene *scene,
                                 const struct rx_map_scene *ms, const struct rx_map_result *res,
                                 const struct rx_render_params *params, struct rx_image *out,
                                 struct rx_render_info *info)
{
	const struct rx_mesh *m = rx_map_scene_mesh(ms);
	struct rx_render_mesh rm;
	struct rx_scene view;
	float *uv;
	enum rx_status st;

	if (res->n_vertices != m->n_vertices)
		return rx_error(r->ctx, RX_ERR_INVALID_ARG,
		                "render: the mapping is for another mesh (%zu vertices, not %u)",
		                res->n_vertices, m->n_vertices);
	uv = rx_alloc_array((size_t)m->n_vertices * 2, sizeof(float));
	if (!uv)
		return rx_error(r->ctx, RX_ERR_NOMEM, "render: out of memory");
	for (size_t i = 0; i < (size_t)m->n_vertices * 2; i++)
		uv[i] = (float)res->uv[i];
	rm = (struct rx_render_mesh){m->n_vertices, m->xyz, uv, m->n_triangles, m->tri};
	/* The garment as segmented, not as a bundle's mask may draw it. */
	view = *scene;
	view.mask = *rx_map_scene_mask(ms);
	st = rx_render_frame(r, &view, &rm, params, out, NULL, info);
	free(uv);
	return st;
}
