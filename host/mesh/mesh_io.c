/* Mesh files: the format by extension, OBJ read and write, and the helpers
 * the readers share. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "core/fs.h"
#include "mesh/mesh_io_impl.h"

static enum rx_status grow(struct rx_ctx *ctx, void **v, size_t *cap, size_t need, size_t elem)
{
	size_t c = *cap ? *cap : 1024, bytes;
	void *p;

	while (c < need) {
		if (rx_mul_size(c, 2, &c))
			return rx_error(ctx, RX_ERR_LIMIT, "mesh: array size overflows");
	}
	if (c == *cap)
		return RX_OK;
	if (rx_mul_size(c, elem, &bytes))
		return rx_error(ctx, RX_ERR_LIMIT, "mesh: array size overflows");
	p = rx_realloc_array(*v, c, elem);
	if (!p)
		return rx_error(ctx, RX_ERR_NOMEM, "mesh: out of memory");
	*v = p;
	*cap = c;
	return RX_OK;
}

enum rx_status rx_u32vec_push(struct rx_ctx *ctx, struct rx_u32vec *a, uint32_t x)
{
	enum rx_status st;

	if (a->n == a->cap &&
	    (st = grow(ctx, (void **)&a->v, &a->cap, a->n + 1, sizeof(*a->v))) != RX_OK)
		return st;
	a->v[a->n++] = x;
	return RX_OK;
}

enum rx_status rx_f32vec_push(struct rx_ctx *ctx, struct rx_f32vec *a, float x)
{
	enum rx_status st;

	if (a->n == a->cap &&
	    (st = grow(ctx, (void **)&a->v, &a->cap, a->n + 1, sizeof(*a->v))) != RX_OK)
		return st;
	a->v[a->n++] = x;
	return RX_OK;
}

enum rx_status rx_mesh_push_polygon(struct rx_ctx *ctx, const char *what, struct rx_u32vec *tri,
                                    const uint32_t *poly, size_t n)
{
	enum rx_status st;

	if (n < 3)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: a face with %zu vertices", what, n);
	if (tri->n / 3 + (n - 2) > RX_MESH_MAX_TRIANGLES)
		return rx_error(ctx, RX_ERR_LIMIT,
		                "%s: more than %u triangles (RX_MESH_MAX_TRIANGLES)", what,
		                RX_MESH_MAX_TRIANGLES);
	for (size_t k = 1; k + 1 < n; k++)
		if ((st = rx_u32vec_push(ctx, tri, poly[0])) != RX_OK ||
		    (st = rx_u32vec_push(ctx, tri, poly[k])) != RX_OK ||
		    (st = rx_u32vec_push(ctx, tri, poly[k + 1])) != RX_OK)
			return st;
	return RX_OK;
}

enum rx_status rx_mesh_take(struct rx_ctx *ctx, const char *what, struct rx_f32vec *xyz,
                            struct rx_u32vec *tri, struct rx_mesh *out)
{
	size_t nv = xyz->n / 3, nt = tri->n / 3;
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	if (nv > RX_MESH_MAX_VERTICES || nt > RX_MESH_MAX_TRIANGLES)
		return rx_error(ctx, RX_ERR_LIMIT,
		                "%s: %zu vertices, %zu triangles: at most %u, %u", what, nv, nt,
		                RX_MESH_MAX_VERTICES, RX_MESH_MAX_TRIANGLES);
	for (size_t k = 0; k < tri->n; k++)
		if (tri->v[k] >= nv)
			return rx_error(ctx, RX_ERR_FORMAT,
			                "%s: triangle %zu: vertex %u out of range (%zu vertices)",
			                what, k / 3, tri->v[k], nv);
	/* Keep the +1 slot rx_mesh_alloc guarantees. */
	if ((st = grow(ctx, (void **)&xyz->v, &xyz->cap, xyz->n + 3, sizeof(float))) != RX_OK ||
	    (st = grow(ctx, (void **)&tri->v, &tri->cap, tri->n + 3, sizeof(uint32_t))) != RX_OK)
		return st;
	out->n_vertices = (uint32_t)nv;
	out->n_triangles = (uint32_t)nt;
	out->xyz = xyz->v;
	out->tri = tri->v;
	memset(xyz, 0, sizeof(*xyz));
	memset(tri, 0, sizeof(*tri));
	return RX_OK;
}

