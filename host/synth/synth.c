/* The generator's steps: body, flat garment and its photo, drape, render,
 * sensor, ground truth. */
#include <float.h>
#include <stdlib.h>
#include <string.h>

#include "core/fs.h"
#include "synth/synth_impl.h"

void rx_synth_defaults(struct rx_synth_params *p, enum rx_garment_type type, uint64_t seed)
{
	memset(p, 0, sizeof(*p));
	p->type = type;
	p->seed = seed;
	p->distance_m = NAN;
	p->arm_angle_deg = NAN;
	p->height_m = NAN;
	p->fold_scale = 1;
	p->noise_scale = 1;
	p->width = RX_KINECT2_WIDTH;
	p->height = RX_KINECT2_HEIGHT;
	p->intrinsics.fx = RX_KINECT2_FX;
	p->intrinsics.fy = RX_KINECT2_FY;
	p->intrinsics.cx = RX_KINECT2_CX;
	p->intrinsics.cy = RX_KINECT2_CY;
	p->garment_long_side = 800;
	p->supersample = 3;
}

static enum rx_status check_params(struct rx_ctx *ctx, const struct rx_synth_params *p)
{
	const struct rx_intrinsics *K = &p->intrinsics;

	if (p->type != RX_GARMENT_TSHIRT && p->type != RX_GARMENT_LONGSLEEVE &&
	    p->type != RX_GARMENT_PANTS)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "synth: garment type must be tshirt, longsleeve or pants");
	if (!isnan(p->distance_m) && !(p->distance_m >= 0.8 && p->distance_m <= 4.0))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "synth: distance %g m: must be 0.8..4.0",
		                p->distance_m);
	if ((unsigned)p->layout >= RX_SYNTH_N_LAYOUTS || (unsigned)p->pose >= RX_SYNTH_N_POSES)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "synth: layout %d or pose %d unknown",
		                (int)p->layout, (int)p->pose);
	if (!isnan(p->arm_angle_deg) && !(p->arm_angle_deg >= 0 && p->arm_angle_deg <= 80))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "synth: arm angle %g deg: must be 0..80",
		                p->arm_angle_deg);
	if (!isnan(p->height_m) && !(p->height_m >= 1.3 && p->height_m <= 2.1))
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "synth: person height %g m: must be 1.3..2.1", p->height_m);
	if (!(p->fold_scale >= 0 && p->fold_scale <= 3))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "synth: fold scale %g: must be 0..3",
		                p->fold_scale);
	if (!(p->noise_scale >= 0 && p->noise_scale <= 5))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "synth: noise scale %g: must be 0..5",
		                p->noise_scale);
	if (p->width < 64 || p->height < 64 || p->width > 4096 || p->height > 4096)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "synth: frame %dx%d: each side must be 64..4096", p->width,
		                p->height);
	if (p->garment_long_side < 128 || p->garment_long_side > 8192)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "synth: garment image side %d: must be 128..8192",
		                p->garment_long_side);
	if (p->supersample < 1 || p->supersample > 5)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "synth: supersample %d: must be 1..5",
		                p->supersample);
	if (!(K->fx > 0 && K->fy > 0 && isfinite(K->fx) && isfinite(K->fy) && isfinite(K->cx) &&
	      isfinite(K->cy)))
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "synth: intrinsics must be finite with fx, fy > 0");
	return RX_OK;
}

/* The worn garment as a grid mesh over the flat garment's bounding box,
 * vertices on the drape, uv in garment-image pixels. */
