/* retex eval: the paper's evaluation on our data. Scenes of each garment type
 * and seed are generated in memory (or read from --set folders), every
 * method maps the same scene part (made once per scene), and the errors
 * against the ground truth are pooled per garment type and method: Table 2
 * and the per-landmark chart of Figure 9 c/d. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cli/cli.h"
#include "cli/cmd_eval.h"
#include "core/fs.h"
#include "eval/table.h"
#include "synth/synth.h"
#include "pipeline/map.h"

void rx_usage_eval(void)
{
	struct rx_map_opts d; /* the defaults the help states are the ones used */

	rx_map_defaults(&d);
	printf("usage: retex eval [--garment-types T,T] [--seeds A-B] [--methods M,M] [options]\n"
	       "       retex eval --set DIR [--set DIR ...] [--methods M,M] [options]\n"
	       "\n"
	       "The paper's evaluation (Table 2, Figure 9 c/d) on synthetic scenes: for every\n"
	       "garment type and seed a scene, its flat garment and the ground truth are made in\n"
	       "memory as 'retex synth' makes them (or read from DIR/scene, DIR/garment,\n"
	       "DIR/truth with --set), the scene's part of the mapping is made once and every\n"
	       "method maps the garment onto it. Prints per garment type and method: scenes\n"
	       "measured and failed, landmarks reached of those visible, the mean and the mean\n"
	       "squared landmark distance (scene px), the dense error (mean distance of the\n"
	       "garment coordinates, garment px) and the share of mapped pixels inside the flat\n"
	       "garment, delivered and (raw) before the splines' projection onto it. A landmark\n"
	       "counts as reached when a mapped pixel lands within 20 garment px of it. A scene\n"
	       "where a method fails is counted and reported (stderr, JSON \"failures\"); a\n"
	       "method that is not built is skipped with a warning. Writes the\n"
	       "per-landmark mean error chart (one panel per garment type, 960 x 400 px each).\n"
	       "\n"
	       "options:\n"
	       "  --garment-types T,T    tshirt, longsleeve, pants (tshirt,longsleeve)\n"
	       "  --seeds LIST           seeds: A-B, N or a comma list of them (1-20)\n"
	       "  --methods M,M          geodesic, euclidean, cpd, nricp, region, isometric (= "
	       "default)\n"
	       "                         (all five)\n"
	       "  --photo FILE:TYPE[:L]  also a real flat photo worn by the synthetic body, with\n"
	       "                         each seed, its sleeves laid as L (repeatable; rows\n"
	       "                         'TYPE photo'; 'retex synth --photo')\n"
	       "  --layout L, --pose P   the generated scenes' flat sleeves and worn pose, as\n"
	       "                         'retex synth' takes them (classic, classic)\n"
	       "  --set DIR              an existing scene/garment/truth triple (repeatable;\n"
	       "                         replaces --garment-types and --seeds)\n"
	       "  --json                 print {\"results\": [{\"garment_type\", \"method\", "
	       "\"scenes\",\n"
	       "                         \"landmark_mean_px\", \"landmark_mse_px2\", "
	       "\"dense_err_px\",\n"
	       "                         ...}], \"skipped\", \"failures\", \"chart\"} instead of "
	       "the table\n"
	       "  --chart FILE           the chart's PNG (" DEFAULT_CHART ")\n"
	       "  --device cpu|opencl    geodesic fields and spline (cpu)\n"
	       "  --lambda X             spline regulariser, relative (%g; docs/tps.md)\n"
	       "  --stop-delta D         registration's stopping rule, as `retex register`\n"
	       "                         takes it (%g)\n"
	       "  --reg-points N         contour points in the registration (%d)\n"
	       "  --segment              GrabCut masks instead of the bundles' given masks\n"
	       "\n"
	       "exit codes: 0 done (even with failed scenes: they are in the table), 1 no method\n"
	       "gave a result, 2 bad usage or unreadable --set input.\n",
	       d.lambda_rel, d.reg.stop_delta, d.reg_points);
}

/* One scene with its garment and truth, generated or read. */
struct eval_case {
	struct rx_synth_out syn; /* generated: owns all three */
	struct rx_scene scene;   /* read (--set) */
	struct rx_garment garment;
	struct rx_truth truth;
	const struct rx_scene *s;
	const struct rx_garment *g;
	const struct rx_truth *t;
	char label[4200];
	const char *type;
};

static enum rx_status case_load(struct rx_ctx *ctx, const struct eval_opts *o, size_t k,
                                struct eval_case *c)
{
	enum rx_status st;
	char p[4096];

