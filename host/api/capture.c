/* Captures and items of the public API: the internal scene and garment
 * behind an opaque, immutable handle. */
#include <stdlib.h>

#include "api/api_impl.h"
#include "api/part_cache.h"
#include "pipeline/map_impl.h"
#include "io/inputs.h"

static enum rx_status new_capture(struct rx_ctx *ctx, struct rx_capture **out)
{
	if (!ctx || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "capture: NULL argument");
	*out = rx_alloc_array(1, sizeof(**out));
	return *out ? RX_OK : rx_error(ctx, RX_ERR_NOMEM, "capture: out of memory");
}

enum rx_status rx_capture_load(struct rx_ctx *ctx, const char *dir, struct rx_capture **out)
{
	enum rx_status st = new_capture(ctx, out);

	if (st == RX_OK && (st = rx_scene_read(ctx, dir, &(*out)->s)) != RX_OK) {
		free(*out);
		*out = NULL;
	}
	return st;
}

enum rx_status rx_capture_create(struct rx_ctx *ctx, const struct rx_capture_desc *d,
                                 struct rx_capture **out)
{
	enum rx_status st = new_capture(ctx, out);

	if (st == RX_OK && (st = rx_scene_from_desc(ctx, d, &(*out)->s)) != RX_OK) {
		free(*out);
		*out = NULL;
	}
	return st;
}

void rx_capture_destroy(struct rx_capture *c)
{
	if (!c)
		return;
	rx_scene_free(&c->s);
	free(c);
}

void rx_capture_size(const struct rx_capture *c, int *width, int *height)
{
	if (width)
		*width = c ? c->s.width : 0;
	if (height)
		*height = c ? c->s.height : 0;
}

static enum rx_status new_item(struct rx_ctx *ctx, struct rx_item **out)
{
	if (!ctx || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "item: NULL argument");
	*out = rx_alloc_array(1, sizeof(**out));
	return *out ? RX_OK : rx_error(ctx, RX_ERR_NOMEM, "item: out of memory");
}

enum rx_status rx_item_load(struct rx_ctx *ctx, const char *dir, struct rx_item **out)
{
	enum rx_status st = new_item(ctx, out);

	if (st == RX_OK && (st = rx_garment_read(ctx, dir, &(*out)->g)) != RX_OK) {
		free(*out);
		*out = NULL;
	}
	return st;
}

enum rx_status rx_item_from_photo(struct rx_ctx *ctx, const struct rx_blob *photo, const char *type,
                                  const struct rx_blob *mask, struct rx_item **out)
{
	enum rx_garment_type t;
	enum rx_status st = new_item(ctx, out);

	if (st != RX_OK)
		return st;
	if ((st = rx_garment_type_parse(ctx, type ? type : "", &t)) != RX_OK ||
	    (st = rx_garment_from_photo(ctx, photo, t, mask, &(*out)->g)) != RX_OK) {
		free(*out);
		*out = NULL;
	}
	return st;
}

enum rx_status rx_item_prepare(struct rx_ctx *ctx, struct rx_item *it,
                               const struct rx_engine_opts *o)
{
	struct rx_engine_opts def;
	struct rx_pipeline_opts po;
	enum rx_status st;

	if (!ctx || !it)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "rx_item_prepare: NULL argument");
	if (!o) {
		rx_engine_defaults(&def);
		o = &def;
	}
	if ((st = rx_api_pipeline_opts(ctx, o, &po)) != RX_OK)
		return st;
	rx_map_garment_destroy(it->part);
	it->part = NULL;
	it->g.prepared = NULL;
	if ((st = rx_map_garment_create(ctx, &it->g, &po.map, &it->part)) != RX_OK)
		return st;
	if ((st = rx_item_part_finish(ctx, it, o)) != RX_OK) {
		rx_map_garment_destroy(it->part);
		it->part = NULL;
		return st;
	}
	it->g.prepared = it->part;
	return RX_OK;
}

size_t rx_item_bytes(const struct rx_item *it)
{
	size_t px;

	if (!it)
		return 0;
	px = (size_t)it->g.image.width * (size_t)it->g.image.height;
	/* photo RGB, its mask; the part's mask and nearest-pixel table, its
	 * outline table */
	return sizeof(*it) + px * 3 + (it->g.mask.data ? px : 0) + (it->part ? px * 5 : 0) +
	       (it->part && it->part->outline ? px * 4 : 0);
}

void rx_item_destroy(struct rx_item *it)
{
	if (!it)
		return;
	rx_map_garment_destroy(it->part);
	rx_garment_free(&it->g);
	free(it);
}

const char *rx_item_type(const struct rx_item *it)
{
	return it ? rx_garment_type_name(it->g.type) : "";
}
