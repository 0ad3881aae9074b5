/* The renderer on analytic cases, on every implementation: a plane facing
 * the camera (coverage without holes, Lambert, colour), overlapping quads
 * (the depth test, independent of triangle order; equal depth goes to the
 * lower index), an empty mask. Run after a larger frame on the same
 * renderer, so buffers kept from it are reused for a smaller one. */
#include <string.h>

#include "core/vk.h"
#include "render/render.h"
#include "rxtest.h"

#define W 160
#define H 120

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

/* A flat wall at 1.5 m facing the camera, a rectangle of garment, mapped
 * affinely onto a one-colour photo: the raster must cover every pixel of the
 * rectangle (drawn or filled), Lambert must be ~1 (facing the light) and the
 * colour the photo's. */
static void check_plane(struct rx_ctx *ctx, struct rx_render *r)
{
	struct rx_scene s;
	struct rx_image uv = {0}, photo = {0}, out = {0}, shade = {0};
	struct rx_render_mesh_buf mb;
	struct rx_render_info info;
	size_t wrong = 0, inside = 0;
	float smin = 9, smax = 0;

	memset(&s, 0, sizeof(s));
	s.width = W;
	s.height = H;
	s.intrinsics = (struct rx_intrinsics){120, 120, 79.5, 59.5};
	s.depth_unit_m = 0.001;
	RXT_OK(ctx, rx_image_alloc(ctx, &s.color, W, H, 3, RX_PIX_U8));
	RXT_OK(ctx, rx_image_alloc(ctx, &s.depth, W, H, 1, RX_PIX_U16));
	RXT_OK(ctx, rx_image_alloc(ctx, &s.mask, W, H, 1, RX_PIX_U8));
	RXT_OK(ctx, rx_image_alloc(ctx, &uv, W, H, 3, RX_PIX_F32));
	RXT_OK(ctx, rx_image_alloc(ctx, &photo, 64, 64, 3, RX_PIX_U8));
	if (!s.color.data || !s.depth.data || !s.mask.data || !uv.data || !photo.data)
		goto done;
	memset(s.color.data, 7, rx_image_bytes(&s.color));
	for (size_t i = 0; i < 64 * 64; i++)
		memcpy((uint8_t *)photo.data + 3 * i, (uint8_t[]){200, 100, 50}, 3);
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++) {
			int in = x >= 30 && x < 130 && y >= 20 && y < 100;
			*rx_image_u16(&s.depth, x, y) = 1500;
			*rx_image_u8(&s.mask, x, y) = in ? 255 : 0;
			float *u = rx_image_f32(&uv, x, y);
			u[0] = in ? (float)(x - 30) * 0.6f : 0;
			u[1] = in ? (float)(y - 20) * 0.7f : 0;
			u[2] = in;
		}
	RXT_OK(ctx, rx_render_mesh_from_uv(ctx, &s, &uv, 64, 64, &mb));
	RXT_CHECK(mb.mesh.n_vertices == 100 * 80 && mb.mesh.n_triangles == 2 * 99 * 79,
	          "plane mesh %zu vertices %zu triangles", mb.mesh.n_vertices, mb.mesh.n_triangles);
	RXT_OK(ctx, rx_render_set_garment(r, &photo));
	RXT_OK(ctx, rx_render_frame(r, &s, &mb.mesh, NULL, &out, &shade, &info));
	if (out.data && shade.data) {
		RXT_CHECK(info.shading == RX_RENDER_SHADE_LAMBERT, "no IR: Lambert");
		RXT_CHECK(info.pixels_drawn + info.pixels_filled == 100 * 80 &&
		                  info.pixels_drawn >= 99 * 79,
		          "%s plane: %zu drawn + %zu filled of %d", rx_render_name(r),
		          info.pixels_drawn, info.pixels_filled, 100 * 80);
		for (int y = 20; y < 100; y++)
			for (int x = 30; x < 130; x++) {
				float sv = *rx_image_f32(&shade, x, y);
				const uint8_t *o = rx_image_u8(&out, x, y);
				int edge = x == 30 || x == 129 || y == 20 || y == 99;
				smin = fminf(smin, sv);
				smax = fmaxf(smax, sv);
				inside++;
				for (int c = 0; c < 3 && !edge; c++) {
					int want = (int)floorf((float)(c == 0   ? 200
					                               : c == 1 ? 100
					                                        : 50) *
					                               sv +
					                       0.5f);
					wrong += abs(o[c] - want) > 1;
				}
			}
		/* cos to the camera: 1 on axis, ~0.87 at the rectangle's corners. */
		RXT_CHECK(smin > 0.88f && smax <= 1.0f, "%s plane Lambert in [%g, %g]",
		          rx_render_name(r), (double)smin, (double)smax);
		RXT_CHECK(wrong == 0, "%s plane: %zu interior samples off the photo colour x S",
		          rx_render_name(r), wrong);
		RXT_CHECK(outside_diff(&out, &s.color, &s.mask) == 0, "plane: outside untouched");
	}
	rx_image_free(&out);
	rx_image_free(&shade);
	/* No garment pixel at all: the frame comes back as it was, S = 1. */
	memset(s.mask.data, 0, rx_image_bytes(&s.mask));
	RXT_OK(ctx, rx_render_frame(r, &s, &mb.mesh, NULL, &out, &shade, &info));
	if (out.data && shade.data) {
		size_t not_one = 0;
		for (size_t i = 0; i < (size_t)W * H; i++)
			not_one += ((float *)shade.data)[i] != 1.0f;
		RXT_CHECK(!memcmp(out.data, s.color.data, rx_image_bytes(&out)) && not_one == 0 &&
		                  info.pixels_drawn == 0,
		          "%s: empty mask: frame unchanged, S = 1", rx_render_name(r));
	}
	rx_render_mesh_free(&mb);