static enum rx_status garment_grid(struct rx_ctx *ctx, struct sx_drape *d, const struct sx_flat *f,
                                   double step, struct sx_vertex **out, int *gw, int *gh,
                                   double org[2])
{
	double lo[2] = {DBL_MAX, DBL_MAX}, hi[2] = {-DBL_MAX, -DBL_MAX};
	struct sx_vertex *v;
	int w, h;

	for (int i = 0; i < f->n_outline; i++)
		for (int c = 0; c < 2; c++) {
			lo[c] = fmin(lo[c], f->outline[i][c]);
			hi[c] = fmax(hi[c], f->outline[i][c]);
		}
	org[0] = lo[0] - 2 * step;
	org[1] = lo[1] - 2 * step;
	w = (int)ceil((hi[0] - org[0]) / step) + 3;
	h = (int)ceil((hi[1] - org[1]) / step) + 3;
	v = rx_alloc_array((size_t)w * (size_t)h, sizeof(*v));
	if (!v)
		return rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory for the garment mesh");
	for (int j = 0; j < h; j++)
		for (int i = 0; i < w; i++) {
			struct sx_vertex *o = &v[(size_t)j * w + i];
			double x = org[0] + i * step, y = org[1] + j * step, px, py;
			sx_v3 p = sx_drape_point(d, x, y);
			sx_flat_to_px(f, x, y, &px, &py);
			o->p[0] = (float)p.x;
			o->p[1] = (float)p.y;
			o->p[2] = (float)p.z;
			o->uv[0] = (float)px;
			o->uv[1] = (float)py;
		}
	/* Normals from the grid neighbours (one-sided at the border). */
	for (int j = 0; j < h; j++)
		for (int i = 0; i < w; i++) {
			const float *a = v[(size_t)j * w + (i > 0 ? i - 1 : i)].p;
			const float *b = v[(size_t)j * w + (i + 1 < w ? i + 1 : i)].p;
			const float *c = v[(size_t)(j > 0 ? j - 1 : j) * w + i].p;
			const float *e = v[(size_t)(j + 1 < h ? j + 1 : j) * w + i].p;
			sx_v3 n = v3_norm(v3_cross(v3(b[0] - a[0], b[1] - a[1], b[2] - a[2]),
			                           v3(e[0] - c[0], e[1] - c[1], e[2] - c[2])));
			float *o = v[(size_t)j * w + i].n;
			o[0] = (float)n.x;
			o[1] = (float)n.y;
			o[2] = (float)n.z;
		}
	*out = v;
	*gw = w;
	*gh = h;
	return RX_OK;
}

/* Even-odd point-in-polygon on the flat outline. */
static int flat_inside(const struct sx_flat *f, double x, double y)
{
	int in = 0;
	for (int e = 0, p = f->n_outline - 1; e < f->n_outline; p = e++) {
		const double *a = f->outline[e], *b = f->outline[p];
		if ((a[1] > y) != (b[1] > y) &&
		    x < (b[0] - a[0]) * (y - a[1]) / (b[1] - a[1]) + a[0])
			in ^= 1;
	}
	return in;
}

/* Where a sleeve lies on the panel's side in the photo (along, beside) the
 * two touch there but are not sewn together: worn, one is on the arm and
 * the other on the body. Grid edges with an end on the garment stretched to
 * over 3 times their flat length are that parting (a cell half outside the
 * outline is drawn too, alpha-tested); their vertices are skipped, so no
 * cloth is drawn across it (the truth is what is drawn, so it stays exact).
 * *skip NULL when nothing parts. */
