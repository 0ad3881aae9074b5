/* Limits (core/limits.h, docs/hardening.md): the checked size helpers, and
 * each documented limit refused with RX_ERR_LIMIT and a message naming it,
 * before anything is allocated for the input. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/fs.h"
#include "core/image.h"
#include "core/limits.h"
#include "io/bundle_decode.h"
#include "io/imageio.h"
#include "io/json.h"
#include "io/oni_format.h"
#include "mesh/mesh.h"
#include "mesh/mesh_io_impl.h"
#include "rxtest.h"

/* st must be RX_ERR_LIMIT with name in the message. */
static void expect_limit(struct rx_ctx *ctx, enum rx_status st, const char *name, const char *what)
{
	RXT_CHECK(st == RX_ERR_LIMIT, "%s: %s (%s), expected RX_ERR_LIMIT", what, rx_status_str(st),
	          rx_ctx_errmsg(ctx));
	RXT_CHECK(strstr(rx_ctx_errmsg(ctx), name) != NULL, "%s: message '%s' names no %s", what,
	          rx_ctx_errmsg(ctx), name);
	rx_ctx_clear_error(ctx);
}

static void put_be32(uint8_t *p, uint32_t v)
{
	p[0] = (uint8_t)(v >> 24);
	p[1] = (uint8_t)(v >> 16);
	p[2] = (uint8_t)(v >> 8);
	p[3] = (uint8_t)v;
}

static void sizes(void)
{
	size_t s = 0;
	void *p;

	RXT_CHECK(rx_mul_size(SIZE_MAX, 1, &s) == 0 && s == SIZE_MAX, "SIZE_MAX * 1");
	RXT_CHECK(rx_mul_size(SIZE_MAX / 2, 2, &s) == 0 && s == SIZE_MAX - 1, "(SIZE_MAX/2) * 2");
	RXT_CHECK(rx_mul_size(SIZE_MAX / 2 + 1, 2, &s) != 0, "(SIZE_MAX/2 + 1) * 2 overflows");
	RXT_CHECK(rx_mul_size((size_t)1 << 32, (size_t)1 << 32, &s) != 0, "2^32 * 2^32 overflows");
	RXT_CHECK(rx_mul_size(0, SIZE_MAX, &s) == 0 && s == 0, "0 * SIZE_MAX");
	RXT_CHECK(rx_add_size(SIZE_MAX - 1, 1, &s) == 0 && s == SIZE_MAX, "SIZE_MAX - 1 + 1");
	RXT_CHECK(rx_add_size(SIZE_MAX, 1, &s) != 0, "SIZE_MAX + 1 overflows");
	RXT_CHECK(rx_alloc_array(SIZE_MAX, 2) == NULL, "alloc SIZE_MAX * 2 refused");
	RXT_CHECK(rx_alloc_array(2, SIZE_MAX / 2 + 1) == NULL,
	          "alloc 2 * (SIZE_MAX/2 + 1) refused");
	p = rx_alloc_array(0, 8);
	RXT_CHECK(p != NULL, "alloc of 0 elements gives a pointer");
	free(p);
	p = rx_alloc_array(3, 5);
	RXT_CHECK(p != NULL && ((unsigned char *)p)[14] == 0, "alloc 3 * 5 zeroed");
	free(p);
}

