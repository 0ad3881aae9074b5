/* retex capture: one RGB-D frame set from an .oni recording or an OpenNI2
 * camera, written as a scene bundle (or, with --list, what the source has). */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "io/oni.h"

void rx_usage_capture(void)
{
	printf("usage: retex capture --oni FILE [--frame N] -o SCENEDIR [--intrinsics "
	       "FX,FY,CX,CY]\n"
	       "       retex capture --device URI|any -o SCENEDIR [--intrinsics FX,FY,CX,CY]\n"
	       "       retex capture (--oni FILE | --device URI|any) --list\n"
	       "\n"
	       "Reads frame set N (0-based; 0 by default) of an OpenNI2 recording, or the next\n"
	       "frame set of a camera through its OpenNI2 driver ('any' = the first one), and\n"
	       "writes it as a scene bundle (scene.json, color.png, depth.png, ir.png; depth in\n"
	       "millimetres). Colour must be registered to depth: the camera does it when its\n"
	       "driver can, a recording is taken as recorded. The depth intrinsics come from the\n"
	       "depth stream's field of view (principal point at the centre) unless given.\n"
	       "--list prints the streams, their modes, the frame count and registration.\n"
	       "See docs/capture.md.\n");
}

static int parse_intrinsics(const char *s, struct rx_intrinsics *k)
{
	double v[4];
	char buf[256], *p, *save = NULL;
	int n = 0;

	if (!s || strlen(s) >= sizeof(buf))
		return -1;
	strcpy(buf, s);
	for (p = strtok_r(buf, ",", &save); p; p = strtok_r(NULL, ",", &save)) {
		if (n == 4 || rx_cli_parse_double(p, &v[n]))
			return -1;
		n++;
	}
	if (n != 4 || !(v[0] > 0) || !(v[1] > 0))
		return -1;
	k->fx = v[0];
	k->fy = v[1];
	k->cx = v[2];
	k->cy = v[3];
	return 0;
}

static void list(struct rx_ctx *ctx, struct rx_oni *o, const char *name)
{
	struct rx_intrinsics k;
	const char *reg;

	printf("%s: %s", name, rx_oni_is_recording(o) ? "recording" : "device");
	if (rx_oni_is_recording(o))
		printf(", %ld frame sets (0..%ld)", rx_oni_frame_count(o),
		       rx_oni_frame_count(o) - 1);
	printf("\n");
	for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++) {
		const struct rx_oni_stream_info *in = rx_oni_stream(o, (enum rx_oni_sensor)s);
		if (!in->present) {
			printf("  %-5s none retex reads\n",
			       rx_oni_sensor_name((enum rx_oni_sensor)s));
			continue;
		}
		printf("  %-5s %dx%d @ %d fps, pixel format %d, field of view %.4f x %.4f rad\n",
		       rx_oni_sensor_name((enum rx_oni_sensor)s), in->mode.width, in->mode.height,
		       in->mode.fps, in->mode.pixel_format, in->hfov, in->vfov);
		for (int i = 0; i < in->n_modes; i++)
			printf("        mode %d: %dx%d @ %d fps, pixel format %d\n", i,
			       in->modes[i].width, in->modes[i].height, in->modes[i].fps,
			       in->modes[i].pixel_format);
	}
	rx_oni_registration(o, &reg);
	printf("  registration: %s\n", reg);
	if (rx_oni_intrinsics(ctx, o, &k) == RX_OK)
		printf("  depth intrinsics from the field of view: fx %.3f fy %.3f cx %.1f cy "
		       "%.1f\n",
		       k.fx, k.fy, k.cx, k.cy);
	else
		printf("  depth intrinsics: %s\n", rx_ctx_errmsg(ctx));
}

int rx_cmd_capture(struct rx_ctx *ctx, int argc, char **argv)
{
	const char *file = NULL, *device = NULL, *dir = NULL, *reg;
	struct rx_intrinsics k, *override = NULL;
	struct rx_scene scene = {0};
	struct rx_oni *o = NULL;
	long frame = -1;
	int do_list = 0;
	enum rx_status st;

	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		int used = 1;
		if (!strcmp(a, "--oni")) {
			if (!v || !*v)
				return rx_cli_usage_error("capture", "--oni takes a recording");
			file = v;
		} else if (!strcmp(a, "--device")) {
			if (!v || !*v)
				return rx_cli_usage_error("capture",
				                          "--device takes a URI or 'any'");
			device = v;
		} else if (!strcmp(a, "--frame")) {
			if (rx_cli_parse_long(v, 0, 2147483647L, &frame))
				return rx_cli_usage_error("capture",
				                          "--frame takes a frame index >= 0");
		} else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
			if (!v || !*v)
				return rx_cli_usage_error("capture", "-o takes an output folder");
			dir = v;
		} else if (!strcmp(a, "--intrinsics")) {
			if (parse_intrinsics(v, &k))
				return rx_cli_usage_error(
				        "capture", "--intrinsics takes FX,FY,CX,CY (FX, FY > 0)");
			override = &k;
		} else if (!strcmp(a, "--list")) {
			do_list = 1;
			used = 0;
		} else {
			return rx_cli_usage_error("capture", "unknown option '%s'", a);
		}
		i += used;
	}
	if (!file == !device)
		return rx_cli_usage_error("capture", "give one of --oni FILE and --device URI");
	if (device && frame >= 0)
		return rx_cli_usage_error("capture", "--frame is for recordings; a camera gives "
		                                     "its next frame");
	if (!dir && !do_list)
		return rx_cli_usage_error("capture", "-o SCENEDIR (or --list) is required");
	if (rx_cli_parse_only)
		return 0;

	st = rx_oni_open(ctx, file ? file : strcmp(device, "any") ? device : NULL, &o);
	if (st != RX_OK)
		return rx_cli_fail(ctx, st);
	if (do_list) {
		list(ctx, o, file ? file : device);
		rx_ctx_clear_error(ctx);
	}
	if (dir) {
		if (file && frame < 0)
			frame = 0;
		st = rx_oni_scene(ctx, o, file ? frame : -1, override, &scene);
		if (st == RX_OK)
			st = rx_scene_write(ctx, dir, &scene);
		if (st == RX_OK) {
			rx_oni_registration(o, &reg);
			printf("retex capture: %s", file ? file : device);
			if (file)
				printf(" frame %ld", frame);
			printf(" -> %s (%dx%d; %s; intrinsics %s: fx %.3f fy %.3f cx %.1f cy "
			       "%.1f)\n",
			       dir, scene.width, scene.height, reg,
			       override ? "given" : "from the field of view", scene.intrinsics.fx,
			       scene.intrinsics.fy, scene.intrinsics.cx, scene.intrinsics.cy);
		}
	}
	rx_scene_free(&scene);
	rx_oni_close(o);
	return st == RX_OK ? 0 : rx_cli_fail(ctx, st);
}
