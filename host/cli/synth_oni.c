/* retex synth --oni: a short recording of a slowly swaying synthetic scene,
 * in the format OpenNI2 plays (host/io/oni.h). */
#include <stdio.h>

#include "cli/cli.h"
#include "io/oni.h"
#include "synth/synth.h"

enum rx_status rx_cli_synth_oni(struct rx_ctx *ctx, const struct rx_synth_params *base,
                                const char *path, long frames)
{
	struct rx_synth_params p = *base;
	struct rx_oni_stream_desc d[RX_ONI_SENSOR_COUNT];
	struct rx_oni_writer *w = NULL;
	struct rx_synth_out out = {0};
	enum rx_status st;
	double hfov, vfov;

	rx_oni_fov_from_intrinsics(p.width, p.height, &p.intrinsics, &hfov, &vfov);
	for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++) {
		struct rx_oni_stream_desc x = {
		        (enum rx_oni_sensor)s, p.width, p.height, 30, hfov, vfov};
		d[s] = x;
	}
	if ((st = rx_oni_writer_create(ctx, path, d, RX_ONI_SENSOR_COUNT, &w)) != RX_OK)
		return st;
	for (long f = 0; f < frames; f++) {
		const struct rx_image *im[RX_ONI_SENSOR_COUNT];
		p.frame = (int)f;
		if ((st = rx_synth_generate(ctx, &p, &out)) != RX_OK)
			goto out;
		im[RX_ONI_DEPTH] = &out.scene.depth;
		im[RX_ONI_COLOR] = &out.scene.color;
		im[RX_ONI_IR] = &out.scene.ir;
		st = rx_oni_writer_add(ctx, w, im);
		rx_synth_free(&out);
		if (st != RX_OK)
			goto out;
	}
	st = rx_oni_writer_finish(ctx, w);
out:
	rx_oni_writer_destroy(w);
	return st;
}
