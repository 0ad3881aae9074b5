/* One garment on a scene: the pair part of the pipeline (see tryon.h). */
#include <string.h>

#include "render/tryon.h"

const char *const rx_tryon_stage_names[RX_TRYON_N_STAGES] = {
        [RX_TRYON_SEGMENT_GARMENT] = "segment_garment",
        [RX_TRYON_REGISTER] = "register",
        [RX_TRYON_TPS] = "tps",
        [RX_TRYON_RENDER] = "render",
};

enum rx_status rx_tryon_map(struct rx_ctx *ctx, struct rx_map_scene *ms, const struct rx_garment *g,
                            enum rx_map_method method, const struct rx_map_opts *o,
                            struct rx_tryon *out)
{
	enum rx_status st;
	double t0 = rx_now_ms();

	memset(out, 0, sizeof(*out));
	if ((st = rx_map_garment_create(ctx, g, o, &out->mg)) != RX_OK)
		goto fail;
	out->stages_ms[RX_TRYON_SEGMENT_GARMENT] = rx_now_ms() - t0;
	if ((st = rx_map_pair(ctx, ms, out->mg, method, o, &out->map)) != RX_OK)
		goto fail;
	out->stages_ms[RX_TRYON_REGISTER] = out->map.register_ms;
	out->stages_ms[RX_TRYON_TPS] = out->map.tps_ms;
	return RX_OK;
fail:
	rx_tryon_free(out);
	return st;
}

enum rx_status rx_tryon_render(struct rx_render *rd, const struct rx_map_scene *ms,
                               const struct rx_scene *s, const struct rx_garment *g,
                               const struct rx_render_params *rp, struct rx_tryon *out)
{
	enum rx_status st;
	double t0 = rx_now_ms();

	if ((st = rx_render_set_garment(rd, &g->image)) != RX_OK ||
	    (st = rx_render_mapping(rd, s, ms, &out->map, rp, &out->image, &out->info)) != RX_OK) {
		rx_tryon_free(out);
		return st;
	}
	out->stages_ms[RX_TRYON_RENDER] = rx_now_ms() - t0;
	return RX_OK;
}

enum rx_status rx_tryon_garment(struct rx_ctx *ctx, struct rx_map_scene *ms,
                                const struct rx_scene *s, const struct rx_garment *g,
                                enum rx_map_method method, const struct rx_map_opts *o,
                                struct rx_render *rd, const struct rx_render_params *rp,
                                struct rx_tryon *out)
{
	enum rx_status st = rx_tryon_map(ctx, ms, g, method, o, out);

	return st == RX_OK ? rx_tryon_render(rd, ms, s, g, rp, out) : st;
}

void rx_tryon_free(struct rx_tryon *t)
{
	if (!t)
		return;
	rx_image_free(&t->image);
	rx_map_result_free(&t->map);
	rx_map_garment_destroy(t->mg);
	memset(t, 0, sizeof(*t));
}
