/* retex run's inputs as users have them (host/io/inputs.h): a scene from a
 * colour and a depth image, garments from photos with their type, beside
 * the bundle folders. Shared by cmd_run.c and run_inputs.c only. */
#ifndef RX_CLI_RUN_INPUTS_H
#define RX_CLI_RUN_INPUTS_H

#include "core/limits.h"
#include "io/inputs.h"

struct run_inputs {
	struct rx_capture_desc scene; /* --color, --depth, --ir, --mask, --intrinsics */
	const char *joints_file;      /* --joints FILE: scene.json's "joints" object */
	const char *garments[RX_RUN_MAX_GARMENTS];
	const char *types[RX_RUN_MAX_GARMENTS]; /* --type in effect for each garment */
	const char *last_type;                  /* the last --type given */
	int n_garments;
};

/* Option a with value v, if it is one of these (--color, --depth, --ir,
 * --mask, --intrinsics, --depth-unit, --joints, --type, --garment): 1 when
 * taken, 0 when not one of them, -1 (usage printed) when its value is bad. */
int rx_run_input_option(struct run_inputs *in, const char *a, const char *v);
/* 1 when the scene is given as images (--color or --depth). */
int rx_run_scene_from_images(const struct run_inputs *in);
/* The scene of the image options into *s (errors on ctx). */
enum rx_status rx_run_read_scene(struct rx_ctx *ctx, const struct run_inputs *in,
                                 struct rx_scene *s);
/* Garment k: a bundle folder, or a photo file with its --type. */
enum rx_status rx_run_read_garment(struct rx_ctx *ctx, const struct run_inputs *in, size_t k,
                                   struct rx_garment *g);

#endif
