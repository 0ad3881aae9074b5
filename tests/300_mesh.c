/* The depth mesh (back-projection, occlusion edges, holes, components, the
 * pixel map) and mesh files (PLY ascii and binary, OBJ; bad files). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fs.h"
#include "mesh/mesh.h"
#include "rxtest.h"

#define W 64
#define H 48

/* Left half a plane at 1.5 m, right half at 2.0 m (an occlusion edge), a
 * hole (no reading) at (20, 20), and one pixel in the mask alone. */
static enum rx_status make_scene(struct rx_ctx *ctx, struct rx_scene *s)
{
	enum rx_status st;

	memset(s, 0, sizeof(*s));
	s->width = W;
	s->height = H;
	s->intrinsics = (struct rx_intrinsics){50.0, 52.0, 31.5, 23.0};
	s->depth_unit_m = 0.001;
	if ((st = rx_image_alloc(ctx, &s->depth, W, H, 1, RX_PIX_U16)) ||
	    (st = rx_image_alloc(ctx, &s->mask, W, H, 1, RX_PIX_U8)))
		return st;
	for (int y = 0; y < H; y++)
		for (int x = 0; x < W; x++) {
			*rx_image_u16(&s->depth, x, y) = x < W / 2 ? 1500 : 2000;
			*rx_image_u8(&s->mask, x, y) = y >= 4 && y < 40 && x >= 4 && x < 60;
		}
	*rx_image_u16(&s->depth, 20, 20) = 0;
	*rx_image_u8(&s->mask, 1, 1) = 1;
	return RX_OK;
}

static void depth_mesh(struct rx_ctx *ctx)
{
	struct rx_scene s;
	struct rx_smooth *sm = NULL;
	struct rx_mesh_params p;
	struct rx_mesh m = {0}, big = {0};
	uint32_t nc = 0, v = 0, *label = NULL;
	int ok_pix = 1, ok_xyz = 1, ok_adj = 1, used = 1;

	RXT_OK(ctx, make_scene(ctx, &s));
	RXT_OK(ctx, rx_smooth_create(ctx, RX_IMPL_CPU, &sm));
	rx_mesh_params_default(&p);
	p.sigma_px = 0; /* exact counts and positions first; smoothing below */
	RXT_OK(ctx, rx_mesh_from_depth(ctx, sm, &s, NULL, &p, &m));
	RXT_CHECK(m.n_vertices > 0 && m.width == W && m.pixel_vertex && m.vertex_pixel,
	          "mesh made");
	if (!m.n_vertices)
		goto done;
	/* 35 rows × 55 columns of blocks, less the column across the step and
	 * the four blocks around the hole. */
	RXT_CHECK(m.n_triangles == 2 * (35 * 54 - 4), "%u triangles", m.n_triangles);
	for (uint32_t i = 0; i < m.n_vertices; i++) {
		uint32_t px = m.vertex_pixel[i];
		int x = (int)(px % W), y = (int)(px / W);
		const float *q = m.xyz + 3 * (size_t)i;
		double z = x < W / 2 ? 1.5 : 2.0;
		ok_pix &= m.pixel_vertex[px] == (int32_t)i;
		ok_xyz &= fabs(q[2] - z) < 1e-6 && fabs(q[0] - (x - 31.5) * z / 50.0) < 1e-5 &&
		          fabs(q[1] - (y - 23.0) * z / 52.0) < 1e-5;
	}
	RXT_CHECK(ok_pix, "pixel_vertex and vertex_pixel agree");
	RXT_CHECK(ok_xyz, "back-projection with the intrinsics");
	RXT_CHECK(m.pixel_vertex[20 * W + 20] == -1 && m.pixel_vertex[1 * W + 1] == -1,
	          "no vertex at the hole or the lone pixel");
	label = calloc(m.n_vertices, sizeof(*label));
	for (uint32_t t = 0; t < m.n_triangles; t++) {
		int xs[3], ys[3];
		for (int k = 0; k < 3; k++) {
			uint32_t px = m.vertex_pixel[m.tri[3 * t + k]];
			xs[k] = (int)(px % W);
			ys[k] = (int)(px / W);
			if (label)
				label[m.tri[3 * t + k]] = 1;
		}
		for (int k = 0; k < 3; k++)
			ok_adj &= abs(xs[k] - xs[(k + 1) % 3]) <= 1 &&
			          abs(ys[k] - ys[(k + 1) % 3]) <= 1 &&
			          (xs[k] < W / 2) == (xs[0] < W / 2);
	}
	RXT_CHECK(ok_adj, "triangles join neighbouring pixels on one side of the step");
	for (uint32_t i = 0; label && i < m.n_vertices; i++)
		used &= label[i];
	RXT_CHECK(used, "every vertex is in a triangle");
	RXT_OK(ctx, rx_mesh_components(ctx, &m, label, &nc));
	RXT_CHECK(nc == 2, "two components (the step), got %u", nc);
	RXT_OK(ctx, rx_mesh_pixel_to_vertex(ctx, &m, 20.2, 19.9, 2, &v));
	RXT_CHECK(v < m.n_vertices && abs((int)(m.vertex_pixel[v] % W) - 20) +
	                                              abs((int)(m.vertex_pixel[v] / W) - 20) ==
	                                      1,
	          "the hole maps to a neighbour");
	RXT_CHECK(rx_mesh_pixel_to_vertex(ctx, &m, 1, 1, 1, &v) == RX_ERR_INVALID_ARG,
	          "nothing near (1, 1)");
	RXT_OK(ctx, rx_mesh_pixel_to_vertex(ctx, &m, 50, 10, 0, &v));
	RXT_OK(ctx, rx_mesh_keep_component(ctx, &m, v, &big));
	RXT_CHECK(big.n_vertices == 36 * 28 && big.n_triangles == 2 * 35 * 27,
	          "the far side: %u vertices, %u triangles", big.n_vertices, big.n_triangles);
	RXT_CHECK(big.pixel_vertex && big.pixel_vertex[10 * W + 50] >= 0 &&
	                  big.pixel_vertex[10 * W + 10] == -1,
	          "the kept component's pixel map");
	/* Smoothed: the hole is not bled into (its neighbours keep 1.5 m), the
	 * step stays cut (the smoothing ramps it, too steeply to mesh). */
	p.sigma_px = 1.5f;
	rx_mesh_free(&m);
	RXT_OK(ctx, rx_mesh_from_depth(ctx, sm, &s, NULL, &p, &m));
	RXT_OK(ctx, rx_mesh_components(ctx, &m, NULL, &nc));
	RXT_CHECK(nc == 2, "smoothed: two components, got %u", nc);
	ok_xyz = m.pixel_vertex != NULL;
	for (int y = 17; ok_xyz && y <= 23; y++)
		for (int x = 17; x <= 23; x++) {
			int32_t pv = m.pixel_vertex[y * W + x];
			ok_xyz &= (x == 20 && y == 20)
			                  ? pv == -1
			                  : pv >= 0 && fabsf(m.xyz[3 * pv + 2] - 1.5f) < 1e-6f;
		}
	RXT_CHECK(ok_xyz, "smoothing does not bleed into the hole");
	/* A spread threshold above the step joins the sides. */
	p.max_rel_spread = 0.5;
	p.sigma_px = 0;
	rx_mesh_free(&m);
	RXT_OK(ctx, rx_mesh_from_depth(ctx, sm, &s, NULL, &p, &m));
	RXT_CHECK(m.n_triangles == 2 * (35 * 55 - 4), "no edge at 0.5: %u", m.n_triangles);
	memset(s.mask.data, 0, (size_t)W * H);
	rx_mesh_free(&big); /* outputs are overwritten, not freed */
	RXT_CHECK(rx_mesh_from_depth(ctx, sm, &s, NULL, &p, &big) == RX_ERR_INVALID_ARG,
	          "empty mask");
done:
	free(label);
	rx_mesh_free(&m);
	rx_mesh_free(&big);
	rx_smooth_destroy(sm);
	rx_scene_free(&s);
}

