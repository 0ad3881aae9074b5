/*
 * The renderer (paper section 3.4): the worn garment's mesh, textured with a
 * new garment photo through the mapping, shaded from the scene's infrared and
 * composited into the colour frame.
 *
 * One frame, in order:
 *  1. Shading map S (one float per scene pixel, inside the garment mask):
 *     - IR (Avots et al. 2016): q = IR smoothed inside the mask (masked
 *       Gaussian, mesh/smooth.h, sigma ir_sigma_px; IR 0 = no reading),
 *       m = median of q over mask pixels with a reading, and
 *           S = clamp(gain * (q / m)^gamma, shade_min, shade_max),
 *       so the typical garment pixel gets the photo's colour times gain and
 *       folds and shadows darken or lighten it multiplicatively. gamma 0.5:
 *       active IR has no ambient term, the colour frame has (room light,
 *       inter-reflection), so IR ratios overstate the visible contrast;
 *       gain 0.9: a flat-garment photo is lit more brightly and evenly than a
 *       worn garment. (Least squares on synthetic scenes tshirt/11, pants/12,
 *       longsleeve/13, not the test's: gamma 0.5, gain 0.88.) The clamp
 *       [0.2, 2] keeps IR outliers (specular glints, sensor noise in dark
 *       folds) from blackening or burning out the texture;
 *     - Lambert (the scene has no IR, or fewer than RX_RENDER_MIN_IR_FRAC of
 *       its mask pixels have a reading, e.g. IR all zero): normals from the
 *       depth smoothed inside the mask (depth_sigma_px), a light at the camera:
 *           S = clamp(ambient + (1 - ambient) |n . v|, shade_min, shade_max)
 *       where v points from the surface to the camera (an absolute model: no
 *       median, gain and gamma calibrate IR ratios only);
 *     - S = 1 where q (or a normal) is not available (a hole in IR or depth,
 *       and outside the mask).
 *  2. Raster: every triangle projected with the scene intrinsics (pinhole,
 *     pixel centres at integer coordinates), vertices snapped to 1/16 pixel,
 *     integer edge functions with a top-left-style tie rule (watertight: a
 *     pixel centre on a shared edge belongs to exactly one triangle), depth
 *     test on the perspective-correct camera z (nearest wins; equal depth:
 *     the lower triangle index wins, so the result does not depend on order).
 *     Dropped triangles: a non-finite coordinate, a vertex nearer than
 *     RX_RENDER_NEAR_M, zero area, or a screen box wider or taller than
 *     RX_RENDER_MAX_TRI_PX (garment meshes are fine; this keeps the integer
 *     arithmetic exact in 32 bits).
 *  3. Texture: perspective-correct garment-image coordinates (pixel centres
 *     at integers, like the mapping), sampled trilinearly from a 2x2 box mip
 *     pyramid of the photo; the level is log2 of the triangle's texels per
 *     pixel (the geometric mean of the axes of its affine uv Jacobian) minus
 *     one, a kernel about one pixel's footprint wide, so minification (an
 *     800 px photo onto a ~150 px garment) is filtered like a camera pixel
 *     integrates. Coordinates outside the photo clamp to its edge. Colour = the
 *     texture times S, rounded to 8 bits.
 *  4. Composite into a copy of the colour frame, inside the mask only (every
 *     pixel outside the mask is byte-identical to the input): a mask pixel
 *     that no triangle covers takes the mean of its covered 8-neighbours
 *     (closing the half-pixel rim a mesh of pixel centres leaves), else keeps
 *     its colour; mask pixels next to a non-mask pixel (4-neighbourhood) are
 *     the 1-px feather: half render, half original.
 *
 * Implementations: "cpu" (the reference) and "vulkan" (compute shaders
 * shaders/shade.comp and shaders/render.comp; the same rules in float, so
 * results agree to rounding, PSNR >= 40 dB over the garment).
 */
#ifndef RX_RENDER_RENDER_H
#define RX_RENDER_RENDER_H

#include "core/image.h"
#include "io/bundle.h"

#define RX_RENDER_NEAR_M        0.05f    /* vertices nearer than this drop their triangles */
#define RX_RENDER_MAX_TRI_PX    256      /* screen box side limit of a triangle, pixels */
#define RX_RENDER_MAX_TRIANGLES 4194240u /* 65535 groups of 64 */
#define RX_RENDER_MIN_IR_FRAC   0.01     /* below this share of mask pixels with IR: Lambert */

