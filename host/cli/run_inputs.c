/* retex run's inputs as users have them (run_inputs.h). */
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli/cli.h"
#include "cli/run_inputs.h"
#include "core/fs.h"

/* "fx,fy,cx,cy": four finite numbers (the scene check refuses fx, fy <= 0). */
static int parse_intrinsics(const char *v, struct rx_capture_desc *d)
{
	double k[4];
	char *end;
	const char *p = v;

	for (int i = 0; i < 4; i++) {
		k[i] = strtod(p, &end);
		if (end == p || (i < 3 && *end != ',') || (i == 3 && *end))
			return -1;
		p = end + 1;
	}
	d->has_intrinsics = 1;
	d->fx = k[0], d->fy = k[1], d->cx = k[2], d->cy = k[3];
	return 0;
}

int rx_run_input_option(struct run_inputs *in, const char *a, const char *v)
{
	struct rx_capture_desc *d = &in->scene;

	if (!strcmp(a, "--color"))
		d->color.path = v;
	else if (!strcmp(a, "--depth"))
		d->depth.path = v;
	else if (!strcmp(a, "--ir"))
		d->ir.path = v;
	else if (!strcmp(a, "--mask"))
		d->mask.path = v;
	else if (!strcmp(a, "--joints"))
		in->joints_file = v;
	else if (!strcmp(a, "--intrinsics")) {
		if (parse_intrinsics(v, d))
			return rx_cli_usage_error("run", "--intrinsics takes fx,fy,cx,cy (pixels)"),
			       -1;
	} else if (!strcmp(a, "--depth-unit")) {
		if (rx_cli_parse_double(v, &d->depth_unit_m) || !(d->depth_unit_m > 0))
			return rx_cli_usage_error("run",
			                          "--depth-unit takes metres per step (> 0)"),
			       -1;
	} else if (!strcmp(a, "--type"))
		in->last_type = v;
	else if (!strcmp(a, "--garment")) {
		if (in->n_garments >= RX_RUN_MAX_GARMENTS)
			return rx_cli_usage_error("run",
			                          "at most %d garments (RX_RUN_MAX_GARMENTS)",
			                          RX_RUN_MAX_GARMENTS),
			       -1;
		in->types[in->n_garments] = in->last_type;
		in->garments[in->n_garments++] = v;
	} else
		return 0;
	return 1;
}

int rx_run_scene_from_images(const struct run_inputs *in)
{
	return rx_blob_given(&in->scene.color) || rx_blob_given(&in->scene.depth);
}

enum rx_status rx_run_read_scene(struct rx_ctx *ctx, const struct run_inputs *in,
                                 struct rx_scene *s)
{
	struct rx_capture_desc d = in->scene;
	void *joints = NULL;
	size_t n = 0;
	enum rx_status st;

	if (in->joints_file &&
	    (st = rx_fs_read(ctx, in->joints_file, RX_JSON_MAX_BYTES, &joints, &n)) != RX_OK)
		return st;
	d.joints_json = joints;
	st = rx_scene_from_desc(ctx, &d, s);
	if (st != RX_OK && in->joints_file && strstr(rx_ctx_errmsg(ctx), "joints"))
		rx_ctx_prefix_error(ctx, "%s: ", in->joints_file);
	free(joints);
	return st;
}

enum rx_status rx_run_read_garment(struct rx_ctx *ctx, const struct run_inputs *in, size_t k,
                                   struct rx_garment *g)
{
	const char *path = in->garments[k];
	/* A --type after the last photo serves it too: --garment a.jpg --type tshirt. */
	const char *type = in->types[k] ? in->types[k] : in->last_type;
	struct rx_blob photo = {path, NULL, 0};
	enum rx_garment_type t;
	struct stat sb;
	enum rx_status st;

	if (stat(path, &sb) != 0 || S_ISDIR(sb.st_mode))
		return rx_garment_read(ctx, path, g); /* a bundle (or its error) */
	memset(g, 0, sizeof(*g));
	if (!type)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "a garment photo needs --type (tshirt, longsleeve, pants)");
	if ((st = rx_garment_type_parse(ctx, type, &t)) != RX_OK)
		return st;
	return rx_garment_from_photo(ctx, &photo, t, NULL, g);
}
