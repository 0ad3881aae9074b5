/* The renderer on synthetic scenes: the CPU reference's behaviour, Vulkan
 * against it (PSNR over the garment, outside pixels untouched, zero
 * validation messages), the ground-truth render against the scene's own
 * colour, and inputs the renderer must survive. */
#include <string.h>

#include "core/vk.h"
#include "render/render.h"
#include "rxtest.h"
#include "synth/synth.h"

/* PSNR (dB) of a against b over mask pixels; INFINITY when equal. */
static double psnr_mask(const struct rx_image *a, const struct rx_image *b,
                        const struct rx_image *m)
{
	double se = 0;
	size_t n = 0;

	for (int y = 0; y < m->height; y++)
		for (int x = 0; x < m->width; x++) {
			if (!*rx_image_u8(m, x, y))
				continue;
			for (int c = 0; c < 3; c++) {
				double d =
				        (double)rx_image_u8(a, x, y)[c] - rx_image_u8(b, x, y)[c];
				se += d * d;
			}
			n += 3;
		}
	return se == 0 || n == 0 ? INFINITY : 10.0 * log10(255.0 * 255.0 * (double)n / se);
}

/* Pixels outside the mask that differ between a and b. */
static size_t outside_diff(const struct rx_image *a, const struct rx_image *b,
                           const struct rx_image *m)
{
	size_t bad = 0;

	for (int y = 0; y < m->height; y++)
		for (int x = 0; x < m->width; x++)
			if (!*rx_image_u8(m, x, y))
				bad += memcmp(rx_image_u8(a, x, y), rx_image_u8(b, x, y), 3) != 0;
	return bad;
}

static size_t mask_count(const struct rx_image *m)
{
	size_t n = 0;
	for (size_t i = 0; i < (size_t)m->width * m->height; i++)
		n += ((const uint8_t *)m->data)[i] != 0;
	return n;
}

struct frame {
	struct rx_image out, shade;
	struct rx_render_info info;
	enum rx_status st;
};

static void frame_free(struct frame *f)
{
	rx_image_free(&f->out);
	rx_image_free(&f->shade);
}

static void render_p(struct rx_render *r, const struct rx_scene *s, const struct rx_render_mesh *m,
                     const struct rx_render_params *p, struct frame *f)
{
	memset(f, 0, sizeof(*f));
	f->st = rx_render_frame(r, s, m, p, &f->out, &f->shade, &f->info);
}

static void render(struct rx_render *r, const struct rx_scene *s, const struct rx_render_mesh *m,
                   struct frame *f)
{
	render_p(r, s, m, NULL, f);
}

/* Every pixel of a render is either the input (outside the mask) or finite
 * colour; the shading map within its clamp. */
static void check_sane(const char *what, const struct rx_scene *s, const struct frame *f)
{
	struct rx_render_params p;
	size_t bad = 0;

	rx_render_defaults(&p);
	RXT_CHECK(f->st == RX_OK && f->out.data, "%s: rendered", what);
	if (!f->out.data)
		return;
	RXT_CHECK(f->out.width == s->width && f->out.height == s->height && f->out.channels == 3,
	          "%s: size", what);
	RXT_CHECK(outside_diff(&f->out, &s->color, &s->mask) == 0, "%s: outside the mask changed",
	          what);
	for (size_t i = 0; i < (size_t)s->width * s->height; i++) {
		float v = ((float *)f->shade.data)[i];
		bad += !(v >= p.shade_min && v <= p.shade_max);
	}
	RXT_CHECK(bad == 0, "%s: %zu shading values outside the clamp", what, bad);
}

