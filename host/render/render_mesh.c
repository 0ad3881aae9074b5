/* The renderer's input builder (render/render.h): a pixel-grid mesh of the
 * garment from the scene's depth and a mapping image. Small on purpose: the
 * mesh stage (issue 5) will supply the real mesh. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "mesh/smooth.h"
#include "render/render.h"

#define MESH_SIGMA_PX   1.5f
#define MESH_MAX_STEP_M 0.05f /* no triangle across a depth jump larger than this */

void rx_render_mesh_free(struct rx_render_mesh_buf *m)
{
	if (!m)
		return;
	free(m->xyz);
	free(m->uv);
	free(m->tri);
	memset(m, 0, sizeof(*m));
}

static int good_uv(const float *u, int gw, int gh)
{
	return isfinite(u[0]) && isfinite(u[1]) && u[2] == 1.0f && u[0] >= 0.0f && u[1] >= 0.0f &&
	       u[0] <= (float)(gw - 1) && u[1] <= (float)(gh - 1);
}

enum rx_status rx_render_mesh_from_uv(struct rx_ctx *ctx, const struct rx_scene *scene,
                                      const struct rx_image *uv, int gw, int gh,
                                      struct rx_render_mesh_buf *out)
{
	struct rx_smooth *sm = NULL;
	struct rx_image z = {0};
	uint32_t *index = NULL; /* vertex of each pixel, UINT32_MAX for none */
	size_t n, nv = 0, nt = 0;
	enum rx_status st;
	int w, h;

	if (!out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "render mesh: NULL output");
	memset(out, 0, sizeof(*out));
	if (!scene || !uv || !uv->data || !scene->mask.data || !scene->depth.data || gw < 1 ||
	    gh < 1)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "render mesh: needs a scene with depth and mask, and a mapping");
	w = scene->width;
	h = scene->height;
	if (uv->width != w || uv->height != h || uv->channels != 3 || uv->type != RX_PIX_F32)
		return rx_error(
		        ctx, RX_ERR_INVALID_ARG,
		        "render mesh: mapping is %dx%d with %d channels, need F32 x 3 %dx%d",
		        uv->width, uv->height, uv->channels, w, h);
	n = (size_t)w * (size_t)h;
	if ((st = rx_smooth_create(ctx, RX_IMPL_CPU, &sm)) != RX_OK)
		goto done;
	if ((st = rx_smooth_masked(sm, &scene->depth, &scene->mask, MESH_SIGMA_PX, &z)) != RX_OK)
		goto done;
	index = rx_alloc_array(n, sizeof(uint32_t));
	out->xyz = rx_alloc_array(n, 3 * sizeof(float));
	out->uv = rx_alloc_array(n, 2 * sizeof(float));
	out->tri = rx_alloc_array(n, 6 * sizeof(uint32_t));
	if (!index || !out->xyz || !out->uv || !out->tri) {
		st = rx_error(ctx, RX_ERR_NOMEM, "render mesh: out of memory");
		goto done;
	}
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++) {
			size_t i = (size_t)y * w + x;
			const float *u = rx_image_f32(uv, x, y);
			float d = ((float *)z.data)[i] * (float)scene->depth_unit_m;
			index[i] = UINT32_MAX;
			if (!(d > 0.0f) || !good_uv(u, gw, gh))
				continue;
			out->xyz[3 * nv + 0] = (float)(((double)x - scene->intrinsics.cx) /
			                               scene->intrinsics.fx * d);
			out->xyz[3 * nv + 1] = (float)(((double)y - scene->intrinsics.cy) /
			                               scene->intrinsics.fy * d);
			out->xyz[3 * nv + 2] = d;
			out->uv[2 * nv + 0] = u[0];
			out->uv[2 * nv + 1] = u[1];
			index[i] = (uint32_t)nv++;
		}
	for (int y = 0; y + 1 < h; y++)
		for (int x = 0; x + 1 < w; x++) {
			size_t i = (size_t)y * w + x;
			uint32_t a = index[i], b = index[i + 1], c = index[i + w],
			         d = index[i + w + 1];
			float zmin, zmax;
			if (a == UINT32_MAX || b == UINT32_MAX || c == UINT32_MAX ||
			    d == UINT32_MAX)
				continue;
			zmin = fminf(fminf(out->xyz[3 * a + 2], out->xyz[3 * b + 2]),
			             fminf(out->xyz[3 * c + 2], out->xyz[3 * d + 2]));
			zmax = fmaxf(fmaxf(out->xyz[3 * a + 2], out->xyz[3 * b + 2]),
			             fmaxf(out->xyz[3 * c + 2], out->xyz[3 * d + 2]));
			if (zmax - zmin > MESH_MAX_STEP_M)
				continue;
			uint32_t *t = out->tri + 3 * nt;
			t[0] = a, t[1] = b, t[2] = c;
			t[3] = b, t[4] = d, t[5] = c;
			nt += 2;
		}
	out->mesh.n_vertices = nv;
	out->mesh.xyz = out->xyz;
	out->mesh.uv = out->uv;
	out->mesh.n_triangles = nt;
	out->mesh.tri = out->tri;
done:
	if (st != RX_OK)
		rx_render_mesh_free(out);
	free(index);
	rx_image_free(&z);
	rx_smooth_destroy(sm);
	return st;
}