static enum rx_status cut_grid(struct rx_ctx *ctx, const struct sx_flat *f,
                               const struct sx_vertex *v, int gw, int gh, const double org[2],
                               double step, unsigned char **skip)
{
	unsigned char *sk = rx_alloc_array(1, (size_t)gw * gh), *in = NULL;
	size_t cut = 0;

	*skip = NULL;
	if (sk)
		in = rx_alloc_array(1, (size_t)gw * gh);
	if (!sk || !in) {
		free(sk);
		return rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory");
	}
	for (int j = 0; j < gh; j++)
		for (int i = 0; i < gw; i++)
			in[(size_t)j * gw + i] =
			        (unsigned char)flat_inside(f, org[0] + i * step, org[1] + j * step);
	for (int j = 0; j < gh; j++)
		for (int i = 0; i < gw; i++) {
			/* The cell's sides and both diagonals (flat lengths 1, 1, √2, √2). */
			size_t k = (size_t)j * gw + i, g = (size_t)gw;
			size_t from[4] = {k, k, k, k + 1}, to[4] = {k + 1, k + g, k + g + 1, k + g};
			int ok[4] = {i + 1 < gw, j + 1 < gh, i + 1 < gw && j + 1 < gh,
			             i + 1 < gw && j + 1 < gh};
			for (int e = 0; e < 4; e++) {
				const float *a, *b;
				double dx, dy, dz, flat2 = (e < 2 ? 1 : 2) * step * step;
				if (!ok[e] || (!in[from[e]] && !in[to[e]]))
					continue;
				a = v[from[e]].p;
				b = v[to[e]].p;
				dx = a[0] - b[0];
				dy = a[1] - b[1];
				dz = a[2] - b[2];
				if (dx * dx + dy * dy + dz * dz > 9 * flat2) {
					sk[from[e]] = sk[to[e]] = 1;
					cut++;
				}
			}
		}
	free(in);
	if (cut)
		*skip = sk;
	else
		free(sk);
	return RX_OK;
}

/* For a trousers scene: a plain shirt, tucked in at the waistband. */
static enum rx_status render_shirt(struct rx_ctx *ctx, struct sx_frame *fr, const struct sx_body *b,
                                   const struct rx_synth_params *p, double cut_h)
{
	struct sx_flat *f = rx_alloc_array(1, sizeof(*f));
	struct sx_drape *d = rx_alloc_array(1, sizeof(*d));
	struct sx_vertex *v = NULL;
	unsigned char *skip = NULL;
	struct rx_rng r = rx_rng_stream(p->seed, 5);
	enum rx_status st;
	double org[2], step = 0.006 * b->k;
	int gw, gh;

	if (!f || !d) {
		st = rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory");
		goto out;
	}
	sx_flat_make(f, b, RX_GARMENT_TSHIRT, 0.05, 256, RX_SYNTH_LAYOUT_CLASSIC, 0);
	sx_drape_init(d, b, f, p->fold_scale, &r);
	st = garment_grid(ctx, d, f, step, &v, &gw, &gh, org);
	if (st != RX_OK)
		goto out;
	skip = rx_alloc_array(1, (size_t)gw * gh);
	if (!skip) {
		st = rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory");
		goto out;
	}
	for (int j = 0; j < gh; j++)
		for (int i = 0; i < gw; i++) {
			size_t k = (size_t)j * gw + i;
			skip[k] = !flat_inside(f, org[0] + i * step, org[1] + j * step) ||
			          b->cam_h - v[k].p[1] < cut_h;
		}
	sx_raster_grid(fr, v, gw, gh, skip, SX_MAT_SHIRT);
out:
	free(skip);
	free(v);
	free(f);
	free(d);
	return st;
}

static void project(const struct rx_intrinsics *K, sx_v3 p, double *u, double *v)
{
	*u = K->fx * p.x / p.z + K->cx;
	*v = K->fy * p.y / p.z + K->cy;
}

static void set_joints(struct rx_scene *sc, const struct sx_body *b, const struct sx_frame *fr)
{
	/* Kinect names are the wearer's sides: the wearer's left is image right. */
	const sx_v3 *pts[RX_JOINT_COUNT] = {
	        [RX_JOINT_SPINE_SHOULDER] = &b->spine_shoulder,
	        [RX_JOINT_SHOULDER_LEFT] = &b->shoulder[SX_RIGHT],
	        [RX_JOINT_ELBOW_LEFT] = &b->elbow[SX_RIGHT],
	        [RX_JOINT_WRIST_LEFT] = &b->wrist[SX_RIGHT],
	        [RX_JOINT_SHOULDER_RIGHT] = &b->shoulder[SX_LEFT],
	        [RX_JOINT_ELBOW_RIGHT] = &b->elbow[SX_LEFT],
	        [RX_JOINT_WRIST_RIGHT] = &b->wrist[SX_LEFT],
	        [RX_JOINT_SPINE_BASE] = &b->spine_base,
	        [RX_JOINT_HIP_LEFT] = &b->hip[SX_RIGHT],
	        [RX_JOINT_HIP_RIGHT] = &b->hip[SX_LEFT],
	        [RX_JOINT_KNEE_LEFT] = &b->knee[SX_RIGHT],
	        [RX_JOINT_KNEE_RIGHT] = &b->knee[SX_LEFT],
	};
	for (int j = 0; j < RX_JOINT_COUNT; j++)
		project(&sc->intrinsics, sx_turned(fr, *pts[j], 0), &sc->joints[j][0],
		        &sc->joints[j][1]);
	sc->joints_present = (1u << RX_JOINT_COUNT) - 1;
}