/* One OBJ face corner: "i", "i/t", "i//n", "i/t/n"; negative = from the end. */
static enum rx_status obj_index(struct rx_ctx *ctx, const char *what, size_t line, const char *tok,
                                size_t nv, uint32_t *out)
{
	char *e;
	long long i = strtoll(tok, &e, 10);

	if (e == tok || (*e && *e != '/'))
		return rx_error(ctx, RX_ERR_FORMAT, "%s:%zu: bad face index '%s'", what, line, tok);
	if (i < 0)
		i += (long long)nv + 1;
	if (i < 1 || (size_t)i > nv)
		return rx_error(ctx, RX_ERR_FORMAT,
		                "%s:%zu: face index %s out of range (%zu vertices)", what, line,
		                tok, nv);
	*out = (uint32_t)(i - 1);
	return RX_OK;
}

static enum rx_status obj_line(struct rx_ctx *ctx, const char *what, size_t ln, char *s,
                               struct rx_f32vec *xyz, struct rx_u32vec *tri, struct rx_u32vec *poly)
{
	char *save = NULL, *tok = strtok_r(s, " \t\r", &save);
	enum rx_status st;

	if (!tok)
		return RX_OK;
	if (!strcmp(tok, "v")) {
		for (int c = 0; c < 3; c++) {
			char *t = strtok_r(NULL, " \t\r", &save), *e;
			double v = t ? strtod(t, &e) : NAN;
			if (!t || *e || !isfinite(v) || fabs(v) > 3e38)
				return rx_error(ctx, RX_ERR_FORMAT,
				                "%s:%zu: vertex needs 3 finite numbers", what, ln);
			if (xyz->n / 3 >= RX_MESH_MAX_VERTICES)
				return rx_error(ctx, RX_ERR_LIMIT,
				                "%s: more than %u vertices (RX_MESH_MAX_VERTICES)",
				                what, RX_MESH_MAX_VERTICES);
			if ((st = rx_f32vec_push(ctx, xyz, (float)v)) != RX_OK)
				return st;
		}
	} else if (!strcmp(tok, "f")) {
		poly->n = 0;
		while ((tok = strtok_r(NULL, " \t\r", &save)) != NULL) {
			uint32_t i = 0;
			if (poly->n >= RX_MESH_MAX_POLYGON)
				return rx_error(
				        ctx, RX_ERR_LIMIT,
				        "%s:%zu: face of over %d vertices (RX_MESH_MAX_POLYGON)",
				        what, ln, RX_MESH_MAX_POLYGON);
			if ((st = obj_index(ctx, what, ln, tok, xyz->n / 3, &i)) != RX_OK ||
			    (st = rx_u32vec_push(ctx, poly, i)) != RX_OK)
				return st;
		}
		return rx_mesh_push_polygon(ctx, what, tri, poly->v, poly->n);
	}
	return RX_OK; /* vt, vn, o, g, s, usemtl, #: not needed */
}

enum rx_status rx_mesh_parse_obj(struct rx_ctx *ctx, const char *what, const void *buf, size_t len,
                                 struct rx_mesh *out)
{
	struct rx_f32vec xyz = {0};
	struct rx_u32vec tri = {0}, poly = {0};
	const char *p = buf, *end = p + len;
	char line[4096];
	enum rx_status st = RX_OK;
	size_t ln = 0;