done:
	rx_image_free(&out);
	rx_image_free(&shade);
	rx_image_free(&uv);
	rx_image_free(&photo);
	rx_scene_free(&s);
}

/* Quad corners (pixel x0..x1, y0..y1) back-projected at z, uv constant. */
static void quad(const struct rx_scene *s, float x0, float y0, float x1, float y1, float z, float u,
                 float *xyz, float *uv, uint32_t base, uint32_t *tri)
{
	const float px[4][2] = {{x0, y0}, {x1, y0}, {x0, y1}, {x1, y1}};

	for (int k = 0; k < 4; k++) {
		xyz[3 * k] = (px[k][0] - (float)s->intrinsics.cx) / (float)s->intrinsics.fx * z;
		xyz[3 * k + 1] = (px[k][1] - (float)s->intrinsics.cy) / (float)s->intrinsics.fy * z;
		xyz[3 * k + 2] = z;
		uv[2 * k] = u;
		uv[2 * k + 1] = 8;
	}
	const uint32_t t[6] = {0, 1, 2, 1, 3, 2};
	for (int k = 0; k < 6; k++)
		tri[k] = base + t[k];
}

/* Far quad A (red), near quad B (blue) inside it, and C = A again in blue
 * at A's depth after it. Orders: A B C and B A C; C never shows (ties go to
 * the lower index, A). */
