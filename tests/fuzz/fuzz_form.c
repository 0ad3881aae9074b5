/* retex serve's request decoder (host/serve/form.h): the fields of a
 * multipart body as they stream in, then their meaning for POST /v1/tryon
 * and POST /v1/garments, then the scene they describe (rx_scene_from_desc:
 * images decoded and checked). Input: records of [name index][length, 2
 * bytes little-endian][bytes][chunk split], names from the routes' fields
 * and a few others. Every refusal must be an HTTP status with a message,
 * every scene one the readers would accept. */
#include "fuzz.h"
#include "io/inputs.h"
#include "serve/form.h"

static const char *const names[] = {"color",        "depth",  "ir",     "mask",    "intrinsics",
                                    "depth_unit_m", "joints", "method", "garment", "report",
                                    "photo",        "type",   "colour", "x"};
#define N_NAMES (sizeof(names) / sizeof(names[0]))

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct rx_form *form = calloc(1, sizeof(*form));
	struct rx_capture_desc d;
	struct rx_form_error fe;
	struct rx_blob photo, mask;
	const char *ids[RX_FORM_MAX_GARMENTS], *method, *type;
	size_t n_ids, i = 0;
	int report, http = 0;

	if (!form)
		return 0;
	form->limit = 1 << 20;
	while (i + 4 <= size && !http) {
		const char *name = names[data[i] % N_NAMES];
		size_t len = (size_t)data[i + 1] | (size_t)data[i + 2] << 8, split = data[i + 3];
		i += 4;
		if (len > size - i)
			len = size - i;
		split = len ? split % (len + 1) : 0;
		http = rx_form_add(form, name, (const char *)data + i, 0, split);
		if (!http && len > split)
			http = rx_form_add(form, name, (const char *)data + i + split, split,
			                   len - split);
		i += len;
	}
	if (!http) {
		if (rx_form_tryon(form, &d, ids, &n_ids, &report, &method, &fe) == 0) {
			struct rx_ctx *ctx = NULL;
			struct rx_scene s;
			enum rx_status st;
			if (n_ids < 1 || n_ids > RX_FORM_MAX_GARMENTS)
				abort();
			if (rx_ctx_create(&ctx) == RX_OK) {
				st = rx_scene_from_desc(ctx, &d, &s);
				fuzz_check_error(ctx, st);
				if (st == RX_OK &&
				    (rx_scene_check(ctx, &s) != RX_OK || !s.depth.data))
					abort();
				rx_scene_free(&s);
				rx_ctx_destroy(ctx);
			}
		} else if (fe.http < 400 || fe.http > 499 || !fe.msg[0]) {
			abort();
		}
		if (rx_form_garment(form, &photo, &type, &mask, &fe) == 0) {
			if (!photo.data || !type)
				abort();
		} else if (fe.http < 400 || fe.http > 499 || !fe.msg[0]) {
			abort();
		}
	}
	rx_form_free(form);
	free(form);
	return 0;
}
