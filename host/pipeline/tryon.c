/* One garment on a scene: the pair part of the pipeline (see tryon.h). */
#include <stdatomic.h>
#include <string.h>

#include "core/par.h"
#include "core/simd.h"
#include "pipeline/tryon.h"

const char *const rx_tryon_stage_names[RX_TRYON_N_STAGES] = {
        [RX_TRYON_SEGMENT_GARMENT] = "segment_garment",
        [RX_TRYON_REGISTER] = "register",
        [RX_TRYON_TPS] = "tps",
        [RX_TRYON_RENDER] = "render",
};

enum rx_status rx_tryon_garment_part(struct rx_ctx *ctx, const struct rx_garment *g,
                                     const struct rx_map_opts *o, struct rx_tryon *out)
{
	if (g->prepared) {
		/* Only read from here on (rx_map_pair takes it const). */
		out->mg = (struct rx_map_garment *)g->prepared;
		out->mg_borrowed = 1;
		return RX_OK;
	}
	out->mg_borrowed = 0;
	return rx_map_garment_create(ctx, g, o, &out->mg);
}

enum rx_status rx_tryon_map(struct rx_ctx *ctx, struct rx_map_scene *ms, const struct rx_garment *g,
                            enum rx_map_method method, const struct rx_map_opts *o,
                            struct rx_tryon *out)
{
	enum rx_status st;
	double t0 = rx_now_ms();

