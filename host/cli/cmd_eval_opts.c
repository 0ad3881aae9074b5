/* retex eval's command line (cmd_eval.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/cli.h"
#include "core/registry.h"
#include "cli/cmd_eval.h"
#include "register/register.h"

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

int rx_eval_parse(struct rx_ctx *ctx, int argc, char **argv, struct eval_opts *o)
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
				        "euclidean, cpd, nricp, region, isometric, default, not "
				        "'%s'",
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
		} else if (!strcmp(a, "--device")) {
			/* The compute path: geodesic fields and spline alike. */
			const struct rx_impl_entry *e;
			if (rx_cli_impl("eval", a, &rx_tps_registry, v, &e))
				return 2;
			o->map.impl = (enum rx_impl)e->impl;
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