	memset(c, 0, sizeof(*c));
	if (o->n_sets) {
		const char *dir = o->sets[k];
		snprintf(c->label, sizeof(c->label), "%s", dir);
		if ((st = rx_fs_join(ctx, p, sizeof(p), dir, "scene")) != RX_OK ||
		    (st = rx_scene_read(ctx, p, &c->scene)) != RX_OK ||
		    (st = rx_fs_join(ctx, p, sizeof(p), dir, "garment")) != RX_OK ||
		    (st = rx_garment_read(ctx, p, &c->garment)) != RX_OK ||
		    (st = rx_fs_join(ctx, p, sizeof(p), dir, "truth")) != RX_OK ||
		    (st = rx_truth_read(ctx, p, c->scene.width, c->scene.height, &c->truth)) !=
		            RX_OK)
			return st;
		c->s = &c->scene;
		c->g = &c->garment;
		c->t = &c->truth;
		c->type = rx_garment_type_name(c->garment.type != RX_GARMENT_NONE
		                                       ? c->garment.type
		                                       : c->scene.garment_type);
		if (!c->type[0])
			c->type = "untyped";
	} else if (k >= (size_t)o->n_types * o->n_seeds) {
		/* A photo worn: the row is the type's photo row. */
		static const char *const rows[] = {"", "tshirt photo", "longsleeve photo",
		                                   "pants photo"};
		size_t q = k - (size_t)o->n_types * o->n_seeds;
		const char *file = o->photos[q / o->n_seeds].file, *base = strrchr(file, '/');
		struct rx_synth_params sp;
		long seed = o->seeds[q % o->n_seeds];
		enum rx_garment_type type = o->photos[q / o->n_seeds].type;
		c->type = rows[type];
		snprintf(c->label, sizeof(c->label), "%s seed %ld", base ? base + 1 : file, seed);
		if ((st = rx_cli_photo_garment(ctx, file, type, &c->garment)) != RX_OK)
			return st;
		rx_synth_defaults(&sp, type, (uint64_t)seed);
		sp.layout = o->photos[q / o->n_seeds].layout;
		sp.pose = o->pose;
		sp.photo = &c->garment;
		if ((st = rx_synth_generate(ctx, &sp, &c->syn)) != RX_OK)
			return st;
		c->s = &c->syn.scene;
		c->g = &c->syn.garment;
		c->t = &c->syn.truth;
	} else {
		struct rx_synth_params sp;
		enum rx_garment_type type = o->types[k / o->n_seeds];
		long seed = o->seeds[k % o->n_seeds];
		c->type = rx_garment_type_name(type);
		snprintf(c->label, sizeof(c->label), "%s seed %ld", c->type, seed);
		rx_synth_defaults(&sp, type, (uint64_t)seed);
		sp.layout = o->layout;
		sp.pose = o->pose;
		if ((st = rx_synth_generate(ctx, &sp, &c->syn)) != RX_OK)
			return st;
		c->s = &c->syn.scene;
		c->g = &c->syn.garment;
		c->t = &c->syn.truth;
	}
	return RX_OK;
}

static void case_free(struct eval_case *c)
{
	rx_synth_free(&c->syn);
	rx_scene_free(&c->scene);
	rx_garment_free(&c->garment);
	rx_truth_free(&c->truth);
}

struct eval_state {
	struct rx_eval_row rows[MAX_ROWS];
	size_t n_rows;
	char unavailable[RX_MAP_N_METHODS][256];
	cJSON *failures, *per_scene;
	int json_lost; /* a node of them was not made (out of memory) */
	int tty, progress_shown;
};

static struct rx_eval_row *row_of(struct eval_state *e, const char *type, enum rx_map_method m)
{
	const char *name = rx_map_method_name(m);

	for (size_t i = 0; i < e->n_rows; i++)
		if (!strcmp(e->rows[i].garment_type, type) && !strcmp(e->rows[i].method, name))
			return &e->rows[i];
	if (e->n_rows == MAX_ROWS)
		return NULL;
	rx_eval_row_init(&e->rows[e->n_rows], type, name);
	return &e->rows[e->n_rows++];
}

/* A line on stderr, after ending a progress line if one is showing. */
__attribute__((format(printf, 2, 3))) static void note(struct eval_state *e, const char *fmt, ...)
{
	va_list ap;

	if (e->progress_shown)
		fputc('\n', stderr);
	e->progress_shown = 0;
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
}

/* Records method m failing on case c with message msg. */
/* Each landmark's error, null where it was not visible or not reached: which part of a
 * garment a method gets wrong is what the mean hides. */