	memset(out, 0, sizeof(*out));
	if ((st = rx_tryon_garment_part(ctx, g, o, out)) != RX_OK)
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

/* What the frame's sides share: the garment's tables that only the step
 * after both needs (the nearest-pixel table; the outline's, for isometric)
 * are made by the first side to be idle with the garment made, one table a
 * claim. In the paper's frame the scene's side ends 10-17 ms before the
 * registration (2 cores) and makes them; in the default one the sides end
 * within ~3 ms of each other, CPD's usually first, so each side makes one.
 * Either way the same tables. */
enum { FRAME_NEAREST, FRAME_OUTLINE, FRAME_TASKS };

struct frame_shared {
	struct rx_map_garment *mg; /* set before ready */
	atomic_int ready;          /* mg is made here, not prepared */
	atomic_int next;           /* the next table to claim */
	int n_tasks;               /* FRAME_NEAREST only, or both */
	struct {
		struct rx_ctx *by; /* the claimer's context */
		enum rx_status st; /* its status */
	} task[FRAME_TASKS];
	/* The renderer and the photo its texture is made from: by the scene's
	 * side when it is done (the renderer is the caller's, and that side
	 * runs on the caller's thread); the render after both sides finds it
	 * set. */
	struct rx_render *rd;
	const struct rx_image *photo;
};

/* Makes the tables still unclaimed, on ctx; nonzero when one it made failed
 * (its message stays on ctx). */
static int frame_tasks(struct frame_shared *sh, struct rx_ctx *ctx)
{
	int k, failed = 0;

	if (!atomic_load_explicit(&sh->ready, memory_order_acquire))
		return 0;
	while ((k = atomic_fetch_add(&sh->next, 1)) < sh->n_tasks) {
		/* Each writes its own member of mg. */
		sh->task[k].by = ctx;
		sh->task[k].st = k == FRAME_NEAREST ? rx_map_garment_nearest(ctx, sh->mg)
		                                    : rx_map_garment_outline(ctx, sh->mg);
		failed |= sh->task[k].st != RX_OK;
	}
	return failed;
}

/* One side of a frame: the scene's second step (job 0, the caller's
 * context, where its devices are) or the garment's contours and
 * registration (job 1, a context of its own). */
struct frame_job {
	struct rx_ctx *ctx;
	struct rx_map_scene *ms;
	const struct rx_scene *s;
	const struct rx_garment *g;
	const struct rx_map_opts *o;
	enum rx_map_method method;
	struct rx_tryon *out;
	struct rx_map_warp *w;
	struct frame_shared *sh;
	enum rx_status st;
};

static void frame_scene(void *arg)
{
	struct frame_job *j = arg;

	if ((j->st = rx_map_scene_finish(j->ctx, j->ms, j->s, j->o)) != RX_OK ||
	    frame_tasks(j->sh, j->ctx))
		return; /* a table's message stays on ctx */
	/* ~1.5 ms for a new photo (its mipmaps). Where it fails, the render
	 * tries again and says why. */
	if (j->sh->rd && rx_render_set_garment(j->sh->rd, j->sh->photo) != RX_OK)
		rx_ctx_clear_error(rx_render_ctx(j->sh->rd));
}

static void frame_garment(void *arg)
{
	struct frame_job *j = arg;
	double t0 = rx_now_ms();

	if (j->g->prepared) {
		j->st = rx_tryon_garment_part(j->ctx, j->g, j->o, j->out);
	} else {
		j->out->mg_borrowed = 0;
		j->st = rx_map_garment_create_deferred(j->ctx, j->g, j->o, &j->out->mg);
		if (j->st == RX_OK) {
			j->sh->mg = j->out->mg;
			atomic_store_explicit(&j->sh->ready, 1, memory_order_release);
		}
	}
	if (j->st != RX_OK)
		return;
	j->out->stages_ms[RX_TRYON_SEGMENT_GARMENT] = rx_now_ms() - t0;
	if ((j->st = rx_map_register(j->ctx, j->ms, j->out->mg, j->method, j->o, &j->w)) == RX_OK)
		frame_tasks(j->sh, j->ctx);
}

static void frame_side(void *arg)
{
	struct frame_job *j = arg;

	if (j->out)
		frame_garment(j);
	else
		frame_scene(j);
}

enum rx_status rx_tryon_frame(struct rx_ctx *ctx, const struct rx_scene *s,
                              const struct rx_garment *g, enum rx_map_method method,
                              const struct rx_map_opts *o, struct rx_render *rd,
                              const struct rx_render_params *rp, struct rx_map_scene **ms,
                              struct rx_tryon *out, int *garment_failed)
{
	struct frame_job jobs[2];
	struct frame_shared sh = {
	        NULL, 0, 0, method == RX_MAP_ISOMETRIC ? 2 : 1, {{NULL, RX_OK}}, rd, &g->image};
	struct rx_ctx *wctx = NULL;
	const int threads = rx_ctx_threads(ctx);
	int saved, garment = 0;
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	if (garment_failed)
		*garment_failed = 0;
	if ((st = rx_map_scene_begin(ctx, s, o, ms)) != RX_OK)
		return st;
	/* The split needs a registration apart from the mesh: the splines have
	 * one (contours, or CPD of the masks for region and isometric). */
	if (threads < 2 || method == RX_MAP_CPD || method == RX_MAP_NRICP ||
	    rx_ctx_create(&wctx) != RX_OK) {
		if ((st = rx_map_scene_finish(ctx, *ms, s, o)) == RX_OK) {
			st = rx_tryon_garment(ctx, *ms, s, g, method, o, rd, rp, out);
			garment = 1;
		}
		goto done;
	}
	rx_ctx_set_threads(wctx, threads / 2);
	rx_ctx_set_simd(wctx, rx_ctx_simd(ctx)); /* supported: ctx runs it */
	saved = rx_ctx_set_threads(ctx, threads - threads / 2);
	jobs[0] = (struct frame_job){ctx, *ms, s, g, o, method, NULL, NULL, &sh, RX_OK};
	jobs[1] = (struct frame_job){wctx, *ms, s, g, o, method, out, NULL, &sh, RX_OK};
	rx_par_run(2, frame_side, jobs, sizeof(jobs[0]));
	rx_ctx_set_threads(ctx, saved);
	garment = jobs[0].st == RX_OK;
	if ((st = jobs[0].st) == RX_OK && (st = jobs[1].st) != RX_OK)
		rx_error(ctx, st, "%s", rx_ctx_errmsg(wctx));
	for (int k = 0; k < FRAME_TASKS && st == RX_OK; k++)
		if ((st = sh.task[k].st) != RX_OK && sh.task[k].by != ctx)
			rx_error(ctx, st, "%s", rx_ctx_errmsg(sh.task[k].by));
	if (st == RX_OK && (st = rx_map_pair_warped(ctx, *ms, out->mg, method, o, jobs[1].w,
	                                            &out->map)) == RX_OK) {
		out->stages_ms[RX_TRYON_REGISTER] = out->map.register_ms;
		out->stages_ms[RX_TRYON_TPS] = out->map.tps_ms;
		st = rx_tryon_render(rd, *ms, s, g, rp, out);
	}
	rx_map_warp_destroy(jobs[1].w);
done:
	rx_ctx_destroy(wctx);
	if (st != RX_OK) {
		rx_tryon_free(out);
		rx_map_scene_destroy(*ms);
		*ms = NULL;
		if (garment_failed)
			*garment_failed = garment;
	}
	return st;
}

void rx_tryon_free(struct rx_tryon *t)
{
	if (!t)
		return;
	rx_image_free(&t->image);
	rx_map_result_free(&t->map);
	if (!t->mg_borrowed)
		rx_map_garment_destroy(t->mg);
	memset(t, 0, sizeof(*t));
}