static void images(struct rx_ctx *ctx)
{
	static const uint8_t png_sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
	uint8_t png[33] = {0}, jpg[32] = {0};
	struct rx_image img;
	char pfm[64];

	expect_limit(ctx, rx_image_alloc(ctx, &img, RX_IMAGE_MAX_SIDE + 1, 1, 1, RX_PIX_U8),
	             "RX_IMAGE_MAX_SIDE", "image side");
	RXT_CHECK(img.data == NULL, "nothing allocated");
	expect_limit(ctx, rx_image_alloc(ctx, &img, 8193, 8193, 1, RX_PIX_U8),
	             "RX_IMAGE_MAX_PIXELS", "image pixels");
	RXT_OK(ctx, rx_image_alloc(ctx, &img, 8192, 8192, 1, RX_PIX_U8)); /* exactly the limit */
	rx_image_free(&img);

	/* A PNG whose IHDR declares too much: refused from the header alone. */
	memcpy(png, png_sig, 8);
	put_be32(png + 8, 13);
	memcpy(png + 12, "IHDR", 4);
	png[24] = 8; /* bit depth; the rest of the file is missing */
	put_be32(png + 16, RX_IMAGE_MAX_SIDE + 1);
	put_be32(png + 20, 1);
	expect_limit(ctx, rx_png_decode(ctx, png, sizeof(png), "big.png", &img),
	             "RX_IMAGE_MAX_SIDE", "PNG side");
	RXT_CHECK(img.data == NULL, "nothing allocated");
	put_be32(png + 16, 16384);
	put_be32(png + 20, 16384);
	expect_limit(ctx, rx_png_decode(ctx, png, sizeof(png), "big.png", &img),
	             "RX_IMAGE_MAX_PIXELS", "PNG pixels");
	put_be32(png + 16, UINT32_MAX);
	put_be32(png + 20, UINT32_MAX);
	expect_limit(ctx, rx_png_decode(ctx, png, sizeof(png), "big.png", &img),
	             "RX_IMAGE_MAX_SIDE", "PNG 2^32-1 sides");

	/* A JPEG whose SOF0 declares 20000 × 1. */
	jpg[0] = 0xFF, jpg[1] = 0xD8, jpg[2] = 0xFF, jpg[3] = 0xC0;
	jpg[4] = 0, jpg[5] = 11, jpg[6] = 8;
	jpg[7] = 0, jpg[8] = 1;                      /* height 1 */
	jpg[9] = 20000 >> 8, jpg[10] = 20000 & 0xFF; /* width */
	expect_limit(ctx, rx_png_decode(ctx, jpg, sizeof(jpg), "big.jpg", &img),
	             "RX_IMAGE_MAX_SIDE", "JPEG side");

	snprintf(pfm, sizeof(pfm), "PF\n%d 1\n-1.0\n", RX_IMAGE_MAX_SIDE + 1);
	expect_limit(ctx, rx_pfm_decode(ctx, pfm, strlen(pfm), "big.pfm", &img),
	             "RX_IMAGE_MAX_SIDE", "PFM side");
	{
		/* Pixels: checked once the data length matches (a 2^26 + pixel map
		 * is also over RX_IMAGE_FILE_MAX_BYTES on disk). */
		size_t hn, n = 24 + (size_t)8193 * 8193 * 4;
		char *big = calloc(n, 1);
		RXT_CHECK(big != NULL, "memory");
		if (big) {
			hn = (size_t)sprintf(big, "Pf\n8193 8193\n-1.0\n");
			expect_limit(ctx,
			             rx_pfm_decode(ctx, big, hn + (size_t)8193 * 8193 * 4,
			                           "big.pfm", &img),
			             "RX_IMAGE_MAX_PIXELS", "PFM pixels");
			free(big);
		}
	}
	snprintf(pfm, sizeof(pfm), "Pf\n99999999999999999999 1\n-1.0\n");
	expect_limit(ctx, rx_pfm_decode(ctx, pfm, strlen(pfm), "big.pfm", &img),
	             "RX_IMAGE_MAX_SIDE", "PFM side of 20 digits");
}

static enum rx_status parse(struct rx_ctx *ctx, const char *text, cJSON **root)
{
	return rx_json_parse(ctx, "t.json", text, strlen(text), root);
}

