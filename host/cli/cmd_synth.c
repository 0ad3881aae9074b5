/* retex synth: write a synthetic scene, garment and ground truth. */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "synth/synth.h"

void rx_usage_synth(void)
{
	printf("usage: retex synth --garment tshirt|longsleeve|pants --seed N -o DIR [options]\n"
	       "       retex synth ... --oni FILE [--frames N] [-o DIR]\n"
	       "\n"
	       "Writes DIR/scene (scene.json, color.png, depth.png, ir.png, mask.png), "
	       "DIR/garment\n"
	       "(garment.json, image.png, mask.png) and DIR/truth (truth.json, uv.pfm): a person\n"
	       "facing a Kinect v2 wearing the garment, and where every garment pixel and "
	       "landmark\n"
	       "lands. The same seed and options give the same bytes.\n"
	       "\n"
	       "options (default: drawn from the seed in the range shown):\n"
	       "  --distance M         camera to body front in metres (1.4-2.2)\n"
	       "  --arm-angle DEG      arms from straight down (12-40)\n"
	       "  --layout L           the photo's sleeves: classic (35/58 deg below horizontal),\n"
	       "                       along (down the torso, touching it), beside (hanging\n"
	       "                       3-8 deg off it), spread (5-25 deg), seeded (one of the\n"
	       "                       three, from the seed) (classic)\n"
	       "  --pose P             classic; varied: arms 5-60 deg, elbows bent 0-45 deg;\n"
	       "                       turned: varied and the person turned -25..25 deg about\n"
	       "                       the vertical (classic)\n"
	       "  --photo FILE         a real flat photo (RGB PNG or JPEG) as the garment, of\n"
	       "                       --garment's type: its mask from the garment segmentation;\n"
	       "                       give --layout as its sleeves lie (docs/synth.md)\n"
	       "  --person-height M    height of the person (1.60-1.90)\n"
	       "  --folds X            fold amplitude scale, 0 = no folds (1)\n"
	       "  --noise X            sensor noise scale, 0 = ideal sensor (1)\n"
	       "  --size WxH           depth frame size; intrinsics scale with it (512x424)\n"
	       "  --garment-size PX    long side of the garment photo (800)\n"
	       "  --supersample N      colour samples per pixel side (3)\n"
	       "  --other-texture      the worn garment wears a different texture than the "
	       "photo\n"
	       "  --oni FILE           also (or, without -o, only) write an OpenNI2 recording of "
	       "the\n"
	       "                       scene swaying slowly: depth, colour, IR at 30 fps\n"
	       "  --frames N           frames in the recording, 1..1000 (10)\n");
}

static int parse_size(const char *s, int *w, int *h)
{
	long a, b;
	char buf[64];
	char *x;

	if (!s || strlen(s) >= sizeof(buf))
		return -1;
	strcpy(buf, s);
	x = strchr(buf, 'x');
	if (!x)
		return -1;
	*x = '\0';
	if (rx_cli_parse_long(buf, 64, 4096, &a) || rx_cli_parse_long(x + 1, 64, 4096, &b))
		return -1;
	*w = (int)a;
	*h = (int)b;
	return 0;
}

