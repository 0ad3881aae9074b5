/* Optimal-step non-rigid ICP: the template of a t-shirt-shaped mask deformed
 * onto the mask of the same shape under a known smooth warp (about 30 px
 * mean displacement on a shape of about 360 px). The outline nodes must end
 * on the target outline (mean under 1 px: the stiff first steps, nearly one
 * affine map, leave 3.3 px, so this needs the non-rigid part), and every
 * node within MEAN_PX (mean) and WORST_PX (worst) of where the warp takes
 * it: closest points cannot see sliding along the outline, which is what
 * remains (about 4 and 18 px measured, the worst along the straight neckline).
 * Also the template itself (triangles inside the mask, outline nodes, band),
 * the labelled distance transform against brute force, and bad input:
 * empty masks, a tiny mask, options out of range. */
#include <string.h>

#include "baseline_fixtures.h"
#include "register/nricp.h"
#include "rxtest.h"

#define MEAN_PX  7.0
#define WORST_PX 25.0

static int recover(struct rx_ctx *ctx)
{
	static double outline[4000][2], warped[4000][2];
	struct rx_image flat = {0}, worn = {0};
	struct rx_nricp_template t = {0};
	struct rx_nricp_opts o;
	struct rx_nricp_stats s;
	double(*moved)[2] = NULL, mean = 0, worst = 0, start = 0;
	size_t k = fx_outline(fx_tshirt, FX_TSHIRT_N, 2, outline, 4000), bad = 0, n_out = 0;

	for (size_t i = 0; i < k; i++)
		fx_warp(outline[i], warped[i]);
	RXT_REQUIRE(!fx_mask(fx_tshirt, FX_TSHIRT_N, 400, 320, &flat) &&
	                    !fx_mask((const double(*)[2])warped, k, 460, 400, &worn),
	            "masks");
	rx_nricp_defaults(&o);
	RXT_OK(ctx, rx_nricp_template(ctx, &flat, o.nodes, &t));
	RXT_REQUIRE(t.n_nodes > 200 && t.n_nodes < 600, "template of %u nodes", t.n_nodes);
	/* Triangles' centroids in the mask, a band well below the node count. */
	for (uint32_t i = 0; i < t.n_tri; i++) {
		double cx = 0, cy = 0;
		for (int c = 0; c < 3; c++) {
			cx += t.node[t.tri[i][c]][0] / 3;
			cy += t.node[t.tri[i][c]][1] / 3;
		}
		bad += !fx_inside(fx_tshirt, FX_TSHIRT_N, cx, cy);
	}
	for (uint32_t i = 0; i < t.n_nodes; i++)
		n_out += t.outline[i];
	fprintf(stderr,
	        "template: %u nodes (%zu outline), %u triangles, %u edges, step %.1f px, band %u\n",
	        t.n_nodes, n_out, t.n_tri, t.n_edges, t.spacing, t.band);
	RXT_CHECK(bad <= t.n_tri / 50, "%zu of %u triangles not in the mask", bad, t.n_tri);
	RXT_CHECK(n_out > 40 && n_out < t.n_nodes / 2, "%zu outline nodes", n_out);
	RXT_CHECK(t.band < t.n_nodes / 8, "band %u", t.band);
	moved = rx_alloc_array(t.n_nodes, sizeof(*moved));
	RXT_REQUIRE(moved, "memory");
	RXT_OK(ctx, rx_nricp_run(ctx, &t, &worn, &o, moved, &s));
	for (uint32_t i = 0; i < t.n_nodes; i++) {
		double w[2], e;
		fx_warp(t.node[i], w);
		start += hypot(t.node[i][0] - w[0], t.node[i][1] - w[1]) / t.n_nodes;
		e = hypot(moved[i][0] - w[0], moved[i][1] - w[1]);
		mean += e / t.n_nodes;
		worst = e > worst ? e : worst;
	}
	fprintf(stderr,
	        "nricp: %d solves (%d steps capped), %.0f ms: outline %.2f px off the target "
	        "outline; nodes off the warp: mean %.2f px, worst %.2f px (start %.1f px)\n",
	        s.solves, s.capped, s.ms, s.outline_px, mean, worst, start);
	RXT_CHECK(start > 20, "the warp moves nodes by %.1f px on average", start);
	RXT_CHECK(s.outline_px < 1, "outline nodes %.2f px off the outline", s.outline_px);
	RXT_CHECK(mean < MEAN_PX && worst < WORST_PX, "mean %.2f px, worst %.2f px", mean, worst);
	free(moved);
	rx_nricp_template_free(&t);
	rx_image_free(&flat);
	rx_image_free(&worn);
	return 0;
}