static void add_landmark_errs(cJSON *ps, const struct rx_eval_landmarks *lm, size_t n)
{
	cJSON *a = cJSON_AddArrayToObject(ps, "landmark_err_px");

	for (size_t i = 0; a && i < n && i < RX_LANDMARKS_MAX; i++)
		cJSON_AddItemToArray(a, isnan(lm->err[i]) ? cJSON_CreateNull()
		                                          : cJSON_CreateNumber(lm->err[i]));
}

static void fail(struct eval_state *e, struct rx_eval_row *row, const struct eval_case *c,
                 enum rx_map_method m, const char *msg)
{
	const unsigned long fails = rx_json_alloc_failures();
	cJSON *f = cJSON_CreateObject();

	row->failed++;
	note(e, "retex eval: warning: %s: %s failed: %s\n", c->label, rx_map_method_name(m), msg);
	if (f) {
		cJSON_AddStringToObject(f, "garment_type", row->garment_type);
		cJSON_AddStringToObject(f, "method", row->method);
		cJSON_AddStringToObject(f, "scene", c->label);
		cJSON_AddStringToObject(f, "error", msg);
		cJSON_AddItemToArray(e->failures, f);
	}
	e->json_lost |= rx_json_alloc_failures() != fails;
}

/* Every method on one case; the scene's part made once. */
static void eval_case(struct rx_ctx *ctx, const struct eval_opts *o, struct eval_state *e,
                      const struct eval_case *c)
{
	struct rx_map_scene *ms = NULL;
	struct rx_map_garment *mg = NULL;
	char scene_msg[1024] = "";
	enum rx_status st;

	st = rx_map_scene_create(ctx, c->s, &o->map, &ms);
	if (st == RX_OK)
		st = rx_map_garment_create(ctx, c->g, &o->map, &mg);
	if (st != RX_OK) /* every method fails on this scene, for this reason */
		snprintf(scene_msg, sizeof(scene_msg), "%s", rx_ctx_errmsg(ctx));
	for (int k = 0; k < o->n_methods; k++) {
		enum rx_map_method m = o->methods[k];
		struct rx_eval_row *row = row_of(e, c->type, m);
		struct rx_map_result r = {0};
		struct rx_eval_landmarks lm;
		double dense;
		size_t nd;
		enum rx_status sm = st;
		if (!row || e->unavailable[m][0])
			continue;
		if (sm == RX_OK)
			sm = rx_map_pair(ctx, ms, mg, m, &o->map, &r);
		if (sm == RX_ERR_NOT_IMPLEMENTED) {
			snprintf(e->unavailable[m], sizeof(e->unavailable[m]), "%s",
			         rx_ctx_errmsg(ctx));
			note(e, "retex eval: warning: method %s skipped: %s\n",
			     rx_map_method_name(m), e->unavailable[m]);
			rx_ctx_clear_error(ctx);
			continue;
		}
		if (sm == RX_OK &&
		    (sm = rx_eval_landmarks(ctx, &r.mapping, c->g, c->t, MAX_MISS, &lm)) == RX_OK)
			sm = rx_eval_dense(ctx, &r.mapping, c->t, &dense, &nd);
		if (sm == RX_OK) {
			double inside = rx_eval_inside(&r.mapping, rx_map_garment_mask(mg));
			const unsigned long fails = rx_json_alloc_failures();
			cJSON *ps = cJSON_CreateObject();
			rx_eval_row_add(row, &lm, c->g->n_landmarks, rx_eval_visible(c->g, c->t),
			                dense, nd, inside, r.inside_raw);
			if (ps) {
				cJSON_AddStringToObject(ps, "scene", c->label);
				cJSON_AddStringToObject(ps, "garment_type", row->garment_type);
				cJSON_AddStringToObject(ps, "method", row->method);
				cJSON_AddNumberToObject(ps, "landmarks", (double)lm.n);
				cJSON_AddNumberToObject(ps, "landmark_mean_px", lm.mean_px);
				add_landmark_errs(ps, &lm, c->g->n_landmarks);
				cJSON_AddNumberToObject(ps, "dense_err_px", dense);
				cJSON_AddNumberToObject(ps, "inside_fraction", inside);
				cJSON_AddNumberToObject(ps, "inside_raw", r.inside_raw);
				cJSON_AddItemToArray(e->per_scene, ps);
			}
			e->json_lost |= rx_json_alloc_failures() != fails;
		} else
			fail(e, row, c, m, st != RX_OK ? scene_msg : rx_ctx_errmsg(ctx));
		if (st == RX_OK)
			rx_ctx_clear_error(ctx);
		rx_map_result_free(&r);
	}
	rx_map_garment_destroy(mg);
	rx_map_scene_destroy(ms);
	rx_ctx_clear_error(ctx);
}

