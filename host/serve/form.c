/* The request decoder of retex serve (form.h). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rx.h"
#include "serve/form.h"
#include "serve/store.h"

#define RX_STR_(x) #x
#define RX_STR(x)  RX_STR_(x)

static int refuse(struct rx_form *form, int http, const char *why)
{
	form->why = why;
	return form->refused = http;
}

int rx_form_add(struct rx_form *form, const char *name, const char *data, size_t off, size_t size)
{
	struct rx_form_field *f;
	size_t need;

	if (form->refused)
		return form->refused;
	if (!name || !name[0] || strlen(name) >= sizeof(f->name))
		return refuse(form, 400, "a field without a name or with one over 31 bytes");
	if (off == 0) {
		if (form->n >= RX_FORM_MAX_FIELDS)
			return refuse(form, 400, "more than " RX_STR(RX_FORM_MAX_FIELDS) " fields");
		f = &form->f[form->n++];
		memset(f, 0, sizeof(*f));
		snprintf(f->name, sizeof(f->name), "%s", name);
	}
	if (form->n == 0)
		return refuse(form, 400, "a field's data before its start");
	f = &form->f[form->n - 1];
	if (strcmp(f->name, name) || off != f->size) /* chunks of one field arrive in order */
		return refuse(form, 400, "a field's data out of order");
	if (rx_add_size(form->total, size, &need) || (form->limit && need > form->limit))
		return refuse(form, 413, "the body is larger than the limit");
	form->total = need;
	if (f->size + size + 1 > f->cap) {
		size_t cap = f->cap ? f->cap : 256;
		char *p;
		while (cap < f->size + size + 1)
			cap *= 2;
		if (!(p = rx_realloc_array(f->data, cap, 1)))
			return refuse(form, 503, "out of memory");
		f->data = p;
		f->cap = cap;
	}
	memcpy(f->data + f->size, data, size);
	f->size += size;
	f->data[f->size] = '\0';
	return 0;
}

void rx_form_free(struct rx_form *form)
{
	for (int i = 0; i < form->n; i++)
		free(form->f[i].data);
	form->n = 0;
}

static int fail(struct rx_form_error *err, int http, const char *field, const char *fmt, ...)
        __attribute__((format(printf, 4, 5)));
static int fail(struct rx_form_error *err, int http, const char *field, const char *fmt, ...)
{
	va_list ap;

	err->http = http;
	err->field = field;
	va_start(ap, fmt);
	vsnprintf(err->msg, sizeof(err->msg), fmt, ap);
	va_end(ap);
	return http;
}

static const struct rx_form_field *field(const struct rx_form *form, const char *name)
{
	for (int i = 0; i < form->n; i++)
		if (!strcmp(form->f[i].name, name))
			return &form->f[i];
	return NULL;
}

static struct rx_blob blob(const struct rx_form_field *f)
{
	struct rx_blob b = {NULL, NULL, 0};

	if (f) {
		b.data = f->data ? f->data : "";
		b.size = f->size;
	}
	return b;
}

/* "fx,fy,cx,cy": four finite numbers, fx and fy > 0. */
static int intrinsics(const char *s, double k[4])
{
	char *end;

	for (int i = 0; i < 4; i++) {
		k[i] = strtod(s, &end);
		if (end == s || !isfinite(k[i]) || (i < 3 && *end != ',') || (i == 3 && *end))
			return -1;
		s = end + 1;
	}
	return k[0] > 0 && k[1] > 0 ? 0 : -1;
}

static const char *const tryon_fields[] = {"color",      "depth",        "ir",     "mask",
                                           "intrinsics", "depth_unit_m", "joints", "method",
                                           "garment",    "report"};

