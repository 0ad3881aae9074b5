/* A frame set of a recording or device as a scene bundle's contents. */
#include <string.h>

#include "io/oni.h"

enum rx_status rx_oni_scene(struct rx_ctx *ctx, struct rx_oni *o, long index,
                            const struct rx_intrinsics *override, struct rx_scene *out)
{
	struct rx_oni_frameset fs;
	const struct rx_image *d, *c;
	enum rx_status st;
	const char *reg;

	memset(out, 0, sizeof(*out));
	if ((st = rx_oni_read(ctx, o, index, &fs)) != RX_OK)
		return st;
	d = &fs.img[RX_ONI_DEPTH];
	c = &fs.img[RX_ONI_COLOR];
	rx_oni_registration(o, &reg);
	if (!c->data) {
		st = rx_error(ctx, RX_ERR_FORMAT, "no colour stream: a scene needs colour");
		goto out;
	}
	if (c->width != d->width || c->height != d->height) {
		st = rx_error(ctx, RX_ERR_UNSUPPORTED,
		              "colour %dx%d is not registered to depth %dx%d (%s)", c->width,
		              c->height, d->width, d->height, reg);
		goto out;
	}
	if (override) {
		out->intrinsics = *override;
	} else if ((st = rx_oni_intrinsics(ctx, o, &out->intrinsics)) != RX_OK) {
		goto out;
	}
	out->width = d->width;
	out->height = d->height;
	out->depth_unit_m = 0.001; /* OpenNI2's 1 mm depth format */
	out->depth = fs.img[RX_ONI_DEPTH];
	out->color = fs.img[RX_ONI_COLOR];
	/* IR of another size than depth (some cameras) cannot go in a scene. */
	if (fs.img[RX_ONI_IR].width == d->width && fs.img[RX_ONI_IR].height == d->height) {
		out->ir = fs.img[RX_ONI_IR];
		memset(&fs.img[RX_ONI_IR], 0, sizeof(fs.img[RX_ONI_IR]));
	}
	memset(&fs.img[RX_ONI_DEPTH], 0, sizeof(fs.img[RX_ONI_DEPTH]));
	memset(&fs.img[RX_ONI_COLOR], 0, sizeof(fs.img[RX_ONI_COLOR]));
out:
	rx_oni_frameset_free(&fs);
	if (st != RX_OK)
		rx_scene_free(out);
	return st;
}