static void roundtrip(struct rx_ctx *ctx)
{
	struct rx_mesh m, r;
	void *buf = NULL;
	size_t len = 0;

	RXT_OK(ctx, rx_mesh_alloc(ctx, &m, 5, 3));
	for (int i = 0; i < 15; i++)
		m.xyz[i] = (float)(0.1 * i - 0.37 + 1e-7 * i * i);
	const uint32_t t[9] = {0, 1, 2, 2, 1, 3, 3, 4, 2};
	memcpy(m.tri, t, sizeof(t));
	for (int form = 0; form < 3; form++) {
		enum rx_status st = form < 2 ? rx_mesh_format_ply(ctx, &m, form, &buf, &len)
		                             : rx_mesh_format_obj(ctx, &m, &buf, &len);
		RXT_OK(ctx, st);
		st = form < 2 ? rx_mesh_parse_ply(ctx, "t.ply", buf, len, &r)
		              : rx_mesh_parse_obj(ctx, "t.obj", buf, len, &r);
		RXT_OK(ctx, st);
		RXT_CHECK(r.n_vertices == 5 && r.n_triangles == 3 &&
		                  !memcmp(r.xyz, m.xyz, 15 * sizeof(float)) &&
		                  !memcmp(r.tri, m.tri, sizeof(t)),
		          "round trip %d: exact", form);
		free(buf);
		rx_mesh_free(&r);
	}
	rx_mesh_free(&m);
}

static void parse(struct rx_ctx *ctx, int ply, const char *text, size_t len, enum rx_status want,
                  uint32_t nv, uint32_t nt)
{
	struct rx_mesh r;
	enum rx_status st;

	if (!len)
		len = strlen(text);
	st = ply ? rx_mesh_parse_ply(ctx, "t.ply", text, len, &r)
	         : rx_mesh_parse_obj(ctx, "t.obj", text, len, &r);
	if (st != RX_OK) /* the message says why: worth seeing in the log */
		fprintf(stderr, "refused: %s\n", rx_ctx_errmsg(ctx));
	RXT_CHECK(st == want, "%.40s...: %s (%s), want %s", text, rx_status_str(st),
	          rx_ctx_errmsg(ctx), rx_status_str(want));
	if (st == RX_OK)
		RXT_CHECK(r.n_vertices == nv && r.n_triangles == nt, "%u, %u", r.n_vertices,
		          r.n_triangles);
	else
		RXT_CHECK(r.xyz == NULL && r.tri == NULL, "empty on error");
	rx_mesh_free(&r);
}

