/* The try-on pipeline's scheduling (pipeline.h). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/vk.h"
#include "pipeline/pipeline.h"

struct rx_pipeline {
	struct rx_ctx *ctx; /* borrowed */
	struct rx_pipeline_opts o;
	struct rx_render *rd;
	struct rx_tryon_pool *pool; /* made on the first run that can use it */
	int side_by_side;
	const char *render_rule; /* static: why this renderer */
	char warning[1024];
};

void rx_pipeline_defaults(struct rx_pipeline_opts *o)
{
	memset(o, 0, sizeof(*o));
	o->render = RX_IMPL_VULKAN;
	o->render_fallback = 1;
	o->method = RX_MAP_GEODESIC;
	rx_map_defaults(&o->map);
	rx_render_defaults(&o->rp);
}

enum rx_status rx_pipeline_create(struct rx_ctx *ctx, const struct rx_pipeline_opts *o,
                                  struct rx_pipeline **out)
{
	struct rx_pipeline *p;
	struct rx_vk *vk;
	enum rx_status st;

	if (!ctx || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_pipeline_create: NULL argument");
	*out = NULL;
	if (!(p = rx_alloc_array(1, sizeof(*p))))
		return rx_error(ctx, RX_ERR_NOMEM, "pipeline: out of memory");
	p->ctx = ctx;
	if (o)
		p->o = *o;
	else
		rx_pipeline_defaults(&p->o);
	/* each scene table only for the methods that use it */
	p->o.map.geodesic_fields = p->o.method == RX_MAP_GEODESIC;
	p->o.map.isometric = p->o.method == RX_MAP_ISOMETRIC;
	p->o.map.straight_tables = p->o.method == RX_MAP_EUCLIDEAN ||
	                           p->o.method == RX_MAP_REGION || p->o.method == RX_MAP_ISOMETRIC;
	p->side_by_side = 1;
	p->render_rule = "given";
	if (p->o.render_auto) {
		/* A Vulkan device that is a CPU (lavapipe) rasterises slower than
		 * the CPU renderer (bench render: 20.3 vs 7.4 ms a frame on an
		 * AVX2 EPYC, docs/render.md), and with none the CPU renders too:
		 * Vulkan only on a GPU. Both give the same picture to test 500's
		 * tolerance. */
		int have = rx_vk_get(ctx, &vk) == RX_OK;
		int gpu = have && rx_vk_info(vk)->type != VK_PHYSICAL_DEVICE_TYPE_CPU;

		rx_ctx_clear_error(ctx);
		p->o.render = gpu ? RX_IMPL_VULKAN : RX_IMPL_CPU;
		p->render_rule =
		        !have ? "auto: no Vulkan device"
		        : gpu ? "auto: a Vulkan GPU"
		              : "auto: the Vulkan device is a CPU device, the CPU raster is "
		                "faster";
	} else if (p->o.render == RX_IMPL_VULKAN && p->o.render_fallback &&
	           rx_vk_get(ctx, &vk) != RX_OK) {
		/* A missing Vulkan device is a configuration a CPU-only host
		 * has, not an error of the request: render on the CPU, say so. */
		snprintf(p->warning, sizeof(p->warning),
		         "no Vulkan device (%s): rendered on the CPU", rx_ctx_errmsg(ctx));
		rx_ctx_clear_error(ctx);
		p->o.render = RX_IMPL_CPU;
		p->render_rule = "given, no Vulkan device: the CPU";
	}
	if ((st = rx_render_create(ctx, p->o.render, &p->rd)) != RX_OK) {
		free(p);
		return st;
	}
	*out = p;
	return RX_OK;
}

void rx_pipeline_destroy(struct rx_pipeline *p)
{
	if (!p)
		return;
	rx_tryon_pool_destroy(p->pool);
	rx_render_destroy(p->rd);
	free(p);
}

const struct rx_pipeline_opts *rx_pipeline_options(const struct rx_pipeline *p)
{
	return p ? &p->o : NULL;
}

const char *rx_pipeline_render_rule(const struct rx_pipeline *p)
{
	return p ? p->render_rule : "";
}

struct rx_render *rx_pipeline_renderer(const struct rx_pipeline *p)
{
	return p ? p->rd : NULL;
}

const char *rx_pipeline_warning(const struct rx_pipeline *p)
{
	return p ? p->warning : "";
}

int rx_pipeline_side_by_side(const struct rx_pipeline *p)
{
	return p ? p->side_by_side : 1;
}

/* Garment k: loaded into *own (then *g points there) or borrowed; *ms_load
 * the loading time. */
static enum rx_status get_garment(struct rx_pipeline *p, const struct rx_pipeline_io *io, size_t k,
                                  struct rx_garment *own, const struct rx_garment **g,
                                  double *ms_load)
{
	double t0 = rx_now_ms();
	enum rx_status st;

	*ms_load = 0;
	if (!io->load) {
		*g = io->garments[k];
		return RX_OK;
	}
	st = io->load(io->arg, p->ctx, k, own);
	*ms_load = rx_now_ms() - t0;
	*g = own;
	return st;
}

static enum rx_status check_args(struct rx_pipeline *p, const struct rx_scene *s, size_t n,
                                 const struct rx_pipeline_io *io)
{
	if (!p)
		return RX_ERR_INVALID_ARG;
	if (!s || !io || n == 0 || (!io->load && !io->garments))
		return rx_error(p->ctx, RX_ERR_INVALID_ARG,
		                "pipeline: a scene and at least one garment are needed");
	return RX_OK;
}

enum rx_status rx_pipeline_run(struct rx_pipeline *p, const struct rx_scene *s, size_t n,
                               const struct rx_pipeline_io *io, size_t *failed)
{
	struct rx_map_scene *ms = NULL;
	struct rx_garment own = {0};
	const struct rx_garment *g;
	struct rx_tryon t = {0};
	int garment_failed = 1;
	double load_ms;
	enum rx_status st;

	if (failed)
		*failed = 0;
	if ((st = check_args(p, s, n, io)) != RX_OK)
		return st;
	if (n > 1) {
		if ((st = rx_map_scene_create(p->ctx, s, &p->o.map, &ms)) != RX_OK) {
			if (failed)
				*failed = SIZE_MAX;
			return st;
		}
		st = rx_pipeline_run_on(p, ms, s, n, io, failed);
		rx_map_scene_destroy(ms);
		return st;
	}
	/* One garment: its registration beside the scene's mesh and fields. */
	p->side_by_side = 1;
	if ((st = get_garment(p, io, 0, &own, &g, &load_ms)) == RX_OK) {
		st = rx_tryon_frame(p->ctx, s, g, p->o.method, &p->o.map, p->rd, &p->o.rp, &ms, &t,
		                    &garment_failed);
		t.stages_ms[RX_TRYON_SEGMENT_GARMENT] += load_ms;
		if (st == RX_OK && io->sink)
			st = io->sink(io->arg, p->ctx, 0, g, ms, &t);
	}
	if (st != RX_OK && failed)
		*failed = garment_failed ? 0 : SIZE_MAX;
	rx_tryon_free(&t);
	rx_garment_free(&own);
	rx_map_scene_destroy(ms);
	return st;
}

/* Garments k0 .. k0+n-1 (n <= the batch), tried and handed to the sink. */
static enum rx_status run_batch(struct rx_pipeline *p, struct rx_map_scene *ms,
                                const struct rx_scene *s, size_t k0, size_t n,
                                const struct rx_pipeline_io *io, size_t *bad)
{
	struct rx_garment own[RX_TRYON_MAX_WORKERS];
	const struct rx_garment *g[RX_TRYON_MAX_WORKERS];
	struct rx_tryon t[RX_TRYON_MAX_WORKERS];
	double load_ms[RX_TRYON_MAX_WORKERS];
	enum rx_status st = RX_OK;

	memset(own, 0, sizeof(own));
	memset(t, 0, sizeof(t));
	*bad = 0;
	for (size_t i = 0; i < n && st == RX_OK; i++)
		if ((st = get_garment(p, io, k0 + i, &own[i], &g[i], &load_ms[i])) != RX_OK)
			*bad = i;
	if (st == RX_OK)
		st = p->pool ? rx_tryon_pool_run(p->pool, ms, s, g, n, p->o.method, &p->o.map,
		                                 &p->o.rp, t, bad)
		             : rx_tryon_garment(p->ctx, ms, s, g[0], p->o.method, &p->o.map, p->rd,
		                                &p->o.rp, &t[0]);
	for (size_t i = 0; i < n && st == RX_OK; i++) {
		t[i].stages_ms[RX_TRYON_SEGMENT_GARMENT] += load_ms[i];
		if (io->sink && (st = io->sink(io->arg, p->ctx, k0 + i, g[i], ms, &t[i])) != RX_OK)
			*bad = i;
	}
	for (size_t i = 0; i < n; i++) {
		rx_tryon_free(&t[i]);
		rx_garment_free(&own[i]);
	}
	return st;
}

enum rx_status rx_pipeline_prepare(struct rx_pipeline *p, size_t n)
{
	if (!p)
		return RX_ERR_INVALID_ARG;
	/* Side by side only where it pays: an OpenCL device is one queue, and
	 * one thread has nothing to share. */
	if (n > 1 && p->o.map.impl == RX_IMPL_CPU && rx_ctx_threads(p->ctx) > 1 && !p->pool)
		return rx_tryon_pool_create(p->ctx, p->o.workers, p->rd, &p->pool);
	return RX_OK;
}

enum rx_status rx_pipeline_run_on(struct rx_pipeline *p, struct rx_map_scene *ms,
                                  const struct rx_scene *s, size_t n,
                                  const struct rx_pipeline_io *io, size_t *failed)
{
	enum rx_status st;
	size_t w = 1, bad = 0;

	if (failed)
		*failed = 0;
	if ((st = check_args(p, s, n, io)) != RX_OK)
		return st;
	if (!ms)
		return rx_error(p->ctx, RX_ERR_INVALID_ARG, "pipeline: no scene part");
	if ((st = rx_pipeline_prepare(p, n)) != RX_OK)
		return st;
	if (n > 1 && p->pool && p->o.map.impl == RX_IMPL_CPU)
		w = (size_t)rx_tryon_pool_workers(p->pool);
	p->side_by_side = (int)w;
	for (size_t k0 = 0; k0 < n; k0 += w) {
		size_t m = n - k0 < w ? n - k0 : w;
		struct rx_tryon_pool *keep = p->pool;
		if (w == 1)
			p->pool = NULL; /* one at a time on ctx */
		st = run_batch(p, ms, s, k0, m, io, &bad);
		p->pool = keep;
		if (st != RX_OK) {
			if (failed)
				*failed = k0 + bad;
			return st;
		}
	}
	return RX_OK;
}
