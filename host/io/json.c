#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fs.h"
#include "io/bundle.h"
#include "io/bundle_impl.h"
#include "io/json.h"

const char *rx_json_field(char *buf, size_t n, const char *prefix, const char *key)
{
	if (prefix && prefix[0])
		snprintf(buf, n, "%s.%s", prefix, key);
	else
		snprintf(buf, n, "%s", key);
	return buf;
}

static const char *type_name(const cJSON *v)
{
	if (cJSON_IsNumber(v))
		return "a number";
	if (cJSON_IsString(v))
		return "a string";
	if (cJSON_IsArray(v))
		return "an array";
	if (cJSON_IsObject(v))
		return "an object";
	if (cJSON_IsBool(v))
		return "a boolean";
	if (cJSON_IsNull(v))
		return "null";
	return "invalid";
}

static const char *wanted_name(int type)
{
	switch (type) {
	case cJSON_Number: return "a number";
	case cJSON_String: return "a string";
	case cJSON_Array: return "an array";
	case cJSON_Object: return "an object";
	}
	return "something else";
}

enum rx_status rx_json_load(struct rx_ctx *ctx, const char *path, cJSON **root)
{
	enum rx_status st;
	void *raw = NULL;
	size_t len = 0;

	*root = NULL;
	st = rx_fs_read(ctx, path, RX_JSON_MAX_BYTES, &raw, &len);
	if (st != RX_OK)
		return st;
	st = rx_json_parse(ctx, path, raw, len, root);
	free(raw);
	return st;
}

enum rx_status rx_json_parse(struct rx_ctx *ctx, const char *path, const char *buf, size_t len,
                             cJSON **root)
{
	enum rx_status st = RX_OK;
	const char *end = NULL;
	unsigned long fails;

	*root = NULL;
	if (len > RX_JSON_MAX_BYTES)
		return rx_error(ctx, RX_ERR_LIMIT,
		                "%s: %zu bytes, over the limit of %u "
		                "(RX_JSON_MAX_BYTES)",
		                path, len, RX_JSON_MAX_BYTES);
	/* cJSON stops at a NUL, which would hide whatever follows it. */
	if (memchr(buf, '\0', len))
		return rx_error(ctx, RX_ERR_FORMAT, "%s: contains a NUL byte", path);
	if (buf[len] != '\0')
		return rx_error(ctx, RX_ERR_INTERNAL, "%s: JSON buffer not NUL-terminated", path);
	/* len + 1 includes the terminating NUL, which cJSON requires to see
	 * after the value when require_null_terminated is set. */
	fails = rx_json_alloc_failures();
	*root = cJSON_ParseWithLengthOpts(buf, len + 1, &end, 1);
	if (!*root && rx_json_alloc_failures() != fails) {
		st = rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory parsing JSON", path);
		goto out;
	}
	if (!*root) {
		int line = 1;
		const char *stop = end && end >= buf && end <= buf + len ? end : buf + len;
		for (const char *p = buf; p < stop; p++)
			line += *p == '\n';
		st = rx_error(ctx, RX_ERR_FORMAT, "%s: line %d: JSON syntax error", path, line);
		goto out;
	}
	if (!cJSON_IsObject(*root)) {
		st = rx_error(ctx, RX_ERR_FORMAT, "%s: top level is %s, expected an object", path,
		              type_name(*root));
		cJSON_Delete(*root);
		*root = NULL;
		goto out;
	}
out:
	return st;
}

enum rx_status rx_json_get(struct rx_ctx *ctx, const char *file, const cJSON *obj,
                           const char *prefix, const char *key, int type, int required,
                           const cJSON **out)
{
	char field[256];
	const cJSON *v = NULL, *it;
	int count = 0;

	*out = NULL;
	cJSON_ArrayForEach(it, obj)
	{
		if (it->string && strcmp(it->string, key) == 0) {
			if (!v)
				v = it;
			count++;
		}
	}
	rx_json_field(field, sizeof(field), prefix, key);
	if (count > 1)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: %s: given %d times", file, field, count);
	if (!v) {
		if (required)
			return rx_error(ctx, RX_ERR_FORMAT, "%s: %s: missing", file, field);
		return RX_OK;
	}
	if (!(v->type & type))
		return rx_error(ctx, RX_ERR_FORMAT, "%s: %s: must be %s, got %s", file, field,
		                wanted_name(type), type_name(v));
	*out = v;
	return RX_OK;
}

enum rx_status rx_json_get_int(struct rx_ctx *ctx, const char *file, const cJSON *obj,
                               const char *prefix, const char *key, int lo, int hi,
                               enum rx_status st_range, int *out)
{
	char field[256];
	const cJSON *v;
	enum rx_status st = rx_json_get(ctx, file, obj, prefix, key, cJSON_Number, 1, &v);
	double d;

	if (st != RX_OK)
		return st;
	d = v->valuedouble;
	rx_json_field(field, sizeof(field), prefix, key);
	if (!isfinite(d) || d != floor(d))
		return rx_error(ctx, RX_ERR_FORMAT, "%s: %s: %g: must be an integer in %d..%d",
		                file, field, d, lo, hi);
	if (d < lo || d > hi)
		return rx_error(ctx, d < lo ? RX_ERR_FORMAT : st_range,
		                "%s: %s: %.0f: must be an integer in %d..%d", file, field, d, lo,
		                hi);
	*out = (int)d;
	return RX_OK;
}

