/* Internal to retex eval (cmd_eval.c, cmd_eval_opts.c): its options. */
#ifndef RX_CLI_CMD_EVAL_H
#define RX_CLI_CMD_EVAL_H

#include "core/rx.h"
#include "synth/synth.h"
#include "pipeline/map.h"

#define MAX_SEEDS     10000
#define MAX_SETS      1024
#define MAX_TYPES     8
#define MAX_ROWS      (2 * MAX_TYPES * RX_MAP_N_METHODS) /* procedural and photo rows */
#define MAX_PHOTOS    64
#define MAX_MISS      20.0 /* a landmark no mapped pixel comes this near to is not reached */
#define DEFAULT_CHART "out/eval/landmarks.png"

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

/* The command line into *o (o->seeds allocated by the caller, MAX_SEEDS);
 * 0, or the usage error's exit code. The --photo file names are strdup'd
 * (the caller frees them). */
int rx_eval_parse(struct rx_ctx *ctx, int argc, char **argv, struct eval_opts *o);

#endif