/* Vulkan against the CPU reference on one case. */
static void compare(const char *what, const struct rx_scene *s, const struct frame *cpu,
                    const struct frame *gpu)
{
	double p, worst_s = 0;

	if (cpu->st != RX_OK || gpu->st != RX_OK || !cpu->out.data || !gpu->out.data)
		return;
	p = psnr_mask(&gpu->out, &cpu->out, &s->mask);
	for (size_t i = 0; i < (size_t)s->width * s->height; i++)
		worst_s = fmax(worst_s,
		               fabs(((float *)gpu->shade.data)[i] - ((float *)cpu->shade.data)[i]));
	fprintf(stderr, "%s: vulkan vs cpu PSNR %.2f dB over the garment, shading max diff %.2g\n",
	        what, p, worst_s);
	RXT_CHECK(p >= 40.0, "%s: vulkan vs cpu PSNR %.2f dB < 40", what, p);
	RXT_CHECK(worst_s < 1e-3, "%s: shading maps differ by %g", what, worst_s);
	RXT_CHECK(gpu->info.shading == cpu->info.shading &&
	                  gpu->info.triangles_dropped == cpu->info.triangles_dropped,
	          "%s: same shading mode and drops", what);
	RXT_CHECK(outside_diff(&gpu->out, &cpu->out, &s->mask) == 0, "%s: outside", what);
}

enum { C_IR, C_NO_IR, C_IR_ZERO, C_BAD_UV, C_BAD_MESH, C_FLAT, C_WRONG_TEX, N_CASES };
static const char *const case_names[N_CASES] = {
        "ir", "no ir", "ir all zero", "bad mapping", "bad mesh", "flat shading", "mirrored photo"};

/* The inputs of every case of one scene. */
struct scene_case {
	struct rx_synth_out so;
	struct rx_image ir_zero, bad_uv, mirrored;
	struct rx_render_mesh_buf mesh, bad_uv_mesh, bad_mesh;
};

static enum rx_status make_cases(struct rx_ctx *ctx, enum rx_garment_type type, uint64_t seed,
                                 struct scene_case *c)
{
	const struct rx_scene *s = &c->so.scene;
	const struct rx_image *photo = &c->so.garment.image;
	struct rx_synth_params p;
	enum rx_status st;
	size_t k = 0;

	memset(c, 0, sizeof(*c));
	rx_synth_defaults(&p, type, seed);
	if ((st = rx_synth_generate(ctx, &p, &c->so)) != RX_OK)
		return st;
	if ((st = rx_render_mesh_from_uv(ctx, s, &c->so.truth.uv, photo->width, photo->height,
	                                 &c->mesh)) != RX_OK)
		return st;
	if ((st = rx_image_alloc(ctx, &c->ir_zero, s->width, s->height, 1, RX_PIX_U16)) != RX_OK)
		return st;
	/* A mapping with NaN in one band of rows, coordinates far outside the
	 * photo in another, and a flag that is neither 0 nor 1 in a third. */
	if ((st = rx_image_alloc(ctx, &c->bad_uv, s->width, s->height, 3, RX_PIX_F32)) != RX_OK)
		return st;
	memcpy(c->bad_uv.data, c->so.truth.uv.data, rx_image_bytes(&c->bad_uv));
	for (int y = 0; y < s->height; y++)
		for (int x = 0; x < s->width; x++) {
			float *u = rx_image_f32(&c->bad_uv, x, y);
			if (u[2] != 1.0f)
				continue;
			if (y % 40 < 5)
				u[0] = NAN;
			else if (y % 40 < 10)
				u[1] = 1e9f;
			else if (y % 40 < 12)
				u[2] = 0.5f;
		}
	if ((st = rx_render_mesh_from_uv(ctx, s, &c->bad_uv, photo->width, photo->height,
	                                 &c->bad_uv_mesh)) != RX_OK)
		return st;
	/* A mesh built fine, then spoiled: NaN and behind-camera vertices, uv
	 * far outside the photo (clamped), indices past the end. */
	if ((st = rx_render_mesh_from_uv(ctx, s, &c->so.truth.uv, photo->width, photo->height,
	                                 &c->bad_mesh)) != RX_OK)
		return st;
	for (size_t i = 0; i < c->bad_mesh.mesh.n_vertices; i += 97, k++) {
		if (k % 4 == 0)
			c->bad_mesh.xyz[3 * i] = NAN;
		else if (k % 4 == 1)
			c->bad_mesh.xyz[3 * i + 2] = -1.0f;
		else if (k % 4 == 2)
			c->bad_mesh.uv[2 * i] = -5000.0f;
		else
			c->bad_mesh.uv[2 * i + 1] = INFINITY;
	}
	for (size_t t = 0; t < c->bad_mesh.mesh.n_triangles; t += 501)
		c->bad_mesh.tri[3 * t + 1] = (uint32_t)c->bad_mesh.mesh.n_vertices + (uint32_t)t;
	if ((st = rx_image_alloc(ctx, &c->mirrored, photo->width, photo->height, 3, RX_PIX_U8)) !=
	    RX_OK)
		return st;
	for (int y = 0; y < photo->height; y++)
		for (int x = 0; x < photo->width; x++)
			memcpy(rx_image_u8(&c->mirrored, x, y),
			       rx_image_u8(photo, photo->width - 1 - x, y), 3);
	return RX_OK;
}