/* Truth landmarks: where each garment landmark lands and whether the camera
 * sees it (the garment is the nearest surface there). */
static enum rx_status set_landmarks(struct rx_ctx *ctx, struct sx_drape *d, const struct sx_flat *f,
                                    const struct sx_frame *fr, const struct rx_scene *sc,
                                    const struct sx_photo *pm, struct rx_garment *g,
                                    struct rx_truth *t)
{
	g->landmarks = rx_alloc_array(SX_LANDMARKS, sizeof(*g->landmarks));
	t->landmarks = rx_alloc_array(SX_LANDMARKS, sizeof(*t->landmarks));
	if (!g->landmarks || !t->landmarks)
		return rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory");
	g->n_landmarks = t->n_landmarks = SX_LANDMARKS;
	for (int i = 0; i < SX_LANDMARKS; i++) {
		sx_v3 p = sx_turned(fr, sx_drape_point(d, f->lm[i][0], f->lm[i][1]), 0);
		double u, v;
		int vis = 0, si, sj;
		sx_flat_to_px(f, f->lm[i][0], f->lm[i][1], &g->landmarks[i][0],
		              &g->landmarks[i][1]);
		if (pm)
			sx_photo_apply(pm, g->landmarks[i][0], g->landmarks[i][1],
			               &g->landmarks[i][0], &g->landmarks[i][1]);
		project(&sc->intrinsics, p, &u, &v);
		si = (int)floor(u * fr->ss + fr->ss / 2 + 0.5);
		sj = (int)floor(v * fr->ss + fr->ss / 2 + 0.5);
		if (si >= 0 && sj >= 0 && si < fr->w && sj < fr->h) {
			size_t k = (size_t)sj * fr->w + si;
			/* The garment there must be this landmark's own cloth, not a
			 * sleeve or fold in front of it: its garment coordinate must
			 * be within one scene pixel's worth of the landmark's. */
			double tol = f->px_per_m * (pm ? pm->scale : 1) * p.z / sc->intrinsics.fx;
			vis = fr->mat[k] == SX_MAT_GARMENT && fabs(fr->z[k] - p.z) < 0.01 &&
			      g->landmarks[i][1] <= fr->uv_cut_y &&
			      hypot(fr->uv[2 * k] - g->landmarks[i][0],
			            fr->uv[2 * k + 1] - g->landmarks[i][1]) <= tol;
		}
		t->landmarks[i][0] = u;
		t->landmarks[i][1] = v;
		t->landmarks[i][2] = vis;
	}
	return RX_OK;
}

enum rx_status rx_synth_generate(struct rx_ctx *ctx, const struct rx_synth_params *p,
                                 struct rx_synth_out *out)
{
	struct sx_body *b = NULL;
	struct sx_flat *f = NULL;
	struct sx_drape *d = NULL;
	struct sx_frame fr;
	struct sx_vertex *v = NULL;
	unsigned char *skip = NULL;
	struct sx_photo pm = {0};
	struct rx_image coverage, worn;
	struct rx_rng r = rx_rng_stream(p->seed, 2);
	enum rx_status st;
	double org[2], step, ease, tuck, wall;
	int gw, gh;

