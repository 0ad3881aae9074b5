/* A catalogue's garments two at a time, and a frame's garment beside its
 * scene (pipeline/tryon.h): every result equal,
 * bit for bit, to trying the garments one by one, on the CPU renderer and
 * (where there is a device) on Vulkan; both spline methods; a garment that
 * fails names itself and leaves every result empty; OpenCL compute refused.
 * Small frames (256 x 212) keep it quick. */
#include <string.h>

#include "pipeline/tryon.h"
#include "rxtest.h"
#include "synth/synth.h"

#define N_GARMENTS 3

static struct rx_synth_out scene_syn, garment_syn[N_GARMENTS];

static int same_result(const struct rx_tryon *a, const struct rx_tryon *b)
{
	return a->map.n_vertices == b->map.n_vertices &&
	       !memcmp(a->map.uv, b->map.uv, a->map.n_vertices * 2 * sizeof(double)) &&
	       !memcmp(a->map.garment_pts, b->map.garment_pts,
	               a->map.n_corr * sizeof(*a->map.garment_pts)) &&
	       rx_image_bytes(&a->image) == rx_image_bytes(&b->image) &&
	       !memcmp(a->image.data, b->image.data, rx_image_bytes(&a->image));
}

/* One by one on ctx's renderer, then through a pool of two workers (two
 * garments, then one), compared garment by garment. */
static void compare(struct rx_ctx *ctx, enum rx_impl render, enum rx_map_method method)
{
	const struct rx_garment *g[N_GARMENTS];
	struct rx_tryon seq[N_GARMENTS], par[N_GARMENTS];
	struct rx_map_opts o;
	struct rx_map_scene *ms = NULL;
	struct rx_render *rd = NULL;
	struct rx_tryon_pool *pool = NULL;
	enum rx_status st;
	int same = 0;

	memset(seq, 0, sizeof(seq));
	memset(par, 0, sizeof(par));
	rx_map_defaults(&o);
	st = rx_render_create(ctx, render, &rd);
	if (st == RX_ERR_VULKAN || st == RX_ERR_NO_DEVICE) {
		fprintf(stderr, "SKIP %s: %s\n", rx_impl_name(render), rx_ctx_errmsg(ctx));
		rx_ctx_clear_error(ctx);
		return;
	}
	RXT_OK(ctx, st);
	RXT_OK(ctx, rx_map_scene_create(ctx, &scene_syn.scene, &o, &ms));
	RXT_OK(ctx, rx_tryon_pool_create(ctx, 2, rd, &pool));
	RXT_CHECK(rx_tryon_pool_workers(pool) == 2, "two workers");
	for (int k = 0; k < N_GARMENTS; k++) {
		g[k] = &garment_syn[k].garment;
		RXT_OK(ctx, rx_tryon_garment(ctx, ms, &scene_syn.scene, g[k], method, &o, rd, NULL,
		                             &seq[k]));
	}
	RXT_OK(ctx,
	       rx_tryon_pool_run(pool, ms, &scene_syn.scene, g, 2, method, &o, NULL, par, NULL));
	RXT_OK(ctx, rx_tryon_pool_run(pool, ms, &scene_syn.scene, g + 2, 1, method, &o, NULL,
	                              par + 2, NULL));
	for (int k = 0; k < N_GARMENTS; k++)
		same += same_result(&seq[k], &par[k]);
	RXT_CHECK(same == N_GARMENTS, "%s, %s: %d of %d garments the same as one by one",
	          rx_impl_name(render), rx_map_method_name(method), same, N_GARMENTS);
	fprintf(stderr, "%s, %s: %d of %d garments the same bits as one by one\n",
	        rx_impl_name(render), rx_map_method_name(method), same, N_GARMENTS);
	for (int k = 0; k < N_GARMENTS; k++) {
		rx_tryon_free(&seq[k]);
		rx_tryon_free(&par[k]);
	}
	rx_tryon_pool_destroy(pool);
	rx_map_scene_destroy(ms);
	rx_render_destroy(rd);
}

/* One frame, the garment's registration beside the scene's second step:
 * the same bits as the scene's part and then the garment. */
static void frame(struct rx_ctx *ctx, enum rx_impl render)
{
	struct rx_map_opts o;
	struct rx_map_scene *ms = NULL, *ms2 = NULL;
	struct rx_render *rd = NULL;
	struct rx_tryon seq = {0}, par = {0};
	enum rx_status st;

	rx_map_defaults(&o);
	st = rx_render_create(ctx, render, &rd);
	if (st == RX_ERR_VULKAN || st == RX_ERR_NO_DEVICE) {
		fprintf(stderr, "SKIP frame %s: %s\n", rx_impl_name(render), rx_ctx_errmsg(ctx));
		rx_ctx_clear_error(ctx);
		return;
	}
	RXT_OK(ctx, st);
	RXT_OK(ctx, rx_map_scene_create(ctx, &scene_syn.scene, &o, &ms));
	RXT_OK(ctx, rx_tryon_garment(ctx, ms, &scene_syn.scene, &garment_syn[1].garment,
	                             RX_MAP_GEODESIC, &o, rd, NULL, &seq));
	RXT_OK(ctx, rx_tryon_frame(ctx, &scene_syn.scene, &garment_syn[1].garment, RX_MAP_GEODESIC,
	                           &o, rd, NULL, &ms2, &par, NULL));
	RXT_CHECK(ms2 && same_result(&seq, &par),
	          "frame (%s): the same bits as one step after "
	          "the other",
	          rx_impl_name(render));
	/* The split lent half of ctx's threads away for the frame only. */
	RXT_CHECK(rx_ctx_set_threads(ctx, 0) == 0, "ctx's thread setting restored");
	rx_tryon_free(&seq);
	rx_tryon_free(&par);
	rx_map_scene_destroy(ms);
	rx_map_scene_destroy(ms2);
	/* A garment that fails leaves no scene and no result. */
	{
		struct rx_garment empty = garment_syn[0].garment;
		RXT_OK(ctx, rx_image_alloc(ctx, &empty.mask, empty.image.width, empty.image.height,
		                           1, RX_PIX_U8));
		int whose = -1;
		st = rx_tryon_frame(ctx, &scene_syn.scene, &empty, RX_MAP_GEODESIC, &o, rd, NULL,
		                    &ms2, &par, &whose);
		RXT_CHECK(st != RX_OK && !ms2 && !par.mg && rx_ctx_errmsg(ctx)[0] && whose == 1,
		          "frame with an empty garment: %s: %s", rx_status_str(st),
		          rx_ctx_errmsg(ctx));
		rx_ctx_clear_error(ctx);
		rx_image_free(&empty.mask);
	}
	rx_render_destroy(rd);
}