#define HDR                                                                                        \
	"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"            \
	"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
#define V4 "0 0 0\n1 0 0\n1 1 0\n0 1 0\n"

static void bad_files(struct rx_ctx *ctx)
{
	static const char bin[] = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
	                          "property float x\nproperty float y\nproperty float z\n"
	                          "end_header\n";
	char b[256];
	size_t n = sizeof(bin) - 1;

	parse(ctx, 1, HDR V4 "4 0 1 2 3\n", 0, RX_OK, 4, 2);
	parse(ctx, 1, HDR V4 "3 0 1 4\n", 0, RX_ERR_FORMAT, 0, 0);
	parse(ctx, 1, HDR V4 "3 0 1\n", 0, RX_ERR_FORMAT, 0, 0);
	parse(ctx, 1, HDR V4 "2 0 1\n", 0, RX_ERR_FORMAT, 0, 0);
	parse(ctx, 1, HDR "0 0 nan\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n", 0, RX_ERR_FORMAT, 0, 0);
	parse(ctx, 1, HDR "0 0 inf\n", 0, RX_ERR_FORMAT, 0, 0);
	parse(ctx, 1, "ply\nformat binary_big_endian 1.0\nend_header\n", 0, RX_ERR_UNSUPPORTED, 0,
	      0);
	parse(ctx, 1, "ply\nformat ascii 1.0\nelement vertex 3\n", 0, RX_ERR_FORMAT, 0, 0);
	parse(ctx, 1, "plyx\n", 0, RX_ERR_FORMAT, 0, 0);
	parse(ctx, 1, "ply\nformat ascii 1.0\nelement vertex 99999999999\nend_header\n", 0,
	      RX_ERR_LIMIT, 0, 0);
	parse(ctx, 1, "ply\nformat ascii 1.0\nelement vertex 1\nproperty int x\nend_header\n1\n", 0,
	      RX_ERR_FORMAT, 0, 0);
	/* binary: 3 vertices need 36 bytes; give 35 */
	memcpy(b, bin, n);
	memset(b + n, 0, 36);
	parse(ctx, 1, b, n + 36, RX_OK, 3, 0);
	parse(ctx, 1, b, n + 35, RX_ERR_FORMAT, 0, 0);
	parse(ctx, 0, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1 2//3 -2/1/1 -1\n", 0,
	      RX_OK, 4, 2);
	parse(ctx, 0, "v 0 0 0\nv 1 0 0\nf 1 2 3\n", 0, RX_ERR_FORMAT, 0, 0);
	parse(ctx, 0, "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 -4\n", 0, RX_ERR_FORMAT, 0, 0);
	parse(ctx, 0, "v 0 0\n", 0, RX_ERR_FORMAT, 0, 0);
	parse(ctx, 0, "v 0 0 1e39\n", 0, RX_ERR_FORMAT, 0, 0);
	parse(ctx, 0, "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 x\n", 0, RX_ERR_FORMAT, 0, 0);
}

static void files(struct rx_ctx *ctx)
{
	char dir[] = "/tmp/retex-test-mesh.XXXXXX", path[4200];
	struct rx_mesh m, r = {0};

	if (!mkdtemp(dir)) {
		RXT_CHECK(0, "mkdtemp");
		return;
	}
	RXT_OK(ctx, rx_mesh_alloc(ctx, &m, 3, 1));
	m.xyz[3] = 1.0f;
	m.xyz[7] = 1.0f;
	m.tri[1] = 1;
	m.tri[2] = 2;
	snprintf(path, sizeof(path), "%s/a.ply", dir);
	RXT_OK(ctx, rx_mesh_write(ctx, path, &m, 0));
	RXT_OK(ctx, rx_mesh_read(ctx, path, &r));
	RXT_CHECK(r.n_triangles == 1 && r.tri[2] == 2, "file round trip");
	rx_mesh_free(&r);
	snprintf(path, sizeof(path), "%s/a.stl", dir);
	RXT_CHECK(rx_mesh_write(ctx, path, &m, 0) == RX_ERR_UNSUPPORTED, "stl");
	RXT_CHECK(rx_mesh_read(ctx, path, &r) == RX_ERR_UNSUPPORTED, "stl");
	snprintf(path, sizeof(path), "%s/missing.obj", dir);
	RXT_CHECK(rx_mesh_read(ctx, path, &r) == RX_ERR_IO, "missing file");
	m.tri[2] = 3;
	snprintf(path, sizeof(path), "%s/b.obj", dir);
	RXT_CHECK(rx_mesh_write(ctx, path, &m, 0) == RX_ERR_FORMAT, "bad mesh not written");
	rx_mesh_free(&m);
	rx_fs_remove_tree(ctx, dir);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	depth_mesh(ctx);
	roundtrip(ctx);
	bad_files(ctx);
	files(ctx);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