static void json(struct rx_ctx *ctx)
{
	size_t n = RX_JSON_MAX_BYTES + 1, k = 0;
	char *big = malloc(n + 1), *lm;
	char dir[] = "/tmp/rx002.XXXXXX", path[4096];
	struct rx_scene s;
	struct rx_garment g;
	cJSON *root = NULL;

	RXT_CHECK(big != NULL, "memory");
	if (!big)
		return;
	memset(big, ' ', n);
	big[0] = '{';
	big[n - 1] = '}';
	big[n] = '\0';
	expect_limit(ctx, rx_json_parse(ctx, "big.json", big, n, &root), "RX_JSON_MAX_BYTES",
	             "JSON in memory");
	RXT_CHECK(root == NULL, "no tree");
	/* The file reader: refused from its size, before reading it. */
	RXT_CHECK(mkdtemp(dir) != NULL, "tmpdir");
	RXT_OK(ctx, rx_fs_join(ctx, path, sizeof(path), dir, "scene.json"));
	RXT_OK(ctx, rx_fs_write(ctx, path, big, n));
	RXT_CHECK(rx_scene_read(ctx, dir, &s) == RX_ERR_LIMIT, "scene.json over the limit: %s",
	          rx_ctx_errmsg(ctx));
	rx_ctx_clear_error(ctx);
	unlink(path);
	rmdir(dir);
	free(big);

	/* Scene sides: beyond RX_IMAGE_MAX_SIDE is a limit. */
	memset(&s, 0, sizeof(s));
	RXT_OK(ctx, parse(ctx,
	                  "{\"format\":\"retex-scene\",\"version\":1,\"width\":16385,"
	                  "\"height\":4,\"intrinsics\":{\"fx\":1,\"fy\":1,\"cx\":0,\"cy\":0},"
	                  "\"depth_unit_m\":0.001}",
	                  &root));
	RXT_CHECK(rx_scene_parse_json(ctx, "t.json", root, &s) == RX_ERR_LIMIT, "scene width: %s",
	          rx_ctx_errmsg(ctx));
	rx_ctx_clear_error(ctx);
	cJSON_Delete(root);
	/* Joints: only the 12 names, each once; a 13th is refused. */
	RXT_OK(ctx, parse(ctx,
	                  "{\"format\":\"retex-scene\",\"version\":1,\"width\":4,\"height\":4,"
	                  "\"intrinsics\":{\"fx\":1,\"fy\":1,\"cx\":0,\"cy\":0},"
	                  "\"depth_unit_m\":0.001,\"joints\":{\"HipLeft\":[1,2],"
	                  "\"HipLeft\":[1,2]}}",
	                  &root));
	RXT_CHECK(rx_scene_parse_json(ctx, "t.json", root, &s) == RX_ERR_FORMAT,
	          "joint given twice refused");
	rx_ctx_clear_error(ctx);
	cJSON_Delete(root);

	/* Landmarks: RX_LANDMARKS_MAX accepted, one more refused. */
	lm = malloc(64 + (RX_LANDMARKS_MAX + 1) * 8);
	RXT_CHECK(lm != NULL, "memory");
	if (!lm)
		return;
	for (int extra = 0; extra < 2; extra++) {
		k = (size_t)sprintf(lm, "{\"format\":\"retex-garment\",\"version\":1,"
		                        "\"type\":\"pants\",\"landmarks\":[");
		for (int i = 0; i < RX_LANDMARKS_MAX + extra; i++)
			k += (size_t)sprintf(lm + k, "%s[1,2]", i ? "," : "");
		sprintf(lm + k, "]}");
		memset(&g, 0, sizeof(g));
		RXT_OK(ctx, parse(ctx, lm, &root));
		if (!extra) {
			RXT_OK(ctx, rx_garment_parse_json(ctx, "t.json", root, &g));
			RXT_CHECK(g.n_landmarks == RX_LANDMARKS_MAX, "%zu landmarks",
			          g.n_landmarks);
		} else {
			RXT_CHECK(rx_garment_parse_json(ctx, "t.json", root, &g) == RX_ERR_LIMIT &&
			                  g.landmarks == NULL,
			          "landmarks over the limit: %s", rx_ctx_errmsg(ctx));
			rx_ctx_clear_error(ctx);
		}
		rx_garment_free(&g);
		cJSON_Delete(root);
	}
	free(lm);
}

static enum rx_status ply(struct rx_ctx *ctx, const char *text, struct rx_mesh *m)
{
	return rx_mesh_parse_ply(ctx, "t.ply", text, strlen(text), m);
}

