/* Engines and results of the public API: the pipeline (host/pipeline/)
 * behind an opaque handle, each garment's frame and report kept. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "api/api_impl.h"
#include "core/cl.h"
#include "core/cvwrap.h"
#include "core/limits.h"
#include "pipeline/pipeline.h"
#include "pipeline/report.h"

struct rx_engine {
	struct rx_ctx *ctx; /* borrowed */
	struct rx_pipeline *p;
};

struct rx_result {
	struct rx_image image; /* RGB U8 */
	char *report;          /* JSON text */
};

void rx_engine_defaults(struct rx_engine_opts *o)
{
	struct rx_map_opts mo;

	if (!o)
		return;
	rx_map_defaults(&mo); /* the spline's measured default, one place */
	memset(o, 0, sizeof(*o));
	o->compute = RX_IMPL_CPU;
	o->render = RX_IMPL_VULKAN;
	o->render_fallback = 1;
	o->render_auto = 1;
	o->method = "default"; /* as retex run without --method */
	o->lambda_rel = mo.lambda_rel;
}

enum rx_status rx_api_pipeline_opts(struct rx_ctx *ctx, const struct rx_engine_opts *eo,
                                    struct rx_pipeline_opts *po)
{
	rx_pipeline_defaults(po);
	if (eo->compute != RX_IMPL_CPU && eo->compute != RX_IMPL_OPENCL)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "engine: compute on %s: cpu or opencl",
		                rx_impl_name(eo->compute));
	if (eo->render != RX_IMPL_CPU && eo->render != RX_IMPL_VULKAN)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "engine: render on %s: vulkan or cpu",
		                rx_impl_name(eo->render));
	if (eo->method && rx_map_method_parse(eo->method, &po->method) != 0)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "engine: method '%.64s': default, geodesic, euclidean, region, cpd "
		                "or nricp",
		                eo->method);
	if (!(eo->lambda_rel > 0) || eo->lambda_rel > 1e12)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "engine: lambda_rel %g: must be > 0",
		                eo->lambda_rel);
	if (eo->workers < 0 || eo->workers > RX_TRYON_MAX_WORKERS)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "engine: workers %d: 0 to %d", eo->workers,
		                RX_TRYON_MAX_WORKERS);
	po->map.impl = eo->compute;
	po->map.lambda_rel = eo->lambda_rel;
	po->map.use_given_mask = !eo->segment;
	po->render = eo->render;
	po->render_fallback = eo->render_fallback;
	po->render_auto = eo->render_auto;
	po->workers = eo->workers;
	return RX_OK;
}

enum rx_status rx_engine_create(struct rx_ctx *ctx, const struct rx_engine_opts *o,
                                struct rx_engine **out)
{
	struct rx_engine_opts def;
	struct rx_pipeline_opts po;
	struct rx_engine *e;
	struct rx_cl *cl;
	enum rx_status st;