/* A garment whose photo has no garment fails; the call names it (failed)
 * and hands back nothing. OpenCL compute is refused. */
static void failures(struct rx_ctx *ctx)
{
	const struct rx_garment *g[2];
	struct rx_garment empty;
	struct rx_tryon out[2];
	struct rx_map_opts o;
	struct rx_map_scene *ms = NULL;
	struct rx_tryon_pool *pool = NULL;
	struct rx_render *rd = NULL;
	size_t failed = 99;
	enum rx_status st;

	rx_map_defaults(&o);
	RXT_OK(ctx, rx_render_create(ctx, RX_IMPL_CPU, &rd));
	RXT_OK(ctx, rx_map_scene_create(ctx, &scene_syn.scene, &o, &ms));
	RXT_OK(ctx, rx_tryon_pool_create(ctx, 2, rd, &pool));
	empty = garment_syn[0].garment;
	RXT_OK(ctx, rx_image_alloc(ctx, &empty.mask, empty.image.width, empty.image.height, 1,
	                           RX_PIX_U8)); /* all zero: no garment */
	g[0] = &garment_syn[1].garment;
	g[1] = &empty;
	st = rx_tryon_pool_run(pool, ms, &scene_syn.scene, g, 2, RX_MAP_GEODESIC, &o, NULL, out,
	                       &failed);
	RXT_CHECK(st != RX_OK && failed == 1 && rx_ctx_errmsg(ctx)[0],
	          "an empty garment fails: %s, failed %zu: %s", rx_status_str(st), failed,
	          rx_ctx_errmsg(ctx));
	RXT_CHECK(!out[0].image.data && !out[0].mg && !out[1].image.data,
	          "nothing handed back after a failure");
	rx_ctx_clear_error(ctx);
	o.impl = RX_IMPL_OPENCL;
	st = rx_tryon_pool_run(pool, ms, &scene_syn.scene, g, 1, RX_MAP_GEODESIC, &o, NULL, out,
	                       NULL);
	RXT_CHECK(st == RX_ERR_UNSUPPORTED, "OpenCL compute refused: %s", rx_status_str(st));
	rx_ctx_clear_error(ctx);
	st = rx_tryon_pool_run(pool, ms, &scene_syn.scene, g, 3, RX_MAP_GEODESIC, &o, NULL, out,
	                       NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG, "three garments for two workers refused");
	rx_ctx_clear_error(ctx);
	rx_image_free(&empty.mask);
	rx_tryon_pool_destroy(pool);
	rx_map_scene_destroy(ms);
	rx_render_destroy(rd);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_synth_params p;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "ctx");
	rx_synth_defaults(&p, RX_GARMENT_TSHIRT, 5);
	/* Half size, the intrinsics scaled as `retex synth --size` does. */
	p.intrinsics.fx *= 0.5;
	p.intrinsics.cx = (p.intrinsics.cx + 0.5) * 0.5 - 0.5;
	p.intrinsics.fy *= 0.5;
	p.intrinsics.cy = (p.intrinsics.cy + 0.5) * 0.5 - 0.5;
	p.width = 256;
	p.height = 212;
	p.garment_long_side = 400;
	p.supersample = 1;
	RXT_OK(ctx, rx_synth_generate(ctx, &p, &scene_syn));
	for (int k = 0; k < N_GARMENTS; k++) {
		rx_synth_defaults(&p, RX_GARMENT_TSHIRT, (uint64_t)(40 + k));
		p.width = 128; /* only its garment is used */
		p.height = 106;
		p.intrinsics.fx *= 0.25;
		p.intrinsics.fy *= 0.25;
		p.intrinsics.cx = (p.intrinsics.cx + 0.5) * 0.25 - 0.5;
		p.intrinsics.cy = (p.intrinsics.cy + 0.5) * 0.25 - 0.5;
		p.garment_long_side = 400;
		p.supersample = 1;
		RXT_OK(ctx, rx_synth_generate(ctx, &p, &garment_syn[k]));
	}
	compare(ctx, RX_IMPL_CPU, RX_MAP_GEODESIC);
	compare(ctx, RX_IMPL_CPU, RX_MAP_EUCLIDEAN);
	compare(ctx, RX_IMPL_VULKAN, RX_MAP_GEODESIC);
	frame(ctx, RX_IMPL_CPU);
	frame(ctx, RX_IMPL_VULKAN);
	failures(ctx);
	rx_synth_free(&scene_syn);
	for (int k = 0; k < N_GARMENTS; k++)
		rx_synth_free(&garment_syn[k]);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
