/* Masked smoothing: the CPU reference against analytic cases, and argument
 * checks and timing on every implementation (each device against the
 * reference: test 013, op "smooth"). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/vk.h"
#include "mesh/smooth.h"
#include "rxtest.h"

#define W 512
#define H 424

static uint32_t rng_state = 12345u;
static uint32_t rng(void)
{
	rng_state = rng_state * 1664525u + 1013904223u;
	return rng_state >> 8;
}

/* Depth-like: a smooth surface in mm with scattered and blocky holes (0). */
static void make_depth(struct rx_image *d)
{
	for (int y = 0; y < d->height; y++)
		for (int x = 0; x < d->width; x++) {
			double v = 1500 + 400 * sin(x / 40.0) * cos(y / 30.0) + (rng() % 21) - 10;
			int hole = rng() % 20 == 0 || (x > 200 && x < 230 && y > 100 && y < 140);
			*rx_image_u16(d, x, y) = hole ? 0 : (uint16_t)v;
		}
}

/* An ellipse with a wavy border and a round hole inside. */
static void make_mask(struct rx_image *m)
{
	for (int y = 0; y < m->height; y++)
		for (int x = 0; x < m->width; x++) {
			double dx = (x - m->width * 0.5) / (m->width * 0.4);
			double dy = (y - m->height * 0.5) / (m->height * 0.42);
			double a = atan2(dy, dx), r = sqrt(dx * dx + dy * dy);
			double hx = x - m->width * 0.6, hy = y - m->height * 0.45;
			int in = r < 1.0 + 0.08 * sin(7 * a) + 0.03 * cos(23 * a);
			in = in && hx * hx + hy * hy > 25.0 * 25.0;
			*rx_image_u8(m, x, y) = in ? (uint8_t)(1 + rng() % 255) : 0;
		}
}

static int valid_px(const struct rx_image *src, const struct rx_image *mask, int x, int y)
{
	if (mask && !*rx_image_u8(mask, x, y))
		return 0;
	return src->type != RX_PIX_U16 || *rx_image_u16(src, x, y) != 0;
}

/* The reference on analytic inputs: constants stay constant up to mask
 * edges (the point of normalising), linear ramps stay linear where the whole
 * window is valid. */
static void check_reference(struct rx_ctx *ctx, struct rx_smooth *cpu, const struct rx_image *mask)
{
	struct rx_image c, ramp, out;
	const int r = 8; /* ceil(3 * 2.5) */
	double worst = 0;
	long checked = 0;

	RXT_OK(ctx, rx_image_alloc(ctx, &c, W, H, 1, RX_PIX_U16));
	make_depth(&c);
	for (size_t i = 0; i < (size_t)W * H; i++)
		if (((uint16_t *)c.data)[i])
			((uint16_t *)c.data)[i] = 1000;
	RXT_OK(ctx, rx_smooth_masked(cpu, &c, mask, 2.5f, &out));
	for (int y = 0; out.data && y < H; y++)
		for (int x = 0; x < W; x++)
			if (valid_px(&c, mask, x, y))
				worst = fmax(worst, fabs(*rx_image_f32(&out, x, y) - 1000.0));
	RXT_CHECK(worst < 1e-3, "constant 1000 stays constant inside the mask: off by %g", worst);
	rx_image_free(&out);
	rx_image_free(&c);

	worst = 0;
	RXT_OK(ctx, rx_image_alloc(ctx, &ramp, W, H, 1, RX_PIX_F32));
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++)
			*rx_image_f32(&ramp, x, y) = 3.0f + 0.01f * x + 0.02f * y;
	RXT_OK(ctx, rx_smooth_masked(cpu, &ramp, mask, 2.5f, &out));
	for (int y = r; out.data && y < H - r; y += 3)
		for (int x = r; x < W - r; x += 3) {
			int whole = 1;
			for (int dy = -r; dy <= r && whole; dy++)
				for (int dx = -r; dx <= r && whole; dx++)
					whole = *rx_image_u8(mask, x + dx, y + dy) != 0;
			if (!whole)
				continue;
			checked++;
			double v = *rx_image_f32(&ramp, x, y);
			worst = fmax(worst, fabs(*rx_image_f32(&out, x, y) - v) / v);
		}
	RXT_CHECK(checked > 1000 && worst < 1e-6, "ramp stays linear: %ld px, rel err %g", checked,
	          worst);
	rx_image_free(&out);
	rx_image_free(&ramp);
}

/* The definition, pixel by pixel (what the reference computed before its
 * loops ran tap by tap): rows into num/den skipping invalid samples, then
 * columns; 0 outside the valid pixels. */