int rx_cmd_synth(struct rx_ctx *ctx, int argc, char **argv)
{
	struct rx_synth_params p;
	struct rx_synth_out out;
	enum rx_garment_type type = RX_GARMENT_NONE;
	const char *dir = NULL, *oni = NULL, *photo = NULL;
	struct rx_garment pg = {0};
	long seed = -1, n, frames = 10;
	enum rx_status st;
	double t0;

	rx_synth_defaults(&p, RX_GARMENT_TSHIRT, 0);
	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		int used = 1;
		if (!strcmp(a, "--garment")) {
			if (!v || rx_garment_type_parse(ctx, v, &type) != RX_OK)
				return rx_cli_usage_error(
				        "synth", "--garment takes tshirt, longsleeve or pants");
		} else if (!strcmp(a, "--seed")) {
			if (rx_cli_parse_long(v, 0, 2147483647L, &seed))
				return rx_cli_usage_error(
				        "synth", "--seed takes a whole number 0..2147483647");
		} else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
			if (!v || !*v)
				return rx_cli_usage_error("synth", "-o takes an output folder");
			dir = v;
		} else if (!strcmp(a, "--distance")) {
			if (rx_cli_parse_double(v, &p.distance_m))
				return rx_cli_usage_error("synth", "--distance takes metres");
		} else if (!strcmp(a, "--arm-angle")) {
			if (rx_cli_parse_double(v, &p.arm_angle_deg))
				return rx_cli_usage_error("synth", "--arm-angle takes degrees");
		} else if (!strcmp(a, "--photo")) {
			if (!v || !*v)
				return rx_cli_usage_error("synth", "--photo takes an image file");
			photo = v;
		} else if (!strcmp(a, "--layout")) {
			if (rx_synth_layout_parse(v, &p.layout))
				return rx_cli_usage_error(
				        "synth",
				        "--layout takes classic, along, beside, spread or seeded");
		} else if (!strcmp(a, "--pose")) {
			if (rx_synth_pose_parse(v, &p.pose))
				return rx_cli_usage_error("synth",
				                          "--pose takes classic or varied");
		} else if (!strcmp(a, "--person-height")) {
			if (rx_cli_parse_double(v, &p.height_m))
				return rx_cli_usage_error("synth", "--person-height takes metres");
		} else if (!strcmp(a, "--folds")) {
			if (rx_cli_parse_double(v, &p.fold_scale))
				return rx_cli_usage_error("synth", "--folds takes a number");
		} else if (!strcmp(a, "--noise")) {
			if (rx_cli_parse_double(v, &p.noise_scale))
				return rx_cli_usage_error("synth", "--noise takes a number");
		} else if (!strcmp(a, "--size")) {
			int w, h;
			if (parse_size(v, &w, &h))
				return rx_cli_usage_error("synth",
				                          "--size takes WxH, each 64..4096");
			p.intrinsics.fx *= (double)w / p.width;
			p.intrinsics.cx = (p.intrinsics.cx + 0.5) * w / p.width - 0.5;
			p.intrinsics.fy *= (double)h / p.height;
			p.intrinsics.cy = (p.intrinsics.cy + 0.5) * h / p.height - 0.5;
			p.width = w;
			p.height = h;
		} else if (!strcmp(a, "--garment-size")) {
			if (rx_cli_parse_long(v, 128, 8192, &n))
				return rx_cli_usage_error("synth",
				                          "--garment-size takes pixels, 128..8192");
			p.garment_long_side = (int)n;
		} else if (!strcmp(a, "--supersample")) {
			if (rx_cli_parse_long(v, 1, 5, &n))
				return rx_cli_usage_error("synth", "--supersample takes 1..5");
			p.supersample = (int)n;
		} else if (!strcmp(a, "--oni")) {
			if (!v || !*v)
				return rx_cli_usage_error("synth", "--oni takes an output file");
			oni = v;
		} else if (!strcmp(a, "--frames")) {
			if (rx_cli_parse_long(v, 1, RX_SYNTH_MAX_FRAMES, &frames))
				return rx_cli_usage_error("synth",
				                          "--frames takes 1..%d "
				                          "(RX_SYNTH_MAX_FRAMES)",
				                          RX_SYNTH_MAX_FRAMES);
		} else if (!strcmp(a, "--other-texture")) {
			p.other_texture = 1;
			used = 0;
		} else {
			return rx_cli_usage_error("synth", "unknown option '%s'", a);
		}
		i += used;
	}
	if (type == RX_GARMENT_NONE)
		return rx_cli_usage_error("synth", "--garment is required");
	if (seed < 0)
		return rx_cli_usage_error("synth", "--seed is required");
	if (!dir && !oni)
		return rx_cli_usage_error("synth", "-o DIR (or --oni FILE) is required");
	if (rx_cli_parse_only)
		return 0;
	p.type = type;
	p.seed = (uint64_t)seed;
	if (photo) {
		if ((st = rx_cli_photo_garment(ctx, photo, type, &pg)) != RX_OK)
			return rx_cli_fail(ctx, st);
		p.photo = &pg;
	}

	t0 = rx_now_ms();
	if (oni) {
		st = rx_cli_synth_oni(ctx, &p, oni, frames);
		if (st != RX_OK) {
			rx_garment_free(&pg);
			return rx_cli_fail(ctx, st);
		}
		printf("retex synth: %s seed %ld -> %s (%ld frames, %.0f ms)\n",
		       rx_garment_type_name(type), seed, oni, frames, rx_now_ms() - t0);
		if (!dir) {
			rx_garment_free(&pg);
			return 0;
		}
	}
	st = rx_synth_generate(ctx, &p, &out);
	if (st == RX_OK)
		st = rx_synth_write(ctx, dir, &out);
	if (st == RX_OK) {
		size_t vis = 0;
		for (size_t i = 0; i < out.truth.n_landmarks; i++)
			vis += out.truth.landmarks[i][2] != 0;
		printf("retex synth: %s seed %ld -> %s/{scene,garment,truth} (%zu of %zu landmarks "
		       "visible, %.0f ms)\n",
		       rx_garment_type_name(type), seed, dir, vis, out.truth.n_landmarks,
		       rx_now_ms() - t0);
	}
	rx_synth_free(&out);
	rx_garment_free(&pg);
	return st == RX_OK ? 0 : rx_cli_fail(ctx, st);
}