enum rx_status rx_json_get_num(struct rx_ctx *ctx, const char *file, const cJSON *obj,
                               const char *prefix, const char *key, int positive, double *out)
{
	char field[256];
	const cJSON *v;
	enum rx_status st = rx_json_get(ctx, file, obj, prefix, key, cJSON_Number, 1, &v);

	if (st != RX_OK)
		return st;
	rx_json_field(field, sizeof(field), prefix, key);
	if (!isfinite(v->valuedouble) || (positive && !(v->valuedouble > 0)))
		return rx_error(ctx, RX_ERR_FORMAT, "%s: %s: %g: must be a finite number%s", file,
		                field, v->valuedouble, positive ? " > 0" : "");
	*out = v->valuedouble;
	return RX_OK;
}

enum rx_status rx_json_vec(struct rx_ctx *ctx, const char *file, const char *field, const cJSON *v,
                           int n, double *out)
{
	const cJSON *it;
	int i = 0;

	if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != n)
		goto bad;
	cJSON_ArrayForEach(it, v)
	{
		if (!cJSON_IsNumber(it) || !isfinite(it->valuedouble))
			goto bad;
		out[i++] = it->valuedouble;
	}
	return RX_OK;
bad:
	return rx_error(ctx, RX_ERR_FORMAT, "%s: %s: must be an array of %d finite numbers", file,
	                field, n);
}

/* Bundle file names stay inside the bundle: relative, and no ".." component
 * (so a bundle cannot make retex read files elsewhere by name). */
static int path_ok(const char *s)
{
	const char *p = s;

	if (!s[0] || s[0] == '/')
		return 0;
	while (*p) {
		size_t n = strcspn(p, "/");
		if (n == 2 && p[0] == '.' && p[1] == '.')
			return 0;
		p += n;
		if (*p == '/')
			p++;
	}
	return 1;
}

enum rx_status rx_json_get_path(struct rx_ctx *ctx, const char *file, const cJSON *obj,
                                const char *prefix, const char *key, int required, const char *dir,
                                char *out, size_t outsz)
{
	char field[256];
	const cJSON *v;
	enum rx_status st = rx_json_get(ctx, file, obj, prefix, key, cJSON_String, required, &v);

	out[0] = '\0';
	if (st != RX_OK || !v)
		return st;
	rx_json_field(field, sizeof(field), prefix, key);
	if (!path_ok(v->valuestring))
		return rx_error(ctx, RX_ERR_FORMAT,
		                "%s: %s: \"%s\": must be a relative path inside the bundle "
		                "(not absolute, no \"..\")",
		                file, field, v->valuestring);
	st = rx_fs_join(ctx, out, outsz, dir, v->valuestring);
	if (st != RX_OK) {
		out[0] = '\0';
		rx_ctx_prefix_error(ctx, "%s: %s: ", file, field);
	} else if ((st = rx_bundle_path_inside(ctx, file, field, dir, v->valuestring, out)) !=
	           RX_OK) {
		out[0] = '\0';
	}
	return st;
}

enum rx_status rx_json_check_header(struct rx_ctx *ctx, const char *file, const cJSON *root,
                                    const char *format)
{
	const cJSON *v;
	enum rx_status st = rx_json_get(ctx, file, root, NULL, "format", cJSON_String, 1, &v);
	double d;

	if (st != RX_OK)
		return st;
	if (strcmp(v->valuestring, format) != 0)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: format: expected \"%s\", got \"%.64s\"",
		                file, format, v->valuestring);
	st = rx_json_get(ctx, file, root, NULL, "version", cJSON_Number, 1, &v);
	if (st != RX_OK)
		return st;
	d = v->valuedouble;
	if (!isfinite(d) || d != floor(d) || d < 1)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: version: %g: must be an integer >= 1",
		                file, d);
	if (d != 1)
		return rx_error(ctx, RX_ERR_UNSUPPORTED,
		                "%s: version %.0f: unsupported (this retex reads version 1)", file,
		                d);
	return RX_OK;
}

cJSON *rx_json_double(double d)
{
	char buf[40];

	if (!isfinite(d))
		return NULL; /* JSON has no inf/NaN; writers check before */
	for (int prec = 15; prec <= 17; prec++) {
		snprintf(buf, sizeof(buf), "%.*g", prec, d);
		/* A locale with a decimal comma would make invalid JSON. */
		for (char *p = buf; *p; p++)
			if (*p == ',')
				*p = '.';
		if (strtod(buf, NULL) == d && (d != 0 || signbit(strtod(buf, NULL)) == signbit(d)))
			break;
	}
	return cJSON_CreateRaw(buf);
}

int rx_json_add(cJSON *obj, const char *key, cJSON *item)
{
	if (!item)
		return 0;
	if (!cJSON_AddItemToObject(obj, key, item)) {
		cJSON_Delete(item);
		return 0;
	}
	return 1;
}

int rx_json_add_to_array(cJSON *array, cJSON *item)
{
	if (!item)
		return 0;
	if (!cJSON_AddItemToArray(array, item)) {
		cJSON_Delete(item);
		return 0;
	}
	return 1;
}

enum rx_status rx_json_save(struct rx_ctx *ctx, const char *path, const cJSON *root)
{
	enum rx_status st;
	char *text = cJSON_Print(root);
	size_t n;

	if (!text)
		return rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory printing JSON", path);
	n = strlen(text);
	/* cJSON_Print ends without a newline; text files should end with one. */
	{
		char *t = rx_realloc_array(text, 1, n + 2);
		if (!t) {
			free(text);
			return rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory printing JSON", path);
		}
		text = t;
		text[n++] = '\n';
		text[n] = '\0';
	}
	st = rx_fs_write(ctx, path, text, n);
	free(text);
	return st;
}
