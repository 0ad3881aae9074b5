/*
 * The request decoder of retex serve: the fields of a multipart/form-data
 * body (collected as they stream in) and their meaning for POST /v1/tryon
 * and POST /v1/garments. Pure functions on bytes, so a fuzzer can run them
 * (tests/fuzz/fuzz_form.c). Errors are an HTTP status, the field and a
 * message, never a crash: the server answers them as {"error","field"}.
 */
#ifndef RX_SERVE_FORM_H
#define RX_SERVE_FORM_H

#include <stddef.h>

#include "retex.h"

#define RX_FORM_MAX_FIELDS   48
#define RX_FORM_MAX_GARMENTS 16 /* garments per request */

struct rx_form_field {
	char name[32];
	char *data; /* NUL-terminated after size bytes */
	size_t size, cap;
};

struct rx_form {
	struct rx_form_field f[RX_FORM_MAX_FIELDS];
	int n;
	size_t total, limit; /* bytes so far, at most limit */
	int refused;         /* 413 (too large), 400 (too many fields or a bad name) */
	const char *why;     /* the refusal's message, static */
};

/* A chunk of field name's value at offset off (0 starts a new field, even
 * of a name seen before: garment repeats). Returns 0, or the HTTP status
 * that refuses the body (then form->refused). */
int rx_form_add(struct rx_form *form, const char *name, const char *data, size_t off, size_t size);
void rx_form_free(struct rx_form *form);

/* An error of a decoded request. */
struct rx_form_error {
	int http;          /* 400, 404, 413, 415, 422 */
	const char *field; /* static; "" when not one field */
	char msg[256];
};

/* POST /v1/tryon's fields into d (its blobs point into form) and the
 * garment ids (pointing into form), *report from report=1. 0, or the HTTP
 * status with *err filled. */
int rx_form_tryon(const struct rx_form *form, struct rx_capture_desc *d, const char **ids,
                  size_t *n_ids, int *report, const char **method, struct rx_form_error *err);
/* POST /v1/garments: photo, type, optional mask. */
int rx_form_garment(const struct rx_form *form, struct rx_blob *photo, const char **type,
                    struct rx_blob *mask, struct rx_form_error *err);

/* The request field a capture's error message (rx_capture_create's) is
 * about: "color", "depth", ..., or "" when it is not one field. Static. */
const char *rx_form_capture_field(const char *msg);
/* The report of a try-on of n garments, as retex serve's X-Retex-Report and
 * a worker's result carry it: [{"garment": id, "cached": 0|1, "report":
 * {...}}, ...], and "part_file": 1 after "cached" where the garment's part
 * was read from the cache folder. hit[k]: rx_store_get's (1 in memory, | 2
 * from a file). malloc'ed (free it); NULL: no memory. */
char *rx_form_report_json(const char **ids, const int *hit, struct rx_result **res, size_t n);

#endif