	memset(out, 0, sizeof(*out));
	while (p < end && st == RX_OK) {
		const char *nl = memchr(p, '\n', (size_t)(end - p));
		size_t k = (size_t)((nl ? nl : end) - p);
		ln++;
		if (k >= sizeof(line)) {
			st = rx_error(ctx, RX_ERR_FORMAT, "%s:%zu: line longer than %zu", what, ln,
			              sizeof(line) - 1);
			break;
		}
		memcpy(line, p, k);
		line[k] = '\0';
		if (memchr(line, '\0', k))
			st = rx_error(ctx, RX_ERR_FORMAT, "%s:%zu: NUL byte", what, ln);
		else
			st = obj_line(ctx, what, ln, line, &xyz, &tri, &poly);
		p += k + 1;
	}
	if (st == RX_OK)
		st = rx_mesh_take(ctx, what, &xyz, &tri, out);
	free(xyz.v);
	free(tri.v);
	free(poly.v);
	return st;
}

enum rx_status rx_mesh_format_obj(struct rx_ctx *ctx, const struct rx_mesh *m, void **buf,
                                  size_t *len)
{
	size_t cap, n = 0;
	char *b;
	enum rx_status st;

	*buf = NULL;
	*len = 0;
	if ((st = rx_mesh_validate(ctx, m)) != RX_OK)
		return st;
	cap = 32 + (size_t)m->n_vertices * 52 + (size_t)m->n_triangles * 40;
	if (!(b = rx_alloc_array(1, cap)))
		return rx_error(ctx, RX_ERR_NOMEM, "OBJ: out of memory");
	n += (size_t)snprintf(b, cap, "# retex mesh\n");
	for (uint32_t v = 0; v < m->n_vertices; v++) {
		const float *q = m->xyz + 3 * (size_t)v;
		n += (size_t)snprintf(b + n, cap - n, "v %.9g %.9g %.9g\n", (double)q[0],
		                      (double)q[1], (double)q[2]);
	}
	for (uint32_t t = 0; t < m->n_triangles; t++) {
		const uint32_t *tv = m->tri + 3 * (size_t)t;
		n += (size_t)snprintf(b + n, cap - n, "f %u %u %u\n", tv[0] + 1, tv[1] + 1,
		                      tv[2] + 1);
	}
	*buf = b;
	*len = n;
	return RX_OK;
}

static int has_ext(const char *path, const char *ext)
{
	size_t n = strlen(path), k = strlen(ext);
	return n > k && !strcasecmp(path + n - k, ext);
}

enum rx_status rx_mesh_read(struct rx_ctx *ctx, const char *path, struct rx_mesh *out)
{
	void *buf = NULL;
	size_t len = 0;
	enum rx_status st;

	if (!out || !path)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "mesh read: NULL argument");
	memset(out, 0, sizeof(*out));
	if (!has_ext(path, ".ply") && !has_ext(path, ".obj"))
		return rx_error(ctx, RX_ERR_UNSUPPORTED, "%s: mesh files are .ply or .obj", path);
	if ((st = rx_fs_read(ctx, path, RX_MESH_FILE_MAX_BYTES, &buf, &len)) != RX_OK)
		return st;
	if (has_ext(path, ".ply"))
		st = rx_mesh_parse_ply(ctx, path, buf, len, out);
	else
		st = rx_mesh_parse_obj(ctx, path, buf, len, out);
	free(buf);
	return st;
}

enum rx_status rx_mesh_write(struct rx_ctx *ctx, const char *path, const struct rx_mesh *m,
                             int ascii)
{
	void *buf = NULL;
	size_t len = 0;
	enum rx_status st;

	if (!path)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "mesh write: NULL path");
	if (has_ext(path, ".ply"))
		st = rx_mesh_format_ply(ctx, m, ascii, &buf, &len);
	else if (has_ext(path, ".obj"))
		st = rx_mesh_format_obj(ctx, m, &buf, &len);
	else
		return rx_error(ctx, RX_ERR_UNSUPPORTED, "%s: mesh files are .ply or .obj", path);
	if (st == RX_OK)
		st = rx_fs_write(ctx, path, buf, len);
	free(buf);
	return st;
}
