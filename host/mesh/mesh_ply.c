/* PLY meshes: ascii and binary_little_endian 1.0, read with every size and
 * index checked before use; written with an explicit byte order. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mesh/mesh_io_impl.h"

#define MAX_ELEMENTS 16
#define MAX_PROPS    32

enum ptype { P_NONE, P_I8, P_U8, P_I16, P_U16, P_I32, P_U32, P_F32, P_F64 };

struct prop {
	char name[32];
	enum ptype type;       /* scalar type, or the list's item type */
	enum ptype count_type; /* P_NONE: a scalar */
};

struct element {
	char name[32];
	uint64_t count;
	int n_props;
	struct prop props[MAX_PROPS];
};

struct reader {
	struct rx_ctx *ctx;
	const char *what;
	const unsigned char *p, *end;
	int binary;
};

static enum ptype parse_type(const char *s)
{
	static const struct {
		const char *name;
		enum ptype t;
	} names[] = {{"char", P_I8},   {"int8", P_I8},     {"uchar", P_U8},   {"uint8", P_U8},
	             {"short", P_I16}, {"int16", P_I16},   {"ushort", P_U16}, {"uint16", P_U16},
	             {"int", P_I32},   {"int32", P_I32},   {"uint", P_U32},   {"uint32", P_U32},
	             {"float", P_F32}, {"float32", P_F32}, {"double", P_F64}, {"float64", P_F64}};
	for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); i++)
		if (!strcmp(s, names[i].name))
			return names[i].t;
	return P_NONE;
}