static void smooth_def(const struct rx_image *src, const struct rx_image *mask, float sigma,
                       float *out)
{
	const int w = src->width, h = src->height, r = (int)ceil(3.0 * (double)sigma);
	double g[64], *num = malloc(sizeof(double) * (size_t)w * (size_t)h),
	              *den = malloc(sizeof(double) * (size_t)w * (size_t)h);

	for (int k = 0; k <= r; k++)
		g[k] = exp(-(double)k * k / (2.0 * (double)sigma * (double)sigma));
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++) {
			double n = 0, d = 0;
			for (int xx = x - r < 0 ? 0 : x - r; xx <= x + r && xx < w; xx++) {
				if (!valid_px(src, mask, xx, y))
					continue;
				n += g[abs(xx - x)] * (src->type == RX_PIX_U16
				                               ? (double)*rx_image_u16(src, xx, y)
				                               : (double)*rx_image_f32(src, xx, y));
				d += g[abs(xx - x)];
			}
			num[(size_t)y * w + x] = n;
			den[(size_t)y * w + x] = d;
		}
	for (int y = 0; y < h; y++)
		for (int x = 0; x < w; x++) {
			double n = 0, d = 0;
			for (int yy = y - r < 0 ? 0 : y - r; yy <= y + r && yy < h; yy++) {
				n += g[abs(yy - y)] * num[(size_t)yy * w + x];
				d += g[abs(yy - y)] * den[(size_t)yy * w + x];
			}
			out[(size_t)y * w + x] = valid_px(src, mask, x, y) ? (float)(n / d) : 0.0f;
		}
	free(num);
	free(den);
}

/* The reference is the definition to the bit: U16 with holes and a mask,
 * float with negative and -0 samples, no mask, and images narrower and
 * shorter than the window (every tap clipped at both sides). */
static void check_definition(struct rx_ctx *ctx, struct rx_smooth *cpu,
                             const struct rx_image *depth, const struct rx_image *mask)
{
	static const int sizes[][2] = {{W, H}, {1, 1}, {3, 40}, {40, 3}, {7, 9}, {13, 1}};
	long diff = 0, total = 0;

	for (size_t c = 0; c < sizeof(sizes) / sizeof(sizes[0]); c++)
		for (int kind = 0; kind < 3; kind++) {
			const int w = sizes[c][0], h = sizes[c][1];
			struct rx_image src, m, out = {0};
			float *want = malloc(sizeof(float) * (size_t)w * (size_t)h);
			RXT_OK(ctx, rx_image_alloc(ctx, &src, w, h, 1,
			                           kind == 1 ? RX_PIX_F32 : RX_PIX_U16));
			RXT_OK(ctx, rx_image_alloc(ctx, &m, w, h, 1, RX_PIX_U8));
			for (int y = 0; y < h; y++)
				for (int x = 0; x < w; x++) {
					*rx_image_u8(&m, x, y) = *rx_image_u8(mask, x, y);
					if (kind == 1)
						*rx_image_f32(&src, x, y) =
						        (x + y) % 5 == 0 ? -0.0f
						                         : (float)(*rx_image_u16(
						                                   depth, x, y)) -
						                                   1500.0f;
					else
						*rx_image_u16(&src, x, y) =
						        *rx_image_u16(depth, x, y);
				}
			for (int k = 0; k < 2 && want; k++) {
				const float sigma = k ? 4.0f : 1.5f;
				const struct rx_image *mk = kind == 2 ? NULL : &m;
				smooth_def(&src, mk, sigma, want);
				RXT_OK(ctx, rx_smooth_masked(cpu, &src, mk, sigma, &out));
				for (size_t i = 0; out.data && i < (size_t)w * (size_t)h;
				     i++, total++)
					diff += memcmp((float *)out.data + i, want + i,
					               sizeof(float)) != 0;
				rx_image_free(&out);
			}
			free(want);
			rx_image_free(&src);
			rx_image_free(&m);
		}
	RXT_CHECK(diff == 0 && total > 2 * W * H, "the definition's bits: %ld of %ld pixels differ",
	          diff, total);
}