static void check_depth(struct rx_ctx *ctx, struct rx_render *r, const struct rx_scene *s)
{
	struct rx_image photo = {0}, out = {0};
	float xyz[12 * 3], uv[12 * 2];
	uint32_t tri[18];
	struct rx_render_mesh m = {12, xyz, uv, 6, tri};

	RXT_OK(ctx, rx_image_alloc(ctx, &photo, 64, 16, 3, RX_PIX_U8));
	if (!photo.data)
		return;
	for (int y = 0; y < 16; y++)
		for (int x = 0; x < 64; x++)
			memcpy(rx_image_u8(&photo, x, y),
			       x < 32 ? (uint8_t[]){220, 0, 0} : (uint8_t[]){0, 0, 220}, 3);
	RXT_OK(ctx, rx_render_set_garment(r, &photo));
	for (int order = 0; order < 2; order++) {
		size_t wrong = 0;
		int a = order ? 4 : 0, b = order ? 0 : 4;
		quad(s, 30, 20, 129, 99, 1.5f, 8, xyz + 3 * a, uv + 2 * a, (uint32_t)a,
		     tri + 6 * (a / 4));
		quad(s, 60, 40, 100, 80, 1.0f, 48, xyz + 3 * b, uv + 2 * b, (uint32_t)b,
		     tri + 6 * (b / 4));
		quad(s, 30, 20, 129, 99, 1.5f, 48, xyz + 24, uv + 16, 8, tri + 12);
		m.n_triangles = 6;
		RXT_OK(ctx, rx_render_frame(r, s, &m, NULL, &out, NULL, NULL));
		if (!out.data)
			break;
		for (int y = 22; y < 98; y++)
			for (int x = 32; x < 128; x++) {
				const uint8_t *o = rx_image_u8(&out, x, y);
				int near = x > 60 && x < 100 && y > 40 && y < 80;
				int edge = x >= 59 && x <= 101 && y >= 39 && y <= 81 && !near;
				if (!edge)
					wrong += near ? !(o[2] > 100 && o[0] < 20)
					              : !(o[0] > 100 && o[2] < 20);
			}
		RXT_CHECK(wrong == 0, "%s depth test (order %d): %zu pixels show the wrong quad",
		          rx_render_name(r), order, wrong);
		rx_image_free(&out);
	}
	rx_image_free(&photo);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_render *r = NULL;
	struct rx_scene big;
	struct rx_image photo = {0}, out = {0};
	struct rx_render_mesh none = {0, NULL, NULL, 0, NULL};
	int ran = 0;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	memset(&big, 0, sizeof(big));
	big.width = 512;
	big.height = 424;
	big.intrinsics = (struct rx_intrinsics){365, 365, 255, 205};
	big.depth_unit_m = 0.001;
	RXT_OK(ctx, rx_image_alloc(ctx, &big.color, 512, 424, 3, RX_PIX_U8));
	RXT_OK(ctx, rx_image_alloc(ctx, &big.depth, 512, 424, 1, RX_PIX_U16));
	RXT_OK(ctx, rx_image_alloc(ctx, &big.mask, 512, 424, 1, RX_PIX_U8));
	RXT_OK(ctx, rx_image_alloc(ctx, &photo, 8, 8, 3, RX_PIX_U8));
	RXT_REQUIRE(big.mask.data && photo.data, "inputs");
	memset(big.mask.data, 1, rx_image_bytes(&big.mask));
	for (int k = 0; k < 2; k++) {
		enum rx_impl impl = k ? RX_IMPL_VULKAN : RX_IMPL_CPU;
		enum rx_status st = rx_render_create(ctx, impl, &r);
		if (st == RX_ERR_NO_DEVICE) {
			fprintf(stderr, "SKIP %s: %s\n", rx_impl_name(impl), rx_ctx_errmsg(ctx));
			continue;
		}
		RXT_CHECK(st == RX_OK, "%s: %s", rx_impl_name(impl), rx_ctx_errmsg(ctx));
		if (st != RX_OK)
			continue;
		ran++;
		/* A full-frame mask with no mesh: nothing drawn, nothing changed. */
		RXT_OK(ctx, rx_render_set_garment(r, &photo));
		RXT_OK(ctx, rx_render_frame(r, &big, &none, NULL, &out, NULL, NULL));
		RXT_CHECK(out.data && !memcmp(out.data, big.color.data, rx_image_bytes(&out)),
		          "%s: empty mesh leaves the frame", rx_render_name(r));
		rx_image_free(&out);
		check_plane(ctx, r);
		{
			struct rx_scene s;
			memset(&s, 0, sizeof(s));
			s.width = W;
			s.height = H;
			s.intrinsics = (struct rx_intrinsics){120, 120, 79.5, 59.5};
			s.depth_unit_m = 0.001;
			RXT_OK(ctx, rx_image_alloc(ctx, &s.color, W, H, 3, RX_PIX_U8));
			RXT_OK(ctx, rx_image_alloc(ctx, &s.depth, W, H, 1, RX_PIX_U16));
			RXT_OK(ctx, rx_image_alloc(ctx, &s.mask, W, H, 1, RX_PIX_U8));
			if (s.mask.data && s.depth.data) {
				for (int y = 20; y < 100; y++)
					for (int x = 30; x < 130; x++) {
						*rx_image_u8(&s.mask, x, y) = 255;
						*rx_image_u16(&s.depth, x, y) = 1500;
					}
				check_depth(ctx, r, &s);
			}
			rx_scene_free(&s);
		}
		if (impl == RX_IMPL_VULKAN) {
			struct rx_vk *vk;
			if (rx_vk_get(ctx, &vk) == RX_OK)
				RXT_CHECK(rx_vk_validation_count(vk) == 0,
				          "vulkan validation messages: %lu",
				          rx_vk_validation_count(vk));
		}
		rx_render_destroy(r);
		r = NULL;
	}
	rx_image_free(&photo);
	rx_scene_free(&big);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
