/*
 * retex synth: a ground-truth scene generator. A standing person facing a
 * Kinect v2 wears a garment made from a flat garment photo, draped without
 * stretching the cloth; the generator renders what the camera would record
 * (depth with noise and holes, colour, infrared, the garment mask, joints)
 * and the ground truth (per-pixel garment coordinates, landmark positions).
 * Deterministic for a seed. docs/synth.md describes the model.
 */
#ifndef RX_SYNTH_SYNTH_H
#define RX_SYNTH_SYNTH_H

#include "io/bundle.h"

/* How the flat garment's sleeves lie in its photo (tops only). */
enum rx_synth_layout {
	RX_SYNTH_LAYOUT_CLASSIC = 0, /* 35 deg (t-shirt) or 58 deg (long sleeve) below horizontal */
	RX_SYNTH_LAYOUT_ALONG,       /* down along the torso, the inner edge touching its side */
	RX_SYNTH_LAYOUT_BESIDE,      /* hanging beside the torso, 3-8 deg away from it */
	RX_SYNTH_LAYOUT_SPREAD,      /* spread out, 5-25 deg below horizontal */
	RX_SYNTH_LAYOUT_SEEDED,      /* one of the three above, drawn from the seed */
	RX_SYNTH_N_LAYOUTS,
};
/* "classic", "along", "beside", "spread", "seeded"; -1 for an unknown name. */
const char *rx_synth_layout_name(enum rx_synth_layout l);
int rx_synth_layout_parse(const char *name, enum rx_synth_layout *l);

/* The worn pose. */
enum rx_synth_pose {
	RX_SYNTH_POSE_CLASSIC = 0, /* arms 12-40 deg from the body, elbows nearly straight */
	RX_SYNTH_POSE_VARIED,      /* arms 5-60 deg, elbows bent outward 0-45 deg */
	RX_SYNTH_POSE_TURNED, /* varied, and the person turned -25..25 deg about the vertical */
	RX_SYNTH_N_POSES,
};
const char *rx_synth_pose_name(enum rx_synth_pose p);
int rx_synth_pose_parse(const char *name, enum rx_synth_pose *p);

struct rx_synth_params {
	enum rx_garment_type type; /* tshirt, longsleeve or pants */
	uint64_t seed;
	/* Knobs; NaN (or 0 where said) picks a seeded value in the stated range. */
	double distance_m;    /* camera to body front, 1.4–2.2 (NaN: seeded) */
	double arm_angle_deg; /* arm from straight down, 10–45 (NaN: seeded) */
	double height_m;      /* person height, 1.60–1.90 (NaN: seeded) */
	double fold_scale;    /* multiplies the fold amplitude (1; 0 = no folds) */
	double noise_scale;   /* multiplies depth/IR/colour noise and holes (1; 0 = none) */
	int width, height;    /* depth frame size (512 × 424) */
	struct rx_intrinsics intrinsics; /* default: nominal Kinect v2, scaled to the size */
	int garment_long_side;           /* garment photo long side in pixels (800) */
	int other_texture;               /* 1: the worn garment wears another texture */
	int supersample;                 /* colour samples per pixel side (3) */
	int frame; /* frame of a slowly swaying sequence at 30 fps (0: the still pose) */
	enum rx_synth_layout layout; /* the flat sleeves (classic) */
	enum rx_synth_pose pose;     /* the worn pose's ranges (classic) */
	/* A real flat photo as the garment (NULL: the procedural photo): its RGB
	 * image and its mask (U8, non-zero = garment; from rx_segment_garment),
	 * borrowed for the call. Its type is type; lay the procedural sleeves
	 * as the photo's lie (layout). The garment bundle is the photo. */
	const struct rx_garment *photo;
};

/* Defaults above for type and seed. */
void rx_synth_defaults(struct rx_synth_params *p, enum rx_garment_type type, uint64_t seed);

struct rx_synth_out {
	struct rx_scene scene;
	struct rx_garment garment;
	struct rx_truth truth;
	/* The worn garment surface sampled on the flat garment grid: 3D camera
	 * coordinates (metres) of grid point (i, j) at garment-image position
	 * grid_origin_px + (i, j) * grid_step_px; inside[i, j] != 0 where
	 * that point is on the garment. Owned; for tests of the drape. */
	int grid_w, grid_h;
	double grid_step_px, grid_origin_px[2];
	double garment_px_per_m; /* scale of the garment photo */
	float *grid_xyz;         /* grid_w * grid_h * 3 */
	unsigned char *grid_inside;
};

/* Generates everything in memory. On error out is empty. */
enum rx_status rx_synth_generate(struct rx_ctx *ctx, const struct rx_synth_params *p,
                                 struct rx_synth_out *out);
/* Writes dir/scene, dir/garment, dir/truth (each replaced whole). */
enum rx_status rx_synth_write(struct rx_ctx *ctx, const char *dir, const struct rx_synth_out *out);
void rx_synth_free(struct rx_synth_out *out);

#endif