static int finish(struct rx_ctx *ctx, const struct eval_opts *o, struct eval_state *e)
{
	size_t measured = 0;
	enum rx_status st;

	for (size_t i = 0; i < e->n_rows; i++) {
		enum rx_map_method m;
		if (!rx_map_method_parse(e->rows[i].method, &m) && e->unavailable[m][0])
			snprintf(e->rows[i].unavailable, sizeof(e->rows[i].unavailable), "%s",
			         e->unavailable[m]);
		measured += e->rows[i].unavailable[0] ? 0 : e->rows[i].scenes;
	}
	if (!measured)
		return rx_cli_fail(ctx, rx_error(ctx, RX_ERR_INTERNAL,
		                                 "eval: no method gave a result on any scene "
		                                 "(see the warnings above)"));
	if ((st = rx_eval_chart_write(ctx, o->chart, e->rows, e->n_rows)) != RX_OK)
		return rx_cli_fail(ctx, st);
	if (o->json) {
		const unsigned long fails = rx_json_alloc_failures();
		cJSON *root = rx_eval_table_json(e->rows, e->n_rows);
		char *text = NULL;
		if (root && !e->json_lost) {
			cJSON_AddItemReferenceToObject(root, "failures", e->failures);
			cJSON_AddItemReferenceToObject(root, "per_scene", e->per_scene);
			cJSON_AddStringToObject(root, "chart", o->chart);
			if (rx_json_alloc_failures() == fails)
				text = cJSON_PrintUnformatted(root);
		}
		cJSON_Delete(root);
		if (!text)
			return rx_cli_fail(ctx, rx_error(ctx, RX_ERR_NOMEM, "eval: out of memory"));
		printf("%s\n", text);
		free(text);
	} else {
		rx_eval_table_print(stdout, e->rows, e->n_rows);
		printf("retex eval: per-landmark chart -> %s\n", o->chart);
	}
	return 0;
}

int rx_cmd_eval(struct rx_ctx *ctx, int argc, char **argv)
{
	struct eval_opts o;
	struct eval_state *e = NULL;
	size_t n_cases;
	int rc;

	memset(&o, 0, sizeof(o));
	o.seeds = rx_alloc_array(MAX_SEEDS, sizeof(*o.seeds));
	e = rx_alloc_array(1, sizeof(*e));
	if (!o.seeds || !e || !(e->failures = cJSON_CreateArray()) ||
	    !(e->per_scene = cJSON_CreateArray())) {
		rc = rx_cli_fail(ctx, rx_error(ctx, RX_ERR_NOMEM, "eval: out of memory"));
		goto out;
	}
	if ((rc = rx_eval_parse(ctx, argc, argv, &o)) != 0 || rx_cli_parse_only)
		goto out;
	e->tty = isatty(fileno(stderr));
	n_cases =
	        o.n_sets ? (size_t)o.n_sets : ((size_t)o.n_types + (size_t)o.n_photos) * o.n_seeds;
	/* rows in the order asked for, so the table reads type by type */
	for (int t = 0; !o.n_sets && t < o.n_types; t++)
		for (int k = 0; k < o.n_methods; k++)
			row_of(e, rx_garment_type_name(o.types[t]), o.methods[k]);
	for (size_t k = 0; k < n_cases; k++) {
		struct eval_case c;
		enum rx_status st = case_load(ctx, &o, k, &c);
		if (e->tty) {
			fprintf(stderr, "\rretex eval: scene %zu of %zu (%s)\033[K", k + 1, n_cases,
			        c.label);
			e->progress_shown = 1;
		}
		if (st != RX_OK && o.n_sets) {
			/* unreadable input is the user's to fix: stop, one line */
			if (e->progress_shown)
				fputc('\n', stderr);
			case_free(&c);
			rc = rx_cli_fail(ctx, st);
			goto out;
		}
		if (st != RX_OK) {
			char msg[1024];
			snprintf(msg, sizeof(msg), "%s", rx_ctx_errmsg(ctx));
			rx_ctx_clear_error(ctx);
			for (int m = 0; m < o.n_methods; m++) {
				struct rx_eval_row *row = row_of(e, c.type, o.methods[m]);
				if (row)
					fail(e, row, &c, o.methods[m], msg);
			}
		} else {
			eval_case(ctx, &o, e, &c);
		}
		case_free(&c);
	}
	if (e->progress_shown)
		fputc('\n', stderr);
	e->progress_shown = 0;
	rc = finish(ctx, &o, e);
out:
	if (e) {
		cJSON_Delete(e->failures);
		cJSON_Delete(e->per_scene);
	}
	free(e);
	free(o.seeds);
	for (int i = 0; i < o.n_photos; i++)
		free((char *)o.photos[i].file);
	return rc;
}