static size_t type_size(enum ptype t)
{
	static const size_t sz[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
	return sz[t];
}

static int is_integer(enum ptype t)
{
	return t >= P_I8 && t <= P_U32;
}

/* One value of type t from the body; RX_ERR_FORMAT at the end or on junk. */
static enum rx_status read_value(struct reader *r, enum ptype t, double *out)
{
	if (r->binary) {
		size_t n = type_size(t);
		uint64_t u = 0;
		if ((size_t)(r->end - r->p) < n)
			return rx_error(r->ctx, RX_ERR_FORMAT, "%s: PLY body ends early", r->what);
		for (size_t i = 0; i < n; i++)
			u |= (uint64_t)r->p[i] << (8 * i);
		r->p += n;
		switch (t) {
		case P_I8: *out = (int8_t)u; break;
		case P_U8: *out = (uint8_t)u; break;
		case P_I16: *out = (int16_t)u; break;
		case P_U16: *out = (uint16_t)u; break;
		case P_I32: *out = (int32_t)u; break;
		case P_U32: *out = (uint32_t)u; break;
		case P_F32: {
			uint32_t b = (uint32_t)u;
			float f;
			memcpy(&f, &b, 4);
			*out = f;
			break;
		}
		default: memcpy(out, &u, 8); break;
		}
		return RX_OK;
	}
	{
		char tok[64], *e;
		size_t k = 0;
		while (r->p < r->end &&
		       (*r->p == ' ' || *r->p == '\t' || *r->p == '\n' || *r->p == '\r'))
			r->p++;
		while (r->p < r->end && k + 1 < sizeof(tok) && *r->p > ' ')
			tok[k++] = (char)*r->p++;
		tok[k] = '\0';
		if (k == 0)
			return rx_error(r->ctx, RX_ERR_FORMAT, "%s: PLY body ends early", r->what);
		if (r->p<r->end && * r->p> ' ')
			return rx_error(r->ctx, RX_ERR_FORMAT,
			                "%s: PLY body: a value over %zu chars", r->what,
			                sizeof(tok) - 1);
		*out = strtod(tok, &e);
		if (*e || (is_integer(t) && *out != floor(*out)))
			return rx_error(r->ctx, RX_ERR_FORMAT, "%s: PLY body: bad value '%s'",
			                r->what, tok);
		return RX_OK;
	}
}

/* The header's next line into line (without the newline). */
static enum rx_status header_line(struct reader *r, char *line, size_t size)
{
	size_t k = 0;

	while (r->p < r->end && *r->p != '\n') {
		if (k + 1 >= size)
			return rx_error(r->ctx, RX_ERR_FORMAT, "%s: PLY header line too long",
			                r->what);
		line[k++] = (char)*r->p++;
	}
	if (r->p >= r->end)
		return rx_error(r->ctx, RX_ERR_FORMAT, "%s: PLY header has no end_header", r->what);
	r->p++;
	if (k && line[k - 1] == '\r')
		k--;
	line[k] = '\0';
	return RX_OK;
}

static enum rx_status parse_header(struct reader *r, struct element *el, int *n_el)
{
	char line[256], a[32], b[32], c[32], d[32], e5[32], extra[2];
	enum rx_status st;
	int n;

	if ((st = header_line(r, line, sizeof(line))) != RX_OK || strcmp(line, "ply"))
		return rx_error(r->ctx, RX_ERR_FORMAT, "%s: not a PLY file (no 'ply' line)",
		                r->what);
	*n_el = 0;
	r->binary = -1;
	for (;;) {
		if ((st = header_line(r, line, sizeof(line))) != RX_OK)
			return st;
		if (!strncmp(line, "comment", 7) || !strncmp(line, "obj_info", 8))
			continue;
		if (!strcmp(line, "end_header"))
			break;
		n = sscanf(line, "%31s %31s %31s %31s %31s %1s", a, b, c, d, e5, extra);
		if (n >= 1 && !strcmp(a, "format")) {
			if (n != 3 || strcmp(c, "1.0"))
				return rx_error(r->ctx, RX_ERR_FORMAT, "%s: PLY format line '%s'",
				                r->what, line);
			if (!strcmp(b, "ascii"))
				r->binary = 0;
			else if (!strcmp(b, "binary_little_endian"))
				r->binary = 1;
			else
				return rx_error(
				        r->ctx, RX_ERR_UNSUPPORTED,
				        "%s: PLY format %s: only ascii and binary_little_endian",
				        r->what, b);
		} else if (n == 3 && !strcmp(a, "element")) {
			char *e;
			unsigned long long cnt = strtoull(c, &e, 10);
			if (*n_el == MAX_ELEMENTS)
				return rx_error(r->ctx, RX_ERR_LIMIT,
				                "%s: PLY: more than %d elements", r->what,
				                MAX_ELEMENTS);
			if (*e || c[0] == '-' || cnt > RX_MESH_MAX_TRIANGLES)
				return rx_error(r->ctx,
				                cnt > RX_MESH_MAX_TRIANGLES ? RX_ERR_LIMIT
				                                            : RX_ERR_FORMAT,
				                "%s: PLY element %s count '%s' (at most %u, "
				                "RX_MESH_MAX_TRIANGLES)",
				                r->what, b, c, RX_MESH_MAX_TRIANGLES);
			memset(&el[*n_el], 0, sizeof(el[0]));
			snprintf(el[*n_el].name, sizeof(el[0].name), "%s", b);
			el[*n_el].count = cnt;
			(*n_el)++;
		} else if (n >= 3 && !strcmp(a, "property") && *n_el > 0) {
			struct element *e = &el[*n_el - 1];
			struct prop *pr = &e->props[e->n_props];
			if (e->n_props == MAX_PROPS)
				return rx_error(r->ctx, RX_ERR_LIMIT,
				                "%s: PLY: more than %d properties", r->what,
				                MAX_PROPS);
			if (n == 5 && !strcmp(b, "list")) {
				pr->count_type = parse_type(c);
				pr->type = parse_type(d);
				snprintf(pr->name, sizeof(pr->name), "%s", e5);
				if (!is_integer(pr->count_type) || pr->type == P_NONE)
					return rx_error(r->ctx, RX_ERR_FORMAT, "%s: PLY list '%s'",
					                r->what, line);
			} else if (n == 3) {
				pr->count_type = P_NONE;
				pr->type = parse_type(b);
				snprintf(pr->name, sizeof(pr->name), "%s", c);
				if (pr->type == P_NONE)
					return rx_error(r->ctx, RX_ERR_FORMAT,
					                "%s: PLY property '%s'", r->what, line);
			} else {
				return rx_error(r->ctx, RX_ERR_FORMAT, "%s: PLY property '%s'",
				                r->what, line);
			}
			e->n_props++;
		} else {
			return rx_error(r->ctx, RX_ERR_FORMAT, "%s: PLY header line '%s'", r->what,
			                line);
		}
	}
	if (r->binary < 0)
		return rx_error(r->ctx, RX_ERR_FORMAT, "%s: PLY header has no format line",
		                r->what);
	return RX_OK;
}

static int find_prop(const struct element *e, const char *name, int list)
{
	for (int i = 0; i < e->n_props; i++)
		if (!strcmp(e->props[i].name, name) && (e->props[i].count_type != P_NONE) == list)
			return i;
	return -1;
}

/* Reads one element instance; xyz (3 values) and the face list are kept. */
static enum rx_status read_instance(struct reader *r, const struct element *e, int ix, int iy,
                                    int iz, int il, double xyz[3], struct rx_u32vec *poly)
{
	enum rx_status st;
	double v;

	for (int i = 0; i < e->n_props; i++) {
		const struct prop *pr = &e->props[i];
		if (pr->count_type == P_NONE) {
			if ((st = read_value(r, pr->type, &v)) != RX_OK)
				return st;
			if (i == ix)
				xyz[0] = v;
			if (i == iy)
				xyz[1] = v;
			if (i == iz)
				xyz[2] = v;
			continue;
		}
		double cnt;
		if ((st = read_value(r, pr->count_type, &cnt)) != RX_OK)
			return st;
		if (cnt < 0 || cnt > RX_MESH_MAX_POLYGON)
			return rx_error(r->ctx, cnt < 0 ? RX_ERR_FORMAT : RX_ERR_LIMIT,
			                "%s: PLY list of %g items (0..%d, RX_MESH_MAX_POLYGON)",
			                r->what, cnt, RX_MESH_MAX_POLYGON);
		for (int k = 0; k < (int)cnt; k++) {
			if ((st = read_value(r, pr->type, &v)) != RX_OK)
				return st;
			if (i == il) {
				if (v < 0 || v > 4294967295.0 || v != floor(v))
					return rx_error(r->ctx, RX_ERR_FORMAT,
					                "%s: PLY face index %g is not a vertex",
					                r->what, v);
				if ((st = rx_u32vec_push(r->ctx, poly, (uint32_t)v)) != RX_OK)
					return st;
			}
		}
	}
	return RX_OK;
}

enum rx_status rx_mesh_parse_ply(struct rx_ctx *ctx, const char *what, const void *buf, size_t len,
                                 struct rx_mesh *out)
{
	struct element el[MAX_ELEMENTS];
	struct reader r = {ctx, what, buf, (const unsigned char *)buf + len, 0};
	struct rx_f32vec xyz = {0};
	struct rx_u32vec tri = {0}, poly = {0};
	enum rx_status st;
	int n_el = 0;

	memset(out, 0, sizeof(*out));
	if ((st = parse_header(&r, el, &n_el)) != RX_OK)
		goto done;
	for (int e = 0; e < n_el; e++) {
		int vert = !strcmp(el[e].name, "vertex"), face = !strcmp(el[e].name, "face");
		int ix = find_prop(&el[e], "x", 0), iy = find_prop(&el[e], "y", 0),
		    iz = find_prop(&el[e], "z", 0), il = find_prop(&el[e], "vertex_indices", 1);
		if (il < 0)
			il = find_prop(&el[e], "vertex_index", 1);
		if (vert && (ix < 0 || iy < 0 || iz < 0 || el[e].props[ix].type < P_F32 ||
		             el[e].props[iy].type < P_F32 || el[e].props[iz].type < P_F32)) {
			st = rx_error(ctx, RX_ERR_FORMAT, "%s: PLY vertex needs float x, y, z",
			              what);
			goto done;
		}
		if (vert && el[e].count > RX_MESH_MAX_VERTICES) {
			st = rx_error(ctx, RX_ERR_LIMIT,
			              "%s: PLY: %llu vertices (at most %u, RX_MESH_MAX_VERTICES)",
			              what, (unsigned long long)el[e].count, RX_MESH_MAX_VERTICES);
			goto done;
		}
		if (face && il < 0) {
			st = rx_error(ctx, RX_ERR_FORMAT, "%s: PLY face has no vertex_indices",
			              what);
			goto done;
		}
		/* An element without properties takes no bytes: nothing to walk
		 * (else a header alone could make the loop below spin for long). */
		if (el[e].n_props == 0)
			continue;
		/* Binary bodies shorter than their smallest possible size are caught
		 * here, before allocating for the declared counts. */
		for (uint64_t k = 0; k < el[e].count; k++) {
			double p[3] = {0, 0, 0};
			poly.n = 0;
			if ((st = read_instance(&r, &el[e], vert ? ix : -1, vert ? iy : -1,
			                        vert ? iz : -1, face ? il : -1, p, &poly)) != RX_OK)
				goto done;
			if (vert) {
				for (int c = 0; c < 3 && st == RX_OK; c++) {
					if (!isfinite(p[c]) || fabs(p[c]) > 3e38)
						st = rx_error(ctx, RX_ERR_FORMAT,
						              "%s: PLY vertex %llu: coordinate not "
						              "finite",
						              what, (unsigned long long)k);
					else
						st = rx_f32vec_push(ctx, &xyz, (float)p[c]);
				}
			} else if (face) {
				st = rx_mesh_push_polygon(ctx, what, &tri, poly.v, poly.n);
			}
			if (st != RX_OK)
				goto done;
		}
	}
	st = rx_mesh_take(ctx, what, &xyz, &tri, out);
done:
	free(xyz.v);
	free(tri.v);
	free(poly.v);
	return st;
}

static void put_u32(unsigned char *p, uint32_t v)
{
	for (int i = 0; i < 4; i++)
		p[i] = (unsigned char)(v >> (8 * i));
}

enum rx_status rx_mesh_format_ply(struct rx_ctx *ctx, const struct rx_mesh *m, int ascii,
                                  void **buf, size_t *len)
{
	char head[256];
	size_t cap, n = 0;
	char *b;
	int hn;
	enum rx_status st;

	*buf = NULL;
	*len = 0;
	if ((st = rx_mesh_validate(ctx, m)) != RX_OK)
		return st;
	hn = snprintf(head, sizeof(head),
	              "ply\nformat %s 1.0\ncomment retex mesh\nelement vertex %u\n"
	              "property float x\nproperty float y\nproperty float z\nelement face %u\n"
	              "property list uchar uint vertex_indices\nend_header\n",
	              ascii ? "ascii" : "binary_little_endian", m->n_vertices, m->n_triangles);
	/* ascii: at most 3 × 16 chars a vertex, 4 × 11 a face. */
	cap = (size_t)hn + (size_t)m->n_vertices * 50 + (size_t)m->n_triangles * 48 + 1;
	b = rx_alloc_array(1, cap);
	if (!b)
		return rx_error(ctx, RX_ERR_NOMEM, "PLY: out of memory");
	memcpy(b, head, (size_t)hn);
	n = (size_t)hn;
	for (uint32_t v = 0; v < m->n_vertices; v++) {
		const float *p = m->xyz + 3 * (size_t)v;
		if (ascii) {
			n += (size_t)snprintf(b + n, cap - n, "%.9g %.9g %.9g\n", (double)p[0],
			                      (double)p[1], (double)p[2]);
			continue;
		}
		for (int c = 0; c < 3; c++) {
			uint32_t u;
			memcpy(&u, &p[c], 4);
			put_u32((unsigned char *)b + n, u);
			n += 4;
		}
	}
	for (uint32_t t = 0; t < m->n_triangles; t++) {
		const uint32_t *tv = m->tri + 3 * (size_t)t;
		if (ascii) {
			n += (size_t)snprintf(b + n, cap - n, "3 %u %u %u\n", tv[0], tv[1], tv[2]);
			continue;
		}
		b[n++] = 3;
		for (int c = 0; c < 3; c++, n += 4)
			put_u32((unsigned char *)b + n, tv[c]);
	}
	*buf = b;
	*len = n;
	return RX_OK;
}