/* The renderer's input mesh; all arrays borrowed by the calls that take it. */
struct rx_render_mesh {
	size_t n_vertices;
	/* n_vertices * 3: camera coordinates in metres (X right, Y down, Z forward) */
	const float *xyz;
	const float *uv; /* n_vertices * 2: garment-image pixel x, y */
	size_t n_triangles;
	const uint32_t *tri; /* n_triangles * 3 vertex indices */
};

struct rx_render_params {
	float ir_sigma_px;          /* IR smoothing (2) */
	float depth_sigma_px;       /* depth smoothing for Lambert normals (2.5) */
	float gain, gamma;          /* IR: S = gain * ratio^gamma (0.9, 0.5) */
	float shade_min, shade_max; /* clamp of S (0.2, 2) */
	float ambient;              /* Lambert ambient share (0.3) */
};
void rx_render_defaults(struct rx_render_params *p);

enum rx_render_shading { RX_RENDER_SHADE_IR = 0, RX_RENDER_SHADE_LAMBERT = 1 };

/* What a frame did (optional output). */
struct rx_render_info {
	enum rx_render_shading shading;
	double ir_median;         /* m, 0 for Lambert */
	size_t triangles_dropped; /* by the rules of step 2 */
	size_t pixels_drawn;      /* mask pixels covered by a triangle */
	size_t pixels_filled;     /* mask pixels filled from neighbours */
};

struct rx_render; /* opaque: pipelines, the texture and buffers, kept between frames */

/* Creates a renderer on impl (RX_IMPL_CPU or RX_IMPL_VULKAN; a missing device
 * is RX_ERR_NO_DEVICE). *out is owned by the caller: rx_render_destroy, before
 * the context. */
enum rx_status rx_render_create(struct rx_ctx *ctx, enum rx_impl impl, struct rx_render **out);

/* Sets the garment photo (RGB U8): builds its mip pyramid and, on Vulkan,
 * uploads it. Kept until the next call; photo is not retained. The same
 * photo (by a 64-bit hash of its size and pixels) as the one set now costs
 * the hash only (about 1 ms for 3 MB). */
enum rx_status rx_render_set_garment(struct rx_render *r, const struct rx_image *photo);

/* The context r reports on (its create's). */
struct rx_ctx *rx_render_ctx(const struct rx_render *r);

/* Renders one frame: scene colour, mask (required), IR, depth and intrinsics
 * are read; mesh as above; params NULL = defaults. *out is overwritten with a
 * new RGB U8 image of the scene's size, owned by the caller (rx_image_free);
 * on error it is left empty. shade (optional, may be NULL) receives the
 * shading map S (F32, 1 channel), owned by the caller. */
enum rx_status rx_render_frame(struct rx_render *r, const struct rx_scene *scene,
                               const struct rx_render_mesh *mesh,
                               const struct rx_render_params *params, struct rx_image *out,
                               struct rx_image *shade, struct rx_render_info *info);

const char *rx_render_name(const struct rx_render *r); /* "cpu" or "vulkan" */

/* Renders a mapping made by host/pipeline/map.h: the scene's kept garment mesh
 * with the spline's photo coordinate at each vertex, into scene with the mask
 * the mapping segmented (scene's own mask is not used). out as for
 * rx_render_frame. */
struct rx_map_scene;
struct rx_map_result;
enum rx_status rx_render_mapping(struct rx_render *r, const struct rx_scene *scene,
                                 const struct rx_map_scene *ms, const struct rx_map_result *res,
                                 const struct rx_render_params *params, struct rx_image *out,
                                 struct rx_render_info *info);
void rx_render_destroy(struct rx_render *r); /* NULL is fine */

/*
 * The renderer's input builder, until the mesh stage (issue 5) supplies its
 * own mesh: one vertex per mask pixel with a depth reading and a valid
 * mapping (finite, third channel 1, inside the photo's gw x gh pixels),
 * back-projected from the depth smoothed inside the mask (sigma 1.5 px) with
 * the intrinsics, uv from the mapping; two triangles per 2x2 block of such
 * pixels whose depths are within 5 cm of each other (no skins across depth
 * edges). Pixels with an invalid mapping get no vertex, so they are not drawn.
 * The arrays are owned by the struct: free with rx_render_mesh_free.
 */
struct rx_render_mesh_buf {
	struct rx_render_mesh mesh; /* points into the arrays below */
	float *xyz, *uv;
	uint32_t *tri;
};
enum rx_status rx_render_mesh_from_uv(struct rx_ctx *ctx, const struct rx_scene *scene,
                                      const struct rx_image *uv, int gw, int gh,
                                      struct rx_render_mesh_buf *out);
void rx_render_mesh_free(struct rx_render_mesh_buf *m); /* frees and zeroes */

#endif