int rx_form_tryon(const struct rx_form *form, struct rx_capture_desc *d, const char **ids,
                  size_t *n_ids, int *report, const char **method, struct rx_form_error *err)
{
	const struct rx_form_field *f;
	static const char *const images[] = {"color", "depth", "ir", "mask"};
	struct rx_blob *b[] = {&d->color, &d->depth, &d->ir, &d->mask};

	memset(d, 0, sizeof(*d));
	*n_ids = 0;
	*report = 0;
	*method = NULL;
	for (int i = 0; i < form->n; i++) {
		size_t k = 0, nk = sizeof(tryon_fields) / sizeof(tryon_fields[0]);
		while (k < nk && strcmp(form->f[i].name, tryon_fields[k]))
			k++;
		if (k == nk)
			return fail(err, 400, "", "unknown field '%.32s'", form->f[i].name);
		if (strcmp(form->f[i].name, "garment") &&
		    field(form, form->f[i].name) != &form->f[i])
			return fail(err, 400, tryon_fields[k], "%s: given twice", tryon_fields[k]);
	}
	for (int i = 0; i < 4; i++)
		*b[i] = blob(field(form, images[i]));
	if (!field(form, "color"))
		return fail(err, 400, "color", "color: missing (a PNG or JPEG)");
	if (!field(form, "depth"))
		return fail(err, 400, "depth", "depth: missing (a 16-bit PNG)");
	if ((f = field(form, "intrinsics"))) {
		double k[4];
		if (intrinsics(f->data ? f->data : "", k))
			return fail(err, 400, "intrinsics",
			            "intrinsics: fx,fy,cx,cy, four finite numbers, fx and fy > 0");
		d->has_intrinsics = 1;
		d->fx = k[0], d->fy = k[1], d->cx = k[2], d->cy = k[3];
	}
	if ((f = field(form, "depth_unit_m"))) {
		char *end;
		double u = strtod(f->data ? f->data : "", &end);
		if (!f->data || end == f->data || *end || !isfinite(u) || !(u > 0) || u > 1)
			return fail(err, 400, "depth_unit_m", "depth_unit_m: a number in (0, 1]");
		d->depth_unit_m = u;
	}
	if ((f = field(form, "joints")))
		d->joints_json = f->data ? f->data : "";
	if ((f = field(form, "method")))
		*method = f->data ? f->data : "";
	if ((f = field(form, "report")))
		*report = f->size == 1 && f->data[0] == '1';
	for (int i = 0; i < form->n; i++) {
		const char *id = form->f[i].data ? form->f[i].data : "";
		if (strcmp(form->f[i].name, "garment"))
			continue;
		if (*n_ids >= RX_FORM_MAX_GARMENTS)
			return fail(err, 413, "garment", "garment: at most %d a request",
			            RX_FORM_MAX_GARMENTS);
		if (!rx_store_id_ok(id) || strlen(id) != form->f[i].size)
			return fail(
			        err, 400, "garment",
			        "garment: an id is 1 to 64 of A-Z a-z 0-9 _ - (GET /v1/garments)");
		ids[(*n_ids)++] = id;
	}
	if (!*n_ids)
		return fail(err, 400, "garment", "garment: at least one id");
	return 0;
}

int rx_form_garment(const struct rx_form *form, struct rx_blob *photo, const char **type,
                    struct rx_blob *mask, struct rx_form_error *err)
{
	static const char *const names[] = {"photo", "type", "mask"};
	const struct rx_form_field *t = field(form, "type");

	for (int i = 0; i < form->n; i++) {
		const char *n = form->f[i].name;
		int k = 0;
		while (k < 3 && strcmp(n, names[k]))
			k++;
		if (k == 3)
			return fail(err, 400, "", "unknown field '%.32s'", n);
		if (field(form, n) != &form->f[i])
			return fail(err, 400, names[k], "%s: given twice", names[k]);
	}
	if (!field(form, "photo"))
		return fail(err, 400, "photo", "photo: missing (a PNG or JPEG)");
	if (!t || !t->data)
		return fail(err, 400, "type", "type: missing (tshirt, longsleeve, pants)");
	*photo = blob(field(form, "photo"));
	*mask = blob(field(form, "mask"));
	*type = t->data;
	return 0;
}

/* Shared by retex serve and retex worker (form.h). */
const char *rx_form_capture_field(const char *msg)
{
	static const char *const f[] = {"color",  "depth",      "ir",          "mask",
	                                "joints", "intrinsics", "depth_unit_m"};

	for (size_t i = 0; i < sizeof(f) / sizeof(f[0]); i++) {
		size_t n = strlen(f[i]);
		if (!strncmp(msg, f[i], n) && (msg[n] == ':' || msg[n] == ' '))
			return f[i];
	}
	if (strstr(msg, "intrinsics"))
		return "intrinsics";
	if (strstr(msg, "depth_unit"))
		return "depth_unit_m";
	if (strstr(msg, "joint"))
		return "joints";
	return "";
}

char *rx_form_report_json(const char **ids, const int *hit, struct rx_result **res, size_t n)
{
	size_t cap = 64, len = 0;
	char *s;

	for (size_t k = 0; k < n; k++)
		cap += strlen(rx_result_report(res[k])) + strlen(ids[k]) + 64;
	if (!(s = rx_malloc_array(cap, 1)))
		return NULL;
	len += (size_t)snprintf(s, cap, "[");
	for (size_t k = 0; k < n; k++)
		len += (size_t)snprintf(
		        s + len, cap - len, "%s{\"garment\":\"%s\",\"cached\":%d,%s\"report\":%s}",
		        k ? "," : "", ids[k], hit[k] & 1, hit[k] & 2 ? "\"part_file\":1," : "",
		        rx_result_report(res[k]));
	snprintf(s + len, cap - len, "]");
	return s;
}