/* A few seeds in a frame: every pixel's label against brute force. */
static int nearest(struct rx_ctx *ctx)
{
	static const int seeds[][2] = {{3, 4}, {40, 2}, {17, 30}, {59, 44}, {0, 47}, {31, 31}};
	struct rx_image img = {0};
	int32_t *near = NULL;
	size_t wrong = 0;

	RXT_OK(ctx, rx_image_alloc(ctx, &img, 60, 48, 1, RX_PIX_U8));
	near = rx_alloc_array(60 * 48, sizeof(*near));
	RXT_REQUIRE(img.data && near, "memory");
	for (size_t i = 0; i < sizeof(seeds) / sizeof(seeds[0]); i++)
		*rx_image_u8(&img, seeds[i][0], seeds[i][1]) = 1;
	RXT_OK(ctx, rx_image_nearest_set(ctx, &img, near));
	for (int y = 0; y < 48; y++)
		for (int x = 0; x < 60; x++) {
			int32_t q = near[y * 60 + x];
			double best = 1e9, got = hypot(q % 60 - x, q / 60 - y);
			for (size_t i = 0; i < sizeof(seeds) / sizeof(seeds[0]); i++)
				best = fmin(best, hypot(seeds[i][0] - x, seeds[i][1] - y));
			wrong += !*rx_image_u8(&img, q % 60, q / 60) || got > best + 1e-9;
		}
	RXT_CHECK(wrong == 0, "%zu pixels with a label that is not the nearest seed", wrong);
	memset(img.data, 0, 60 * 48);
	RXT_CHECK(rx_image_nearest_set(ctx, &img, near) == RX_ERR_INVALID_ARG, "no seed");
	free(near);
	rx_image_free(&img);
	return 0;
}

static int bad(struct rx_ctx *ctx)
{
	struct rx_image empty = {0}, flat = {0};
	struct rx_nricp_template t = {0};
	struct rx_nricp_opts o;
	double moved[1000][2];
	enum rx_status st;

	rx_nricp_defaults(&o);
	RXT_OK(ctx, rx_image_alloc(ctx, &empty, 100, 80, 1, RX_PIX_U8));
	st = rx_nricp_template(ctx, &empty, 400, &t);
	RXT_CHECK(st == RX_ERR_INVALID_ARG && strstr(rx_ctx_errmsg(ctx), "empty"),
	          "empty template mask: %s", rx_ctx_errmsg(ctx));
	for (int y = 10; y < 14; y++)
		for (int x = 10; x < 14; x++)
			*rx_image_u8(&empty, x, y) = 255; /* 16 pixels */
	st = rx_nricp_template(ctx, &empty, 400, &t);
	RXT_CHECK(st == RX_ERR_INVALID_ARG, "tiny template mask: %s", rx_ctx_errmsg(ctx));
	memset(empty.data, 0, 100 * 80);
	RXT_REQUIRE(!fx_mask(fx_tshirt, FX_TSHIRT_N, 400, 320, &flat), "mask");
	RXT_OK(ctx, rx_nricp_template(ctx, &flat, 400, &t));
	RXT_REQUIRE(t.n_nodes <= 1000, "nodes");
	st = rx_nricp_run(ctx, &t, &empty, &o, moved, NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG && strstr(rx_ctx_errmsg(ctx), "empty"),
	          "empty target: %s", rx_ctx_errmsg(ctx));
	o.alpha_min = NAN;
	st = rx_nricp_run(ctx, &t, &flat, &o, moved, NULL);
	RXT_CHECK(st == RX_ERR_INVALID_ARG && strstr(rx_ctx_errmsg(ctx), "options"),
	          "NaN alpha: %s", rx_ctx_errmsg(ctx));
	rx_nricp_template_free(&t);
	st = rx_nricp_template(ctx, &flat, 3, &t);
	RXT_CHECK(st == RX_ERR_INVALID_ARG, "3 nodes: %s", rx_ctx_errmsg(ctx));
	rx_nricp_template_free(&t);
	rx_image_free(&flat);
	rx_image_free(&empty);
	return 0;
}

int main(void)
{
	struct rx_ctx *ctx = NULL;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	recover(ctx);
	nearest(ctx);
	bad(ctx);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