static void free_cases(struct scene_case *c)
{
	rx_synth_free(&c->so);
	rx_image_free(&c->ir_zero);
	rx_image_free(&c->bad_uv);
	rx_image_free(&c->mirrored);
	rx_render_mesh_free(&c->mesh);
	rx_render_mesh_free(&c->bad_uv_mesh);
	rx_render_mesh_free(&c->bad_mesh);
}

/* Renders every case of c with r into f[]. */
static void render_cases(struct rx_ctx *ctx, struct rx_render *r, struct scene_case *c,
                         struct frame f[N_CASES])
{
	struct rx_scene s = c->so.scene; /* shallow: cases swap the IR */

	RXT_OK(ctx, rx_render_set_garment(r, &c->so.garment.image));
	render(r, &s, &c->mesh.mesh, &f[C_IR]);
	s.ir.data = NULL;
	render(r, &s, &c->mesh.mesh, &f[C_NO_IR]);
	s.ir = c->ir_zero;
	render(r, &s, &c->mesh.mesh, &f[C_IR_ZERO]);
	s.ir = c->so.scene.ir;
	render(r, &s, &c->bad_uv_mesh.mesh, &f[C_BAD_UV]);
	render(r, &s, &c->bad_mesh.mesh, &f[C_BAD_MESH]);
	{
		/* gamma -> 0: S = gain everywhere, the photo without the folds. */
		struct rx_render_params p;
		rx_render_defaults(&p);
		p.gamma = 1e-6f;
		render_p(r, &s, &c->mesh.mesh, &p, &f[C_FLAT]);
	}
	RXT_OK(ctx, rx_render_set_garment(r, &c->mirrored));
	render(r, &s, &c->mesh.mesh, &f[C_WRONG_TEX]);
	{
		/* The kept pyramid: the first photo again (built anew), then once
		 * more (the same photo: kept), each the first frame's bytes. */
		struct frame again;
		for (int k = 0; k < 2; k++) {
			RXT_OK(ctx, rx_render_set_garment(r, &c->so.garment.image));
			render(r, &s, &c->mesh.mesh, &again);
			RXT_CHECK(again.st == RX_OK && f[C_IR].st == RX_OK &&
			                  !memcmp(again.out.data, f[C_IR].out.data,
			                          rx_image_bytes(&f[C_IR].out)),
			          "%s: the photo set again (%s) renders as the first time",
			          rx_render_name(r), k ? "kept" : "rebuilt");
			frame_free(&again);
		}
	}
	for (int k = 0; k < N_CASES; k++)
		RXT_CHECK(f[k].st == RX_OK, "%s %s: %s", rx_render_name(r), case_names[k],
		          rx_ctx_errmsg(ctx));
}

