/* Internals of the scene generator, shared by its files only. Units: metres;
 * camera frame X right, Y down, Z forward (depth). Flat garment frame: x right,
 * y down, metres, origin at the centre of the neckline's top edge (the
 * shoulder seam line); the photo shows the garment's front, so the wearer's
 * left is on the right of the photo, as it is in the camera image. */
#ifndef RX_SYNTH_SYNTH_IMPL_H
#define RX_SYNTH_SYNTH_IMPL_H

#include <math.h>

#include "synth/rng.h"
#include "synth/synth.h"

#define SX_PI 3.14159265358979323846

typedef struct {
	double x, y, z;
} sx_v3;

static inline sx_v3 v3(double x, double y, double z)
{
	sx_v3 r = {x, y, z};
	return r;
}
static inline sx_v3 v3_add(sx_v3 a, sx_v3 b)
{
	return v3(a.x + b.x, a.y + b.y, a.z + b.z);
}
static inline sx_v3 v3_sub(sx_v3 a, sx_v3 b)
{
	return v3(a.x - b.x, a.y - b.y, a.z - b.z);
}
static inline sx_v3 v3_scale(sx_v3 a, double s)
{
	return v3(a.x * s, a.y * s, a.z * s);
}
static inline double v3_dot(sx_v3 a, sx_v3 b)
{
	return a.x * b.x + a.y * b.y + a.z * b.z;
}
static inline sx_v3 v3_cross(sx_v3 a, sx_v3 b)
{
	return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline double v3_len(sx_v3 a)
{
	return sqrt(v3_dot(a, a));
}
static inline sx_v3 v3_norm(sx_v3 a)
{
	double l = v3_len(a);
	return l > 0 ? v3_scale(a, 1.0 / l) : a;
}
static inline sx_v3 v3_lerp(sx_v3 a, sx_v3 b, double t)
{
	return v3_add(a, v3_scale(v3_sub(b, a), t));
}
static inline double sx_smoothstep(double t)
{
	t = t < 0 ? 0 : t > 1 ? 1 : t;
	return t * t * (3 - 2 * t);
}
static inline double sx_clamp(double v, double lo, double hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

/* ---- body (body.c) ---- */

enum sx_side { SX_RIGHT = 0, SX_LEFT = 1 }; /* image right (+X) = wearer's left */

#define SX_AXIS_N 1024

/* A limb axis as a dense polyline, so bent limbs are smooth; parameter s is
 * arc length from the joint where the limb starts (may be negative). */
struct sx_axis {
	double s0, ds;
	sx_v3 p[SX_AXIS_N];
	sx_v3 d[SX_AXIS_N]; /* unit direction */
};

struct sx_body {
	double H, k;                     /* height; k = H / 1.75 scales every length */
	double cam_h;                    /* camera height above the floor */
	double x0;                       /* lateral offset of the body centre */
	double zc;                       /* depth of the torso's central vertical axis */
	double front;                    /* depth of the garment front at the chest */
	double arm_angle, forearm_angle; /* radians from straight down */
	double elbow_bend;               /* forearm from the upper arm (varied pose; else 0) */
	double turn; /* the whole person about the vertical through (x0, zc), radians (turned) */
	double leg_angle;
	/* Heights above the floor. */
	double h_shoulder, h_chest, h_waist, h_hip, h_knee, h_ankle, h_neck, h_head;
	/* Torso half-width and half-depth at chest, waist, hip. */
	double a_chest, a_waist, a_hip, b_chest, b_waist, b_hip;
	double shoulder_x; /* |X| of shoulder joints from x0 */
	double hip_x;
	double arm_r0, arm_r1, fore_r1, thigh_r0, thigh_r1, shin_r1;
	sx_v3 shoulder[2], elbow[2], wrist[2], hip[2], knee[2], ankle[2];
	sx_v3 spine_shoulder, spine_base, head;
	struct sx_axis arm[2], leg[2];
	double skin[3], trousers[3], shirt[3], hair[3];
};

void sx_body_make(struct sx_body *b, const struct rx_synth_params *p);
/* Camera point of a body-frame point: lateral x from the centre line, height h,
 * depth z. */
static inline sx_v3 sx_at(const struct sx_body *b, double x, double h, double z)
{
	return v3(b->x0 + x, b->cam_h - h, z);
}
/* Position and direction on a limb axis at arc length s (clamped). */
void sx_axis_eval(const struct sx_axis *a, double s, sx_v3 *pos, sx_v3 *dir);
/* Torso body half-width/half-depth at height h (smooth through the key heights). */
void sx_torso_size(const struct sx_body *b, double h, double *a, double *bb);

/* ---- flat garment (flat.c) ---- */

#define SX_MAX_OUTLINE 512
#define SX_LANDMARKS   16

struct sx_sleeve {
	double phi;          /* axis below horizontal, radians */
	double inner_edge;   /* how softly the inner edge joins the panel in the drape, m */
	double ps[2], pu[2]; /* armhole: shoulder point, underarm point (right side) */
	double u[2], n[2];   /* sleeve axis and its normal, flat, right side */
	double len, w0, w1;  /* length along u; width at armhole and cuff */
};

struct sx_flat {
	enum rx_garment_type type;
	double k;
	int n_outline;
	double outline[SX_MAX_OUTLINE][2];
	double W; /* tshirt/longsleeve: body panel width; pants: width at the crotch */
	double L; /* length from the seam line to the hem */
	double neck_w, neck_d;
	struct sx_sleeve sleeve;
	/* pants */
	double waist_w, crotch_y, leg_u[2], leg_n[2], leg_top[2], leg_len, leg_w0, leg_w1;
	double lm[SX_LANDMARKS][2];
	/* garment image: pixel (i, j) centre is flat point origin + (i, j) / px_per_m */
	double px_per_m, origin[2];
	int img_w, img_h;
};

/* layout: not SEEDED (the caller draws it). spread_t in [0, 1) places the
 * sleeves inside the layout's range. */
void sx_flat_make(struct sx_flat *f, const struct sx_body *b, enum rx_garment_type type,
                  double ease, int long_side, enum rx_synth_layout layout, double spread_t);
static inline void sx_flat_to_px(const struct sx_flat *f, double x, double y, double *px,
                                 double *py)
{
	*px = (x - f->origin[0]) * f->px_per_m;
	*py = (y - f->origin[1]) * f->px_per_m;
}
/* Renders the garment photo (texture, landmark dots, plain background) and the
 * coverage map (0..255, antialiased). texture_seed picks the print. */
enum rx_status sx_flat_render(struct rx_ctx *ctx, const struct sx_flat *f, uint64_t texture_seed,
                              double noise, struct rx_image *img, struct rx_image *coverage);

/* ---- a real photo as the garment (photo.c) ---- */

/* B: procedural garment-image pixel -> photo pixel. */
struct sx_photo {
	size_t m;
	double (*y)[2]; /* procedural points */
	double (*d)[2]; /* their displacement onto the photo */
	double scale;   /* photo pixels per procedural pixel, about */
};
/* B from the procedural coverage (0..255) onto the photo's mask (non-zero). */
enum rx_status sx_photo_map(struct rx_ctx *ctx, const struct rx_image *coverage,
                            const struct rx_image *photo_mask, struct sx_photo *out);
void sx_photo_apply(const struct sx_photo *pm, double px, double py, double *qx, double *qy);
void sx_photo_free(struct sx_photo *pm);
/* B onto photo (image and mask checked), then g's image and mask replaced by
 * copies of the photo's (mask 0/255) and coverage by the mask. */
enum rx_status sx_photo_garment(struct rx_ctx *ctx, const struct rx_garment *photo,
                                struct rx_image *coverage, struct sx_photo *pm,
                                struct rx_garment *g);

/* ---- drape (drape.c): flat garment point -> worn 3D point ---- */

#define SX_ROW_N 257

/* One horizontal level of the torso (or pelvis) panel: its cross-section
 * with folds, tabulated by arc length from the front centre, per side. */
struct sx_row {
	double y;
	int valid;
	double h, front;       /* height; 0..1 how far the level reaches round the front */
	double amp;            /* fold amplitude solved for this level */
	double s[2][SX_ROW_N]; /* arc length at theta = i * pi / (N - 1), per side */
};

struct sx_drape {
	const struct sx_body *b;
	const struct sx_flat *f;
	int pants;
	double fold_max; /* largest fold amplitude, metres */
	double fold_k;   /* folds per radian of cross-section */
	double fold_phase;
	double ag, bg;     /* garment cross-section half-width/half-depth */
	double h_top;      /* seam line (tops) or waistband (pants) height */
	double dome_rv;    /* vertical radius of the shoulder dome */
	double dome_len;   /* arc length of the dome profile */
	double dome_s[65]; /* dome arc length at t = i * (pi/2) / 64 */
	double limb_off;   /* axis arc length where the sleeve/leg starts */
	double blend;      /* width of the band where panel and tube blend */
	struct sx_row cache[2];
	int cache_next;
};

void sx_drape_init(struct sx_drape *d, const struct sx_body *b, const struct sx_flat *f,
                   double fold_scale, struct rx_rng *rng);
/* Worn position of flat point (x, y); d caches levels, so it is not const. */
sx_v3 sx_drape_point(struct sx_drape *d, double x, double y);

/* ---- raster (raster.c) ---- */

enum sx_material {
	SX_MAT_WALL = 0,
	SX_MAT_FLOOR,
	SX_MAT_SKIN,
	SX_MAT_HAIR,
	SX_MAT_TROUSERS,
	SX_MAT_SHIRT,
	SX_MAT_GARMENT,
};

struct sx_vertex {
	float p[3]; /* camera frame */
	float n[3];
	float uv[2]; /* garment-image pixels (garment material only) */
};

/* The sample buffers of one render at supersampled resolution. */
struct sx_frame {
	int w, h;              /* samples */
	int ss;                /* samples per native pixel side */
	double fx, fy, cx, cy; /* native intrinsics */
	float *z;
	float *n;  /* 3 per sample */
	float *uv; /* 2 per sample */
	unsigned char *mat;
	/* Alpha test for garment samples: coverage (0..255) of the flat garment,
	 * and a hem line (garment-image y) below which the garment is tucked in. */
	const struct rx_image *coverage;
	double uv_cut_y;
	/* The person turned about the vertical (sx_frame_turn): every vertex
	 * drawn is first rotated by turn about (turn_x, turn_z); 0: as built. */
	double turn, turn_x, turn_z;
};

/* Point (or, with dir != 0, direction) p turned as fr turns what it draws:
 * the body and the garment are built facing the camera, then turned whole,
 * so the drape and the truth are unchanged by it. */
static inline sx_v3 sx_turned(const struct sx_frame *fr, sx_v3 p, int dir)
{
	double c = cos(fr->turn), s = sin(fr->turn);
	double x = dir ? p.x : p.x - fr->turn_x, z = dir ? p.z : p.z - fr->turn_z;

	if (fr->turn == 0)
		return p;
	return v3(c * x + s * z + (dir ? 0 : fr->turn_x), p.y,
	          -s * x + c * z + (dir ? 0 : fr->turn_z));
}

enum rx_status sx_frame_init(struct rx_ctx *ctx, struct sx_frame *fr, int width, int height, int ss,
                             const struct rx_intrinsics *K);
void sx_frame_free(struct sx_frame *fr);
/* Fills the background: a wall at depth wall_z and the floor plane at camera
 * height cam_h below the optical centre. */
void sx_frame_background(struct sx_frame *fr, double wall_z, double cam_h);
/* Rasterises a grid mesh of gw × gh vertices (row-major), two triangles per
 * cell, skipping cells where skip[] (if given) is set for any corner. */
void sx_raster_grid(struct sx_frame *fr, const struct sx_vertex *v, int gw, int gh,
                    const unsigned char *skip, enum sx_material mat);
/* Native pixel coordinate of sample index i (same rule for x and y). */
static inline double sx_sample_x(const struct sx_frame *fr, int i)
{
	return (double)(i - fr->ss / 2) / fr->ss;
}

/* ---- surfaces (surface.c): parametric meshes for the renderer ---- */

typedef sx_v3 (*sx_surface_fn)(const void *arg, double s, double t);
/* Samples fn on an ns × nt grid over [s0,s1] × [t0,t1] into v (allocated,
 * caller frees), normals by central differences. */
enum rx_status sx_surface_mesh(struct rx_ctx *ctx, sx_surface_fn fn, const void *arg, double s0,
                               double s1, int ns, double t0, double t1, int nt,
                               struct sx_vertex **v);
/* Renders the body (skin, hair, trousers; pants = 1 leaves the pelvis to the
 * trousers garment). */
enum rx_status sx_render_body(struct rx_ctx *ctx, struct sx_frame *fr, const struct sx_body *b,
                              int pants);

/* ---- sensor (sensor.c): what the Kinect records of a rendered frame ---- */

struct sx_look {
	const struct sx_body *b;
	const struct rx_image *worn; /* garment image the worn garment shows */
	double noise;
	uint64_t seed;
};
/* Fills the scene's colour, depth, IR and mask and the truth's uv. */
enum rx_status sx_sensor(struct rx_ctx *ctx, const struct sx_frame *fr, const struct sx_look *look,
                         struct rx_scene *scene, struct rx_truth *truth);

#endif