	memset(out, 0, sizeof(*out));
	memset(&fr, 0, sizeof(fr));
	memset(&coverage, 0, sizeof(coverage));
	memset(&worn, 0, sizeof(worn));
	st = check_params(ctx, p);
	if (st != RX_OK)
		return st;
	b = rx_alloc_array(1, sizeof(*b));
	f = rx_alloc_array(1, sizeof(*f));
	d = rx_alloc_array(1, sizeof(*d));
	if (!b || !f || !d) {
		st = rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory");
		goto fail;
	}
	sx_body_make(b, p);
	ease = rx_rng_range(&r, 0.04, 0.10);
	tuck = p->type == RX_GARMENT_PANTS ? 0 : rx_rng_range(&r, 0.0, 0.03) * b->k;
	wall = b->front + rx_rng_range(&r, 1.0, 1.6);
	{
		/* Its own stream, so the classic layout's bytes stay as they were. */
		struct rx_rng lr = rx_rng_stream(p->seed, 22);
		enum rx_synth_layout layout = p->layout;
		double t;
		if (layout == RX_SYNTH_LAYOUT_SEEDED)
			layout = (enum rx_synth_layout)(RX_SYNTH_LAYOUT_ALONG +
			                                (int)(3 * rx_rng_unit(&lr)) % 3);
		t = rx_rng_unit(&lr);
		sx_flat_make(f, b, p->type, ease, p->garment_long_side, layout, t);
	}
	st = sx_flat_render(ctx, f, p->seed, p->noise_scale, &out->garment.image, &coverage);
	if (st == RX_OK && p->other_texture) {
		struct rx_image cov2;
		st = sx_flat_render(ctx, f, p->seed ^ 0x5bd1e995u, p->noise_scale, &worn, &cov2);
		rx_image_free(&cov2);
	}
	if (st != RX_OK)
		goto fail;
	st = rx_image_alloc(ctx, &out->garment.mask, coverage.width, coverage.height, 1, RX_PIX_U8);
	if (st != RX_OK)
		goto fail;
	for (size_t i = 0; i < (size_t)coverage.width * coverage.height; i++)
		((uint8_t *)out->garment.mask.data)[i] =
		        ((uint8_t *)coverage.data)[i] >= 128 ? 255 : 0;
	out->garment.type = p->type;
	if (p->photo &&
	    (st = sx_photo_garment(ctx, p->photo, &coverage, &pm, &out->garment)) != RX_OK)
		goto fail;

	sx_drape_init(d, b, f, p->fold_scale, &r);
	st = sx_frame_init(ctx, &fr, p->width, p->height, p->supersample, &p->intrinsics);
	if (st != RX_OK)
		goto fail;
	fr.coverage = &coverage;
	if (tuck > 0 && !p->photo) /* a photo's hem is where the photo has it */
		fr.uv_cut_y = (f->L - 0.01 * b->k - tuck - f->origin[1]) * f->px_per_m;
	fr.turn = b->turn;
	fr.turn_x = b->x0;
	fr.turn_z = b->zc;
	sx_frame_background(&fr, wall, b->cam_h);
	st = sx_render_body(ctx, &fr, b, p->type == RX_GARMENT_PANTS);
	if (st == RX_OK && p->type == RX_GARMENT_PANTS)
		st = render_shirt(ctx, &fr, b, p, d->h_top - 0.02 * b->k);
	if (st != RX_OK)
		goto fail;
	step = 0.004 * b->k;
	st = garment_grid(ctx, d, f, step, &v, &gw, &gh, org);
	if (st != RX_OK)
		goto fail;
	for (size_t k = 0; p->photo && k < (size_t)gw * gh; k++) {
		double qx, qy;
		sx_photo_apply(&pm, v[k].uv[0], v[k].uv[1], &qx, &qy);
		v[k].uv[0] = (float)qx;
		v[k].uv[1] = (float)qy;
	}
	if (f->type != RX_GARMENT_PANTS && f->sleeve.inner_edge < 0.01)
		st = cut_grid(ctx, f, v, gw, gh, org, step, &skip);
	if (st == RX_OK && p->photo && !skip && !(skip = rx_alloc_array(1, (size_t)gw * gh)))
		st = rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory");
	if (st != RX_OK)
		goto fail;
	/* A photo's mask is only its alpha test where the procedural garment
	 * is: past the procedural outline the drape has no cloth to put it on. */
	for (size_t k = 0; p->photo && k < (size_t)gw * gh; k++)
		skip[k] |= !flat_inside(f, org[0] + (double)(k % (size_t)gw) * step,
		                        org[1] + (double)(k / (size_t)gw) * step);
	sx_raster_grid(&fr, v, gw, gh, skip, SX_MAT_GARMENT);