/* What the reference must do on one scene's cases. */
static void check_cpu_cases(const char *scene, struct scene_case *c, struct frame f[N_CASES])
{
	const struct rx_scene *s = &c->so.scene;
	const size_t n_mask = mask_count(&s->mask);
	char what[96];
	size_t below = 0, at_or_below = 0, with_ir = 0, kept = 0, band = 0;
	double gt, gt_lambert, wrong, flat;
	struct rx_render_params p;
	float gain;

	rx_render_defaults(&p);
	gain = p.gain; /* S at the median IR */
	for (int k = 0; k < N_CASES; k++) {
		snprintf(what, sizeof(what), "%s cpu %s", scene, case_names[k]);
		check_sane(what, s, &f[k]);
	}
	if (!f[C_IR].out.data || !f[C_NO_IR].out.data || !f[C_IR_ZERO].out.data ||
	    !f[C_BAD_UV].out.data || !f[C_BAD_MESH].out.data || !f[C_WRONG_TEX].out.data ||
	    !f[C_FLAT].out.data)
		return;
	RXT_CHECK(f[C_IR].info.shading == RX_RENDER_SHADE_IR && f[C_IR].info.ir_median > 0,
	          "%s: IR shading", scene);
	RXT_CHECK(f[C_NO_IR].info.shading == RX_RENDER_SHADE_LAMBERT &&
	                  f[C_IR_ZERO].info.shading == RX_RENDER_SHADE_LAMBERT,
	          "%s: Lambert without usable IR", scene);
	RXT_CHECK(!memcmp(f[C_NO_IR].out.data, f[C_IR_ZERO].out.data, rx_image_bytes(&s->color)),
	          "%s: IR all zero renders as no IR", scene);
	RXT_CHECK(f[C_IR].info.pixels_drawn + f[C_IR].info.pixels_filled >= n_mask * 97 / 100,
	          "%s: %zu drawn + %zu filled of %zu garment pixels", scene,
	          f[C_IR].info.pixels_drawn, f[C_IR].info.pixels_filled, n_mask);
	/* S = gain exactly at the median: half the garment pixels with an IR
	 * reading (those with a smoothed value) lie below it, half above. */
	for (size_t i = 0; i < (size_t)s->width * s->height; i++) {
		float v = ((float *)f[C_IR].shade.data)[i];
		if (!((uint8_t *)s->mask.data)[i] || !((uint16_t *)s->ir.data)[i])
			continue;
		with_ir++;
		below += v < gain;
		at_or_below += v <= gain;
	}
	RXT_CHECK(below <= (with_ir + 1) / 2 && at_or_below >= with_ir / 2 &&
	                  below + 20 >= with_ir / 2 && below > 0,
	          "%s: median normalisation: %zu (<=: %zu) of %zu pixels with IR darkened", scene,
	          below, at_or_below, with_ir);
	/* The shading model is the only difference from the scene's colour. */
	gt = psnr_mask(&f[C_IR].out, &s->color, &s->mask);
	gt_lambert = psnr_mask(&f[C_NO_IR].out, &s->color, &s->mask);
	wrong = psnr_mask(&f[C_WRONG_TEX].out, &s->color, &s->mask);
	flat = psnr_mask(&f[C_FLAT].out, &s->color, &s->mask);
	fprintf(stderr,
	        "%s: ground-truth render vs scene colour: PSNR %.2f dB (IR shading), %.2f dB "
	        "(Lambert), %.2f dB (flat: no shading); mirrored photo %.2f dB\n",
	        scene, gt, gt_lambert, flat, wrong);
	RXT_CHECK(gt >= flat + 2.0, "%s: IR shading helps: %.2f dB vs flat %.2f dB", scene, gt,
	          flat);
	/* Measured (seeds 1-3): IR 23.8-24.9 dB, Lambert 21.4-24.1 dB. */
	RXT_CHECK(gt >= 22.0 && gt_lambert >= 20.0, "%s: ground truth PSNR %.2f / %.2f dB", scene,
	          gt, gt_lambert);
	RXT_CHECK(gt >= wrong + 3.0, "%s: the mapping matters: %.2f vs mirrored %.2f dB", scene, gt,
	          wrong);
	/* Invalid mapping bands: pixels two rows or more from a valid row keep the frame. */
	for (int y = 0; y < s->height; y++)
		for (int x = 0; x < s->width; x++) {
			int r = y % 40;
			if (!(r >= 2 && r <= 3) && !(r >= 7 && r <= 8))
				continue;
			if (!*rx_image_u8(&s->mask, x, y))
				continue;
			band++;
			kept += !memcmp(rx_image_u8(&f[C_BAD_UV].out, x, y),
			                rx_image_u8(&s->color, x, y), 3);
		}
	RXT_CHECK(band > 100 && kept == band,
	          "%s: %zu of %zu pixels with an invalid mapping kept the frame", scene, kept,
	          band);
	RXT_CHECK(f[C_BAD_UV].info.pixels_drawn < f[C_IR].info.pixels_drawn * 9 / 10,
	          "%s: bad mapping draws fewer pixels", scene);
	RXT_CHECK(f[C_BAD_MESH].info.triangles_dropped >= c->bad_mesh.mesh.n_triangles / 501,
	          "%s: bad mesh: %zu triangles dropped", scene,
	          f[C_BAD_MESH].info.triangles_dropped);
}