static void meshes(struct rx_ctx *ctx)
{
	struct rx_mesh m;
	struct rx_u32vec tri = {0};
	uint32_t poly[3] = {0, 1, 2};
	char text[512], *obj;
	size_t k;

	snprintf(text, sizeof(text),
	         "ply\nformat ascii 1.0\nelement vertex %u\nproperty float x\n"
	         "property float y\nproperty float z\nend_header\n",
	         RX_MESH_MAX_VERTICES + 1);
	expect_limit(ctx, ply(ctx, text, &m), "RX_MESH_MAX_VERTICES", "PLY vertices");
	snprintf(text, sizeof(text),
	         "ply\nformat binary_little_endian 1.0\nelement face %u\n"
	         "property list uchar int vertex_indices\nend_header\n",
	         RX_MESH_MAX_TRIANGLES + 1);
	expect_limit(ctx, ply(ctx, text, &m), "RX_MESH_MAX_TRIANGLES", "PLY faces");
	snprintf(text, sizeof(text),
	         "ply\nformat ascii 1.0\nelement face 99999999999999999999999\n"
	         "property list uchar int vertex_indices\nend_header\n");
	expect_limit(ctx, ply(ctx, text, &m), "RX_MESH_MAX_TRIANGLES", "PLY count of 23 digits");
	snprintf(text, sizeof(text),
	         "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
	         "property float z\nelement face 1\nproperty list ushort int vertex_indices\n"
	         "end_header\n0 0 0\n1 0 0\n0 1 0\n%d 0 1 2\n",
	         RX_MESH_MAX_POLYGON + 1);
	expect_limit(ctx, ply(ctx, text, &m), "RX_MESH_MAX_POLYGON", "PLY polygon");

	/* OBJ: a face of RX_MESH_MAX_POLYGON + 1 corners. */
	obj = malloc(64 + (RX_MESH_MAX_POLYGON + 1) * 3);
	RXT_CHECK(obj != NULL, "memory");
	if (obj) {
		k = (size_t)sprintf(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf");
		for (int i = 0; i <= RX_MESH_MAX_POLYGON; i++)
			k += (size_t)sprintf(obj + k, " %d", 1 + i % 3);
		expect_limit(ctx, rx_mesh_parse_obj(ctx, "t.obj", obj, k, &m),
		             "RX_MESH_MAX_POLYGON", "OBJ polygon");
		free(obj);
	}
	/* The triangle count both readers add up to: checked before growing. */
	tri.n = tri.cap = 3 * (size_t)RX_MESH_MAX_TRIANGLES;
	expect_limit(ctx, rx_mesh_push_polygon(ctx, "t.obj", &tri, poly, 3),
	             "RX_MESH_MAX_TRIANGLES", "triangles added up");
}

static void put32(uint8_t *p, uint32_t v)
{
	rx_oni_put32(p, v);
}

static void recordings(struct rx_ctx *ctx)
{
	/* Big enough to hold RX_ONI_MAX_FRAMES + 1 frame records, so the count
	 * is refused by the limit, not as damage. */
	size_t size = 24 + ((size_t)RX_ONI_MAX_FRAMES + 2) * 28, off = 24, fields;
	uint8_t *f = calloc(size, 1);
	FILE *s;

	RXT_CHECK(f != NULL, "memory");
	if (!f)
		return;
	memcpy(f, "NI10", 4);
	f[4] = 1, f[5] = 0, f[6] = 1; /* version 1.0.1.0 */
	rx_oni_put64(f + 12, 1000);   /* largest timestamp */
	put32(f + 20, 1);             /* one node */
	/* A node-added record for a depth stream of too many frames. */
	fields = 28 + 4 + 6 + 36;
	put32(f + off, RX_ONI_RECORD_MAGIC);
	put32(f + off + 4, RX_ONI_REC_NODE_ADDED);
	put32(f + off + 8, 1);
	put32(f + off + 12, (uint32_t)fields);
	put32(f + off + 16, 0);
	put32(f + off + 28, 6);
	memcpy(f + off + 32, "Depth", 6);
	put32(f + off + 38, RX_ONI_NODE_DEPTH);
	put32(f + off + 42, RX_ONI_CODEC_NONE);
	put32(f + off + 46, RX_ONI_MAX_FRAMES + 1);
	s = fmemopen(f, size, "rb");
	RXT_CHECK(s != NULL, "fmemopen");
	if (s) {
		expect_limit(ctx, rx_oni_check_stream(ctx, "t.oni", s, size), "RX_ONI_MAX_FRAMES",
		             "recording frames");
		fclose(s);
	}
	/* The same count in a small file is damage (RX_ERR_FORMAT). */
	s = fmemopen(f, off + fields, "rb");
	RXT_CHECK(s != NULL, "fmemopen");
	if (s) {
		RXT_CHECK(rx_oni_check_stream(ctx, "t.oni", s, off + fields) == RX_ERR_FORMAT,
		          "frames beyond the file: %s", rx_ctx_errmsg(ctx));
		fclose(s);
	}
	free(f);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	sizes();
	images(ctx);
	json(ctx);
	meshes(ctx);
	recordings(ctx);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