static void check_args(struct rx_ctx *ctx, struct rx_smooth *s, const struct rx_image *depth,
                       const struct rx_image *mask)
{
	struct rx_image out = {0}, u8, rgb, small;
	enum rx_status st;

	RXT_CHECK(rx_smooth_masked(s, depth, mask, 0.0f, &out) == RX_ERR_INVALID_ARG, "sigma 0");
	RXT_CHECK(out.data == NULL, "no output on error");
	RXT_CHECK(rx_smooth_masked(s, depth, mask, NAN, &out) == RX_ERR_INVALID_ARG, "sigma NaN");
	RXT_CHECK(rx_smooth_masked(s, depth, mask, -1.0f, &out) == RX_ERR_INVALID_ARG, "sigma -1");
	st = rx_smooth_masked(s, depth, mask, 64.5f, &out);
	RXT_CHECK(st == RX_ERR_LIMIT && strstr(rx_ctx_errmsg(ctx), "sigma"), "sigma 64.5: %s",
	          rx_ctx_errmsg(ctx));
	RXT_CHECK(rx_smooth_masked(s, NULL, mask, 2.0f, &out) == RX_ERR_INVALID_ARG, "NULL src");
	RXT_CHECK(rx_smooth_masked(s, depth, mask, 2.0f, NULL) == RX_ERR_INVALID_ARG, "NULL out");
	RXT_CHECK(rx_smooth_masked(NULL, depth, mask, 2.0f, &out) == RX_ERR_INVALID_ARG, "NULL s");
	RXT_CHECK(rx_smooth_masked(s, depth, depth, 2.0f, &out) == RX_ERR_UNSUPPORTED,
	          "U16 mask: %s", rx_ctx_errmsg(ctx));
	RXT_OK(ctx, rx_image_alloc(ctx, &small, W / 2, H, 1, RX_PIX_U8));
	st = rx_smooth_masked(s, depth, &small, 2.0f, &out);
	RXT_CHECK(st == RX_ERR_INVALID_ARG && strstr(rx_ctx_errmsg(ctx), "sizes must match"),
	          "mask size: %s", rx_ctx_errmsg(ctx));
	rx_image_free(&small);
	RXT_OK(ctx, rx_image_alloc(ctx, &u8, W, H, 1, RX_PIX_U8));
	RXT_CHECK(rx_smooth_masked(s, &u8, mask, 2.0f, &out) == RX_ERR_UNSUPPORTED, "U8 src");
	rx_image_free(&u8);
	RXT_OK(ctx, rx_image_alloc(ctx, &rgb, W, H, 3, RX_PIX_F32));
	st = rx_smooth_masked(s, &rgb, mask, 2.0f, &out);
	RXT_CHECK(st == RX_ERR_UNSUPPORTED && strstr(rx_ctx_errmsg(ctx), "channels"),
	          "3 channels: %s", rx_ctx_errmsg(ctx));
	rx_image_free(&rgb);
	RXT_CHECK(out.data == NULL, "still no output");
}

struct inputs {
	struct rx_image depth, mask;
};

/* Runs impl's argument checks and times it; 0 when the implementation is
 * not available here. */
static int run_impl(struct rx_ctx *ctx, enum rx_impl impl, struct inputs *in)
{
	const char *name = rx_impl_name(impl);
	struct rx_smooth *s = NULL;
	struct rx_image out = {0};
	enum rx_status st;
	double t0, best = 1e30;

	st = rx_smooth_create(ctx, impl, &s);
	if (st == RX_ERR_NO_DEVICE) {
		fprintf(stderr, "SKIP %s: %s\n", name, rx_ctx_errmsg(ctx));
		return 0;
	}
	RXT_CHECK(st == RX_OK, "%s: create: %s", name, rx_ctx_errmsg(ctx));
	if (st != RX_OK)
		return 1; /* counted as run: the failure above fails the test */
	RXT_CHECK(!strcmp(rx_smooth_name(s), name), "name %s", rx_smooth_name(s));
	check_args(ctx, s, &in->depth, &in->mask);
	for (int rep = 0; rep < 5; rep++) {
		t0 = rx_now_ms();
		st = rx_smooth_masked(s, &in->depth, &in->mask, 2.5f, &out);
		best = fmin(best, rx_now_ms() - t0);
		rx_image_free(&out);
	}
	fprintf(stderr, "time %s: depth 512x424 U16, sigma 2.5: best of 5 %.2f ms\n", name, best);
	if (impl == RX_IMPL_VULKAN) {
		struct rx_vk *vk;
		if (rx_vk_get(ctx, &vk) == RX_OK)
			RXT_CHECK(rx_vk_validation_count(vk) == 0,
			          "vulkan validation messages: %lu", rx_vk_validation_count(vk));
	}
	rx_smooth_destroy(s);
	return 1;
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_smooth *cpu = NULL, *bad = NULL;
	struct inputs in;
	int devices = 0;

	memset(&in, 0, sizeof(in));
	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_OK(ctx, rx_image_alloc(ctx, &in.depth, W, H, 1, RX_PIX_U16));
	RXT_OK(ctx, rx_image_alloc(ctx, &in.mask, W, H, 1, RX_PIX_U8));
	RXT_REQUIRE(in.depth.data && in.mask.data, "inputs");
	make_depth(&in.depth);
	make_mask(&in.mask);

	RXT_CHECK(rx_smooth_create(ctx, (enum rx_impl)42, &bad) == RX_ERR_INVALID_ARG,
	          "unknown impl");
	RXT_OK(ctx, rx_smooth_create(ctx, RX_IMPL_CPU, &cpu));
	RXT_REQUIRE(cpu != NULL, "cpu");
	check_reference(ctx, cpu, &in.mask);
	check_definition(ctx, cpu, &in.depth, &in.mask);
	check_args(ctx, cpu, &in.depth, &in.mask);
	run_impl(ctx, RX_IMPL_CPU, &in); /* timing */
	devices += run_impl(ctx, RX_IMPL_OPENCL, &in);
	devices += run_impl(ctx, RX_IMPL_VULKAN, &in);

	rx_smooth_destroy(cpu);
	{
		struct rx_image *all[] = {&in.depth, &in.mask};
		for (size_t i = 0; i < sizeof(all) / sizeof(all[0]); i++)
			rx_image_free(all[i]);
	}
	rx_ctx_destroy(ctx);
	if (!rxt_failures && devices == 0)
		RXT_SKIP("no device implementation ran (see SKIP lines above)");
	return rxt_done();
}