/* The CPU renderer splits a frame over the context's threads: 1 and 5 (an
 * odd split of the rows) give the bytes of the default context's frames. */
static void check_threads(const char *scene, struct scene_case *c, struct frame fc[N_CASES])
{
	static const int threads[] = {1, 5};

	for (size_t t = 0; t < sizeof(threads) / sizeof(threads[0]); t++) {
		struct rx_ctx *ctx = NULL;
		struct rx_render *r = NULL;
		struct frame f[N_CASES];

		RXT_CHECK(rx_ctx_create(&ctx) == RX_OK, "context");
		if (!ctx)
			continue;
		rx_ctx_set_threads(ctx, threads[t]);
		RXT_OK(ctx, rx_render_create(ctx, RX_IMPL_CPU, &r));
		if (r) {
			render_cases(ctx, r, c, f);
			for (int i = 0; i < N_CASES; i++) {
				RXT_CHECK(f[i].st == fc[i].st &&
				                  (fc[i].st != RX_OK ||
				                   (f[i].out.data && fc[i].out.data &&
				                    !memcmp(f[i].out.data, fc[i].out.data,
				                            rx_image_bytes(&fc[i].out)) &&
				                    !memcmp(f[i].shade.data, fc[i].shade.data,
				                            rx_image_bytes(&fc[i].shade)) &&
				                    f[i].info.pixels_drawn ==
				                            fc[i].info.pixels_drawn &&
				                    f[i].info.triangles_dropped ==
				                            fc[i].info.triangles_dropped)),
				          "%s %s: %d threads differ from the default", scene,
				          case_names[i], threads[t]);
				frame_free(&f[i]);
			}
		}
		rx_render_destroy(r);
		rx_ctx_destroy(ctx);
	}
}

static void check_args(struct rx_ctx *ctx, struct scene_case *c)
{
	struct rx_render *r = NULL;
	struct rx_image out = {0};
	struct rx_scene s = c->so.scene;
	struct rx_render_params p;

	RXT_CHECK(rx_render_create(ctx, RX_IMPL_OPENCL, &r) == RX_ERR_INVALID_ARG && !r,
	          "no opencl renderer");
	RXT_CHECK(rx_render_create(ctx, RX_IMPL_CPU, NULL) == RX_ERR_INVALID_ARG, "NULL out");
	RXT_OK(ctx, rx_render_create(ctx, RX_IMPL_CPU, &r));
	if (!r)
		return;
	RXT_CHECK(rx_render_frame(r, &s, &c->mesh.mesh, NULL, &out, NULL, NULL) ==
	                          RX_ERR_INVALID_ARG &&
	                  strstr(rx_ctx_errmsg(ctx), "garment"),
	          "no garment set: %s", rx_ctx_errmsg(ctx));
	RXT_CHECK(rx_render_set_garment(r, &c->so.scene.depth) == RX_ERR_INVALID_ARG, "U16 photo");
	RXT_OK(ctx, rx_render_set_garment(r, &c->so.garment.image));
	RXT_CHECK(rx_render_frame(r, NULL, &c->mesh.mesh, NULL, &out, NULL, NULL) ==
	                  RX_ERR_INVALID_ARG,
	          "NULL scene");
	RXT_CHECK(rx_render_frame(r, &s, NULL, NULL, &out, NULL, NULL) == RX_ERR_INVALID_ARG,
	          "NULL mesh");
	RXT_CHECK(rx_render_frame(r, &s, &c->mesh.mesh, NULL, NULL, NULL, NULL) ==
	                  RX_ERR_INVALID_ARG,
	          "NULL out");
	s.mask.data = NULL;
	RXT_CHECK(rx_render_frame(r, &s, &c->mesh.mesh, NULL, &out, NULL, NULL) ==
	                          RX_ERR_INVALID_ARG &&
	                  strstr(rx_ctx_errmsg(ctx), "mask"),
	          "no mask: %s", rx_ctx_errmsg(ctx));
	s = c->so.scene;
	rx_render_defaults(&p);
	p.gamma = 0;
	RXT_CHECK(rx_render_frame(r, &s, &c->mesh.mesh, &p, &out, NULL, NULL) == RX_ERR_INVALID_ARG,
	          "gamma 0");
	rx_render_defaults(&p);
	p.shade_max = NAN;
	RXT_CHECK(rx_render_frame(r, &s, &c->mesh.mesh, &p, &out, NULL, NULL) == RX_ERR_INVALID_ARG,
	          "shade_max NaN");
	RXT_CHECK(out.data == NULL, "no output on error");
	rx_render_destroy(r);
}