	{
		struct rx_scene *sc = &out->scene;
		struct sx_look lk = {b, p->other_texture ? &worn : &out->garment.image,
		                     p->noise_scale, p->seed};
		sc->width = p->width;
		sc->height = p->height;
		sc->intrinsics = p->intrinsics;
		sc->depth_unit_m = 0.001;
		sc->garment_type = p->type;
		st = sx_sensor(ctx, &fr, &lk, sc, &out->truth);
		if (st != RX_OK)
			goto fail;
		set_joints(sc, b, &fr);
		st = set_landmarks(ctx, d, f, &fr, sc, p->photo ? &pm : NULL, &out->garment,
		                   &out->truth);
		if (st != RX_OK)
			goto fail;
	}

	/* The drape on the grid, for isometry checks. */
	out->grid_w = gw;
	out->grid_h = gh;
	out->grid_step_px = step * f->px_per_m;
	out->garment_px_per_m = f->px_per_m * (p->photo ? pm.scale : 1);
	out->grid_origin_px[0] = (org[0] - f->origin[0]) * f->px_per_m;
	out->grid_origin_px[1] = (org[1] - f->origin[1]) * f->px_per_m;
	out->grid_xyz = rx_alloc_array((size_t)gw * gh * 3, sizeof(float));
	out->grid_inside = rx_alloc_array((size_t)gw * gh, 1);
	if (!out->grid_xyz || !out->grid_inside) {
		st = rx_error(ctx, RX_ERR_NOMEM, "synth: out of memory");
		goto fail;
	}
	for (size_t k = 0; k < (size_t)gw * gh; k++) {
		memcpy(&out->grid_xyz[3 * k], v[k].p, 3 * sizeof(float));
		out->grid_inside[k] = flat_inside(f, org[0] + (double)(k % gw) * step,
		                                  org[1] + (double)(k / gw) * step);
	}
	goto out;
fail:
	rx_synth_free(out);
out:
	sx_photo_free(&pm);
	free(skip);
	free(v);
	sx_frame_free(&fr);
	rx_image_free(&coverage);
	rx_image_free(&worn);
	free(b);
	free(f);
	free(d);
	return st;
}

enum rx_status rx_synth_write(struct rx_ctx *ctx, const char *dir, const struct rx_synth_out *out)
{
	char path[4096];
	enum rx_status st;

	st = rx_fs_join(ctx, path, sizeof(path), dir, "scene");
	if (st == RX_OK)
		st = rx_scene_write(ctx, path, &out->scene);
	if (st == RX_OK)
		st = rx_fs_join(ctx, path, sizeof(path), dir, "garment");
	if (st == RX_OK)
		st = rx_garment_write(ctx, path, &out->garment);
	if (st == RX_OK)
		st = rx_fs_join(ctx, path, sizeof(path), dir, "truth");
	if (st == RX_OK)
		st = rx_truth_write(ctx, path, &out->truth);
	return st;
}

void rx_synth_free(struct rx_synth_out *out)
{
	if (!out)
		return;
	rx_scene_free(&out->scene);
	rx_garment_free(&out->garment);
	rx_truth_free(&out->truth);
	free(out->grid_xyz);
	free(out->grid_inside);
	memset(out, 0, sizeof(*out));
}
