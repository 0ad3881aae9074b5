/* retex bench render: case frame512, one 512x424 frame of a synthetic
 * t-shirt (about 14.4 K vertices) shaded from IR, rasterised, textured and
 * composited, per implementation. setup_ms is the one-time part a rendering
 * server pays once: the renderer (pipelines; for Vulkan the device too, when
 * this is the first Vulkan user of the context) and the garment texture. */
#include <stdio.h>
#include <string.h>

#include "bench/bench.h"
#include "render/render.h"
#include "synth/synth.h"

struct render_case {
	struct rx_render *r;
	const struct rx_scene *scene;
	const struct rx_render_mesh *mesh;
	struct rx_render_info info;
};

static enum rx_status run_frame(void *arg)
{
	struct render_case *c = arg;
	struct rx_image out;
	enum rx_status st;

	st = rx_render_frame(c->r, c->scene, c->mesh, NULL, &out, NULL, &c->info);
	rx_image_free(&out);
	return st;
}

enum rx_status rx_bench_render(struct rx_bench *b)
{
	static const enum rx_impl impls[] = {RX_IMPL_VULKAN, RX_IMPL_CPU};
	struct rx_ctx *ctx = rx_bench_ctx(b);
	struct rx_synth_params p;
	struct rx_synth_out so;
	struct rx_render_mesh_buf mb;
	enum rx_status st;

	memset(&so, 0, sizeof(so));
	memset(&mb, 0, sizeof(mb));
	rx_synth_defaults(&p, RX_GARMENT_TSHIRT, 1);
	if ((st = rx_synth_generate(ctx, &p, &so)) != RX_OK)
		goto done;
	st = rx_render_mesh_from_uv(ctx, &so.scene, &so.truth.uv, so.garment.image.width,
	                            so.garment.image.height, &mb);
	for (size_t i = 0; i < sizeof(impls) / sizeof(impls[0]) && st == RX_OK; i++) {
		struct render_case c = {NULL, &so.scene, &mb.mesh, {0}};
		struct rx_bench_result res;
		double t0 = rx_now_ms(), setup;
		memset(&res, 0, sizeof(res));
		st = rx_render_create(ctx, impls[i], &c.r);
		if (st == RX_ERR_NO_DEVICE) {
			fprintf(stderr, "retex bench render: %s skipped: %s\n",
			        rx_impl_name(impls[i]), rx_ctx_errmsg(ctx));
			rx_ctx_clear_error(ctx);
			st = RX_OK;
			continue;
		}
		if (st == RX_OK)
			st = rx_render_set_garment(c.r, &so.garment.image);
		setup = rx_now_ms() - t0;
		snprintf(res.case_name, sizeof(res.case_name), "frame512");
		snprintf(res.impl, sizeof(res.impl), "%s", rx_impl_name(impls[i]));
		if (st == RX_OK)
			st = rx_bench_time(b, run_frame, &c, &res);
		if (st == RX_OK && res.runs) {
			rx_bench_metric(&res, "setup_ms", setup);
			rx_bench_metric(&res, "vertices", (double)mb.mesh.n_vertices);
			rx_bench_metric(&res, "triangles", (double)mb.mesh.n_triangles);
			rx_bench_metric(&res, "pixels_drawn", (double)c.info.pixels_drawn);
			rx_bench_metric(&res, "ir_shading", c.info.shading == RX_RENDER_SHADE_IR);
			st = rx_bench_add(b, &res);
		}
		rx_render_destroy(c.r);
	}
done:
	rx_render_mesh_free(&mb);
	rx_synth_free(&so);
	return st;
}