int main(void)
{
	static const struct {
		const char *name;
		enum rx_garment_type type;
		uint64_t seed;
	} scenes[] = {{"tshirt/1", RX_GARMENT_TSHIRT, 1},
	              {"pants/2", RX_GARMENT_PANTS, 2},
	              {"longsleeve/3", RX_GARMENT_LONGSLEEVE, 3}};
	struct rx_ctx *ctx = NULL;
	struct rx_render *cpu = NULL, *gpu = NULL;
	struct frame fc[N_CASES], fg[N_CASES];
	struct scene_case c;
	enum rx_status st;
	char what[96];

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_OK(ctx, rx_render_create(ctx, RX_IMPL_CPU, &cpu));
	RXT_REQUIRE(cpu != NULL, "cpu renderer");
	st = rx_render_create(ctx, RX_IMPL_VULKAN, &gpu);
	if (st == RX_ERR_NO_DEVICE)
		fprintf(stderr, "SKIP vulkan: %s\n", rx_ctx_errmsg(ctx));
	else
		RXT_CHECK(st == RX_OK && gpu, "vulkan renderer: %s", rx_ctx_errmsg(ctx));
	for (size_t k = 0; k < sizeof(scenes) / sizeof(scenes[0]); k++) {
		st = make_cases(ctx, scenes[k].type, scenes[k].seed, &c);
		RXT_CHECK(st == RX_OK, "%s: inputs: %s", scenes[k].name, rx_ctx_errmsg(ctx));
		if (st == RX_OK) {
			fprintf(stderr, "%s: mesh %zu vertices, %zu triangles\n", scenes[k].name,
			        c.mesh.mesh.n_vertices, c.mesh.mesh.n_triangles);
			if (k == 0)
				check_args(ctx, &c);
			render_cases(ctx, cpu, &c, fc);
			check_cpu_cases(scenes[k].name, &c, fc);
			check_threads(scenes[k].name, &c, fc);
			if (gpu) {
				render_cases(ctx, gpu, &c, fg);
				for (int i = 0; i < N_CASES; i++) {
					snprintf(what, sizeof(what), "%s %s", scenes[k].name,
					         case_names[i]);
					check_sane(what, &c.so.scene, &fg[i]);
					compare(what, &c.so.scene, &fc[i], &fg[i]);
					frame_free(&fg[i]);
				}
			}
			for (int i = 0; i < N_CASES; i++)
				frame_free(&fc[i]);
		}
		free_cases(&c);
	}
	if (gpu) {
		struct rx_vk *vk;
		if (rx_vk_get(ctx, &vk) == RX_OK) {
			fprintf(stderr, "vulkan validation: %s, %lu messages\n",
			        rx_vk_validation_enabled(vk) ? "on" : "off",
			        rx_vk_validation_count(vk));
			RXT_CHECK(rx_vk_validation_count(vk) == 0,
			          "vulkan validation messages: %lu", rx_vk_validation_count(vk));
		}
	}
	rx_render_destroy(gpu);
	rx_render_destroy(cpu);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
