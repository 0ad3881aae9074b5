/* A real flat photo as a synth garment (retex synth --photo, retex eval
 * --photo): the image read, the garment's mask from the garment
 * segmentation, as `retex run` would make it. */
#include <string.h>

#include "cli/cli.h"
#include "io/imageio.h"
#include "segment/segment.h"

enum rx_status rx_cli_photo_garment(struct rx_ctx *ctx, const char *file, enum rx_garment_type type,
                                    struct rx_garment *g)
{
	enum rx_status st;

	memset(g, 0, sizeof(*g));
	g->type = type;
	if ((st = rx_png_read(ctx, file, &g->image)) != RX_OK)
		return st;
	if (g->image.type != RX_PIX_U8 || g->image.channels != 3) {
		rx_garment_free(g);
		return rx_error(ctx, RX_ERR_FORMAT, "%s: an 8-bit RGB photo is needed", file);
	}
	if ((st = rx_segment_garment(ctx, g, NULL, &g->mask, NULL)) != RX_OK) {
		rx_ctx_prefix_error(ctx, "%s: ", file);
		rx_garment_free(g);
	}
	return st;
}
