/* retex eval: the paper's evaluation on our data. Scenes of each garment type
 * and seed are generated in memory (or read from --set folders), every
 * method maps the same scene part (made once per scene), and the errors
 * against the ground truth are pooled per garment type and method: Table 2
 * and the per-landmark chart of Figure 9 c/d. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "cli/cli.h"
#include "core/fs.h"
#include "eval/table.h"
#include "synth/synth.h"
#include "tps/map.h"

#define MAX_SEEDS     10000
#define MAX_SETS      1024
#define MAX_TYPES     8
#define MAX_ROWS      (2 * MAX_TYPES * RX_MAP_N_METHODS) /* procedural and photo rows */
#define MAX_PHOTOS    64
#define MAX_MISS      20.0 /* a landmark no mapped pixel comes this near to is not reached */
#define DEFAULT_CHART "out/eval/landmarks.png"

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
	       "  --methods M,M          geodesic, euclidean, cpd, nricp, region (= default)\n"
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

struct eval_opts {
	enum rx_garment_type types[MAX_TYPES];
	int n_types, json, types_given, seeds_given;
	long *seeds;
	size_t n_seeds;
	enum rx_map_method methods[RX_MAP_N_METHODS];
	int n_methods;
	const char *sets[MAX_SETS];
	int n_sets;
	const char *chart;
	enum rx_synth_layout layout; /* of the generated scenes */
	struct {
		const char *file;
		enum rx_garment_type type;
		enum rx_synth_layout layout;
	} photos[MAX_PHOTOS]; /* --photo FILE:TYPE[:LAYOUT], each worn with every seed */
	int n_photos;
	enum rx_synth_pose pose;
	struct rx_map_opts map;
};

/* "A-B", "N" or a comma list of them. */
static int parse_seeds(const char *v, struct eval_opts *o)
{
	char buf[4096], *save = NULL;

	if (strlen(v) >= sizeof(buf))
		return -1;
	snprintf(buf, sizeof(buf), "%s", v);
	o->n_seeds = 0;
	for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
		char *dash = strchr(tok + 1, '-');
		long a, b;
		if (dash)
			*dash = 0;
		if (rx_cli_parse_long(tok, 0, 2147483647L, &a) ||
		    rx_cli_parse_long(dash ? dash + 1 : tok, 0, 2147483647L, &b) || b < a ||
		    (size_t)(b - a) >= MAX_SEEDS - o->n_seeds)
			return -1;
		for (long s = a; s <= b; s++)
			o->seeds[o->n_seeds++] = s;
	}
	return o->n_seeds ? 0 : -1;
}

static int parse_types(struct rx_ctx *ctx, const char *v, struct eval_opts *o)
{
	char buf[1024], *save = NULL;

	snprintf(buf, sizeof(buf), "%s", v);
	o->n_types = 0;
	for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
		enum rx_garment_type t;
		if (rx_garment_type_parse(ctx, tok, &t) != RX_OK || t == RX_GARMENT_NONE ||
		    o->n_types == MAX_TYPES) {
			rx_ctx_clear_error(ctx);
			return -1;
		}
		o->types[o->n_types++] = t;
	}
	return o->n_types ? 0 : -1;
}

static int parse_methods(const char *v, struct eval_opts *o)
{
	char buf[1024], *save = NULL;

	snprintf(buf, sizeof(buf), "%s", v);
	o->n_methods = 0;
	for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
		enum rx_map_method m;
		int dup = 0;
		if (rx_map_method_parse(tok, &m))
			return -1;
		for (int k = 0; k < o->n_methods; k++)
			dup |= o->methods[k] == m;
		if (!dup)
			o->methods[o->n_methods++] = m;
	}
	return o->n_methods ? 0 : -1;
}

/* FILE:TYPE[:LAYOUT]; the file name may hold ':' itself (the type is found
 * from the end). */
static int parse_photo(struct rx_ctx *ctx, const char *v, struct eval_opts *o)
{
	const char *c1 = strrchr(v, ':'), *c2;
	char tname[32];
	enum rx_garment_type t;
	enum rx_synth_layout l = RX_SYNTH_LAYOUT_CLASSIC;

	if (!c1 || c1 == v)
		return -1;
	if (!rx_synth_layout_parse(c1 + 1, &l)) {
		for (c2 = c1 - 1; c2 > v && *c2 != ':'; c2--)
			;
		if (c2 == v)
			return -1;
		snprintf(tname, sizeof(tname), "%.*s", (int)(c1 - c2 - 1), c2 + 1);
		c1 = c2;
	} else {
		snprintf(tname, sizeof(tname), "%s", c1 + 1);
	}
	if (rx_garment_type_parse(ctx, tname, &t) != RX_OK) {
		rx_ctx_clear_error(ctx);
		return -1;
	}
	o->photos[o->n_photos].file = strndup(v, (size_t)(c1 - v));
	if (!o->photos[o->n_photos].file)
		return -1;
	o->photos[o->n_photos].type = t;
	o->photos[o->n_photos].layout = l;
	o->n_photos++;
	return 0;
}