	if (!ctx || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_engine_create: NULL argument");
	*out = NULL;
	if (!o) {
		rx_engine_defaults(&def);
		o = &def;
	}
	if ((st = rx_api_pipeline_opts(ctx, o, &po)) != RX_OK)
		return st;
	/* OpenCL compute has no CPU fallback: a device that does not open is
	 * the engine's error, now rather than at the first try-on. */
	if (po.map.impl == RX_IMPL_OPENCL && (st = rx_cl_get(ctx, &cl)) != RX_OK)
		return st;
	if (!(e = rx_alloc_array(1, sizeof(*e))))
		return rx_error(ctx, RX_ERR_NOMEM, "engine: out of memory");
	e->ctx = ctx;
	if ((st = rx_pipeline_create(ctx, &po, &e->p)) != RX_OK) {
		free(e);
		return st;
	}
	*out = e;
	return RX_OK;
}

void rx_engine_destroy(struct rx_engine *e)
{
	if (!e)
		return;
	rx_pipeline_destroy(e->p);
	free(e);
}

const char *rx_engine_warning(const struct rx_engine *e)
{
	return e ? rx_pipeline_warning(e->p) : "";
}

void rx_result_destroy(struct rx_result *r)
{
	if (!r)
		return;
	rx_image_free(&r->image);
	free(r->report);
	free(r);
}

/* The report of one garment: its entry as report.json has it, the scene's
 * stage times and size, the warnings. NULL when out of memory. */
static char *report_text(const struct rx_engine *e, const struct rx_scene *s,
                         const struct rx_map_scene *ms, const struct rx_tryon *t)
{
	static const char *const scene_stages[] = {"segment", "mesh", "geodesic"};
	unsigned long fails = rx_json_alloc_failures();
	cJSON *root = cJSON_CreateObject(), *warn, *scene, *times;
	const double *sms = rx_map_scene_times(ms);
	char *text = NULL;

	if (!root)
		return NULL;
	warn = cJSON_AddArrayToObject(root, "warnings");
	if (*rx_engine_warning(e))
		cJSON_AddItemToArray(warn, cJSON_CreateString(rx_engine_warning(e)));
	cJSON_AddStringToObject(root, "render", rx_render_name(rx_pipeline_renderer(e->p)));
	cJSON_AddStringToObject(root, "render_rule", rx_pipeline_render_rule(e->p));
	scene = cJSON_AddObjectToObject(root, "scene");
	cJSON_AddNumberToObject(scene, "width", s->width);
	cJSON_AddNumberToObject(scene, "height", s->height);
	times = cJSON_AddObjectToObject(scene, "stages_ms");
	for (int i = 0; i < 3; i++)
		cJSON_AddNumberToObject(times, scene_stages[i], sms[i]);
	cJSON_AddNumberToObject(scene, "mesh_vertices", rx_map_scene_mesh(ms)->n_vertices);
	cJSON_AddNumberToObject(scene, "garments_side_by_side", rx_pipeline_side_by_side(e->p));
	rx_report_garment(root, warn, t);
	if (rx_json_alloc_failures() == fails)
		text = cJSON_PrintUnformatted(root);
	cJSON_Delete(root);
	return text;
}

struct tryon_io {
	struct rx_engine *e;
	const struct rx_scene *s;
	struct rx_result **out;
};

static enum rx_status keep_result(void *arg, struct rx_ctx *ctx, size_t k,
                                  const struct rx_garment *g, struct rx_map_scene *ms,
                                  struct rx_tryon *t)
{
	struct tryon_io *io = arg;
	struct rx_result *r = rx_alloc_array(1, sizeof(*r));

	(void)g;
	if (!r || !(r->report = report_text(io->e, io->s, ms, t))) {
		free(r);
		return rx_error(ctx, RX_ERR_NOMEM, "try-on: out of memory for the result");
	}
	r->image = t->image; /* moved: the pipeline frees what is left of t */
	memset(&t->image, 0, sizeof(t->image));
	io->out[k] = r;
	return RX_OK;
}

enum rx_status rx_engine_tryon(struct rx_engine *e, const struct rx_capture *c,
                               const struct rx_item *const *items, size_t n, struct rx_result **out)
{
	const struct rx_garment **g = NULL;
	struct tryon_io tio;
	struct rx_pipeline_io io = {NULL, NULL, keep_result, &tio};
	size_t failed = 0;
	enum rx_status st;

	if (!e)
		return RX_ERR_INVALID_ARG;
	if (!c || !items || !out || n < 1 || n > RX_RUN_MAX_GARMENTS)
		return rx_error(e->ctx, RX_ERR_INVALID_ARG,
		                "try-on: a capture, 1 to %d items and room for their results",
		                RX_RUN_MAX_GARMENTS);
	memset(out, 0, n * sizeof(*out));
	for (size_t k = 0; k < n; k++)
		if (!items[k])
			return rx_error(e->ctx, RX_ERR_INVALID_ARG, "try-on: item %zu is NULL", k);
	if (!(g = rx_alloc_array(n, sizeof(*g))))
		return rx_error(e->ctx, RX_ERR_NOMEM, "try-on: out of memory");
	for (size_t k = 0; k < n; k++)
		g[k] = &items[k]->g;
	tio = (struct tryon_io){e, &c->s, out};
	io.garments = g;
	st = rx_pipeline_run(e->p, &c->s, n, &io, &failed);
	if (st != RX_OK) {
		if (failed != SIZE_MAX)
			rx_ctx_prefix_error(e->ctx, "item %zu: ", failed);
		for (size_t k = 0; k < n; k++) {
			rx_result_destroy(out[k]);
			out[k] = NULL;
		}
	}
	free(g);
	return st;
}

const uint8_t *rx_result_pixels(const struct rx_result *r, int *width, int *height)
{
	if (width)
		*width = r ? r->image.width : 0;
	if (height)
		*height = r ? r->image.height : 0;
	return r ? (const uint8_t *)r->image.data : NULL;
}

enum rx_status rx_result_png(struct rx_ctx *ctx, const struct rx_result *r, void **data,
                             size_t *size)
{
	if (!r || !data || !size)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_result_png: NULL argument");
	*data = NULL;
	*size = 0;
	/* The encoder rx_png_write uses: the bytes of run's retextured.png. */
	return rx_png_encode(ctx, &r->image, data, size);
}

const char *rx_result_report(const struct rx_result *r)
{
	return r ? r->report : "";
}
