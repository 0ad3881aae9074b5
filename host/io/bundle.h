/*
 * Scene, garment and ground-truth bundles: the input format of retex
 * (docs/formats.md is the specification; other tools write it, so readers
 * follow it exactly and validate everything).
 *
 * A bundle is a folder holding a JSON description and image files. Readers
 * fill a caller-provided struct whose images and arrays they allocate; the
 * caller frees them with the matching rx_*_free. Writers never leave a
 * half-written bundle: they write into a staging folder and rename it into
 * place only when every file is complete.
 *
 * Readers ignore JSON keys they do not know (forward compatibility), except
 * in scene.json "joints", where an unknown joint name is an error. Errors are
 * RX_ERR_FORMAT (malformed), RX_ERR_LIMIT (beyond a limit below),
 * RX_ERR_UNSUPPORTED (another version), RX_ERR_IO (a file cannot be read),
 * with a one-line message naming the file and the field.
 */
#ifndef RX_IO_BUNDLE_H
#define RX_IO_BUNDLE_H

#include "core/image.h"

/* Kinect v2 joint names accepted in scene.json "joints", in this order. */
enum rx_joint {
	RX_JOINT_SPINE_SHOULDER,
	RX_JOINT_SHOULDER_LEFT,
	RX_JOINT_ELBOW_LEFT,
	RX_JOINT_WRIST_LEFT,
	RX_JOINT_SHOULDER_RIGHT,
	RX_JOINT_ELBOW_RIGHT,
	RX_JOINT_WRIST_RIGHT,
	RX_JOINT_SPINE_BASE,
	RX_JOINT_HIP_LEFT,
	RX_JOINT_HIP_RIGHT,
	RX_JOINT_KNEE_LEFT,
	RX_JOINT_KNEE_RIGHT,
	RX_JOINT_COUNT
};
const char *rx_joint_name(enum rx_joint j); /* "SpineShoulder", ... */

enum rx_garment_type {
	RX_GARMENT_NONE = 0, /* not given (scene.json may omit it) */
	RX_GARMENT_TSHIRT,
	RX_GARMENT_LONGSLEEVE,
	RX_GARMENT_PANTS,
};
const char *rx_garment_type_name(enum rx_garment_type t); /* "tshirt", ...; "" for NONE */
/* Parses a type name; RX_ERR_INVALID_ARG (with message) for an unknown one
 * (the bundle readers report unknown types as RX_ERR_FORMAT). */
enum rx_status rx_garment_type_parse(struct rx_ctx *ctx, const char *s, enum rx_garment_type *out);

struct rx_intrinsics {
	double fx, fy, cx, cy; /* pixels, pinhole model of the depth camera */
};

/* The nominal Kinect v2 depth camera (scene.json example values). */
#define RX_KINECT2_WIDTH  512
#define RX_KINECT2_HEIGHT 424
#define RX_KINECT2_FX     365.456
#define RX_KINECT2_FY     365.456
#define RX_KINECT2_CX     254.878
#define RX_KINECT2_CY     205.395

struct rx_scene {
	int width, height;
	struct rx_intrinsics intrinsics;
	double depth_unit_m;               /* metres per depth step (0.001 for millimetres) */
	struct rx_image color;             /* RGB, U8 × 3, registered to depth */
	struct rx_image depth;             /* U16 × 1, 0 = no reading */
	struct rx_image ir;                /* U16 × 1; data NULL when the scene has none */
	struct rx_image mask;              /* U8 × 1, non-zero = garment; data NULL when none */
	double joints[RX_JOINT_COUNT][2];  /* depth-pixel x, y */
	uint32_t joints_present;           /* bit j set when joint j is given */
	enum rx_garment_type garment_type; /* RX_GARMENT_NONE when not given */
};

struct rx_garment {
	enum rx_garment_type type;
	struct rx_image image;  /* RGB, U8 × 3: the flat garment photo */
	struct rx_image mask;   /* U8 × 1; data NULL when none */
	double (*landmarks)[2]; /* n_landmarks image-pixel x, y; owned, may be NULL */
	size_t n_landmarks;
	/* Optional, borrowed (never freed with the garment): the garment's own
	 * part (mask, contours, nearest-pixel table: pipeline/map.h) made already by
	 * rx_map_garment_create with the options of the try-ons that use it,
	 * which then skip making it (pipeline/tryon.h). NULL: made per try-on. */
	const struct rx_map_garment *prepared;
};

struct rx_truth {
	struct rx_image uv; /* F32 × 3, the scene's size: garment x, y, 1 (0,0,0 off garment) */
	double (*landmarks)[3]; /* n_landmarks scene x, y, visible (0/1); owned */
	size_t n_landmarks;
};

/* Limits enforced by the readers before allocating (docs/formats.md):
 * RX_JSON_MAX_BYTES, RX_IMAGE_FILE_MAX_BYTES, RX_LANDMARKS_MAX in
 * core/limits.h (included through core/image.h). */

/* Readers: dir is the bundle folder. On error *out is left empty (freed).
 * rx_garment_read accepts an 8-bit gray, RGB or RGBA photo and converts it
 * to RGB (gray replicated, alpha dropped). */
enum rx_status rx_scene_read(struct rx_ctx *ctx, const char *dir, struct rx_scene *out);
enum rx_status rx_garment_read(struct rx_ctx *ctx, const char *dir, struct rx_garment *out);
/* The truth's uv must be the scene's size: pass the scene's width and height. */
enum rx_status rx_truth_read(struct rx_ctx *ctx, const char *dir, int width, int height,
                             struct rx_truth *out);

/* Writers: create dir (replacing an existing bundle folder of that name) with
 * the JSON and image files, atomically. Optional parts with data NULL are
 * omitted. Input the reader would refuse is refused (RX_ERR_INVALID_ARG)
 * and nothing is written; the garment image must already be RGB. */
enum rx_status rx_scene_write(struct rx_ctx *ctx, const char *dir, const struct rx_scene *s);
enum rx_status rx_garment_write(struct rx_ctx *ctx, const char *dir, const struct rx_garment *g);
enum rx_status rx_truth_write(struct rx_ctx *ctx, const char *dir, const struct rx_truth *t);

/* A scene made in memory against what the reader would accept (size,
 * intrinsics, depth unit, joints, images): RX_ERR_INVALID_ARG with the
 * field named. The writers check with it. */
enum rx_status rx_scene_check(struct rx_ctx *ctx, const struct rx_scene *s);

/* Free what a reader (or a caller) allocated and zero the struct. */
void rx_scene_free(struct rx_scene *s);
void rx_garment_free(struct rx_garment *g);
void rx_truth_free(struct rx_truth *t);

#endif