static int is_dir(const char *dir, const char *sub)
{
	char p[4096];
	struct stat sb;

	snprintf(p, sizeof(p), "%s/%s", dir, sub);
	return stat(p, &sb) == 0 && S_ISDIR(sb.st_mode);
}

static int parse(struct rx_ctx *ctx, int argc, char **argv, struct eval_opts *o)
{
	o->types[0] = RX_GARMENT_TSHIRT;
	o->types[1] = RX_GARMENT_LONGSLEEVE;
	o->n_types = 2;
	for (int m = 0; m < RX_MAP_N_METHODS; m++)
		o->methods[o->n_methods++] = (enum rx_map_method)m;
	o->chart = DEFAULT_CHART;
	rx_map_defaults(&o->map);
	parse_seeds("1-20", o);
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (!strcmp(a, "--json")) {
			o->json = 1;
			continue;
		}
		if (!strcmp(a, "--segment")) {
			o->map.use_given_mask = 0;
			continue;
		}
		if (!v)
			return rx_cli_usage_error("eval", "%s needs a value", a);
		i++;
		if (!strcmp(a, "--garment-types")) {
			o->types_given = 1;
			if (parse_types(ctx, v, o))
				return rx_cli_usage_error(
				        "eval",
				        "--garment-types takes a comma list of tshirt, "
				        "longsleeve, pants, not '%s'",
				        v);
		} else if (!strcmp(a, "--seeds")) {
			o->seeds_given = 1;
			if (parse_seeds(v, o))
				return rx_cli_usage_error(
				        "eval",
				        "--seeds takes A-B, N or a comma list of "
				        "them (0 <= A <= B, %d at most), not '%s'",
				        MAX_SEEDS, v);
		} else if (!strcmp(a, "--methods")) {
			if (parse_methods(v, o))
				return rx_cli_usage_error(
				        "eval",
				        "--methods takes a comma list of geodesic, "
				        "euclidean, cpd, nricp, region, default, not '%s'",
				        v);
		} else if (!strcmp(a, "--set")) {
			if (o->n_sets == MAX_SETS)
				return rx_cli_usage_error("eval", "at most %d --set", MAX_SETS);
			if (!is_dir(v, "scene") || !is_dir(v, "garment") || !is_dir(v, "truth"))
				return rx_cli_usage_error(
				        "eval",
				        "--set %s: needs the folders scene, garment "
				        "and truth inside (as 'retex synth' writes)",
				        v);
			o->sets[o->n_sets++] = v;
		} else if (!strcmp(a, "--photo")) {
			if (o->n_photos == MAX_PHOTOS || parse_photo(ctx, v, o))
				return rx_cli_usage_error("eval",
				                          "--photo takes FILE:TYPE[:LAYOUT] (TYPE "
				                          "tshirt, longsleeve or "
				                          "pants; LAYOUT as 'retex synth "
				                          "--layout'; %d at most), not '%s'",
				                          MAX_PHOTOS, v);
		} else if (!strcmp(a, "--layout") || !strcmp(a, "--pose")) {
			if (a[2] == 'l' ? rx_synth_layout_parse(v, &o->layout)
			                : rx_synth_pose_parse(v, &o->pose))
				return rx_cli_usage_error(
				        "eval", "%s: as 'retex synth' takes it, not '%s'", a, v);
		} else if (!strcmp(a, "--chart")) {
			o->chart = v;
		} else if (!strcmp(a, "--lambda")) {
			if (rx_cli_parse_double(v, &o->map.lambda_rel))
				return rx_cli_usage_error("eval",
				                          "--lambda takes a number, not '%s'", v);
		} else if (!strcmp(a, "--stop-delta")) {
			if (rx_cli_parse_double(v, &o->map.reg.stop_delta) ||
			    !(o->map.reg.stop_delta >= 0 && o->map.reg.stop_delta < 1))
				return rx_cli_usage_error(
				        "eval", "--stop-delta takes a number in [0, 1), not '%s'",
				        v);
		} else if (!strcmp(a, "--reg-points")) {
			long k;
			if (rx_cli_parse_long(v, RX_REGISTER_MIN_POINTS, 2000, &k))
				return rx_cli_usage_error("eval",
				                          "--reg-points takes %d..2000, not '%s'",
				                          RX_REGISTER_MIN_POINTS, v);
			o->map.reg_points = (int)k;
		} else if (!strcmp(a, "--device") && !strcmp(v, "cpu")) {
			o->map.impl = RX_IMPL_CPU;
		} else if (!strcmp(a, "--device") && !strcmp(v, "opencl")) {
			o->map.impl = RX_IMPL_OPENCL;
		} else {
			return rx_cli_usage_error("eval", "bad option or value: %s %s", a, v);
		}
	}
	if (o->n_sets && o->n_photos)
		return rx_cli_usage_error("eval", "--set and --photo do not mix");
	if (o->n_sets && (o->types_given || o->seeds_given))
		return rx_cli_usage_error("eval",
		                          "--set replaces --garment-types and --seeds: give one or "
		                          "the other");
	return 0;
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
	if ((rc = parse(ctx, argc, argv, &o)) != 0 || rx_cli_parse_only)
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
