/* The catalogue folder of the garment store (store_impl.h): garment bundle
 * folders by folder name, and bare photos NAME.png, NAME.jpg or NAME.jpeg
 * whose type is in the sidecar NAME.json ({"type": "tshirt"}), with an
 * optional mask NAME.mask.png (docs/serving.md). A photo without a usable
 * sidecar is skipped with one warning naming it. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "core/fs.h"
#include "core/rx.h"
#include "io/json.h"
#include "serve/store_impl.h"

/* One line: "catalogue: PATH: skipped: WHY". */
static void skipped(struct rx_store *st, const char *path, const char *why)
{
	char msg[4400];

	snprintf(msg, sizeof(msg), "catalogue: %.4000s: skipped: %.300s", path, why);
	if (st->files.warn)
		st->files.warn(st->files.warn_user, msg);
}

/* The length of name's base when it is a photo's (.png, .jpg, .jpeg, any
 * case), else 0. */
static size_t photo_base(const char *name)
{
	static const char *const ext[] = {".png", ".jpg", ".jpeg"};
	size_t n = strlen(name);

	for (int i = 0; i < 3; i++) {
		size_t k = strlen(ext[i]);
		if (n > k && !strcasecmp(name + n - k, ext[i]))
			return n - k;
	}
	return 0;
}

/* The type of sidecar path ({"type": "..."}) into type; 0, or -1 with why. */
static int sidecar_type(struct rx_ctx *ctx, const char *path, char *type, size_t n,
                        const char **why)
{
	void *buf = NULL;
	size_t len = 0;
	cJSON *j = NULL;
	const cJSON *t;
	int rc = -1;

	*why = "no NAME.json beside it with {\"type\": \"tshirt\"} (or longsleeve, pants)";
	if (access(path, F_OK) != 0)
		return -1;
	if (rx_fs_read(ctx, path, 65536, &buf, &len) != RX_OK ||
	    rx_json_parse(ctx, path, buf, len, &j) != RX_OK) {
		*why = "its NAME.json does not read as JSON";
	} else if (!cJSON_IsString(t = cJSON_GetObjectItemCaseSensitive(j, "type")) ||
	           strlen(t->valuestring) >= n) {
		*why = "its NAME.json has no \"type\" string";
	} else {
		snprintf(type, n, "%s", t->valuestring);
		rc = 0;
	}
	rx_ctx_clear_error(ctx);
	cJSON_Delete(j);
	free(buf);
	return rc;
}

enum rx_status rx_store_entry_read(struct rx_store *st, struct rx_ctx *ctx, const struct entry *e,
                                   struct rx_item **out)
{
	struct rx_blob photo = {e->dir, NULL, 0}, mask = {e->mask, NULL, 0};

	(void)st;
	if (!e->photo)
		return rx_item_load(ctx, e->dir, out);
	return rx_item_from_photo(ctx, &photo, e->type, e->mask ? &mask : NULL, out);
}

static int by_id(const void *a, const void *b)
{
	return strcmp(((const struct entry *)a)->id, ((const struct entry *)b)->id);
}

/* Whether de is a catalogue garment: a bundle folder, or a photo with its
 * sidecar (into e); 0 to skip it. A skipped photo is warned about. */
static int garment_of(struct rx_store *st, const char *dir, const char *name, struct entry *e)
{
	char path[4096], side[4200], id[72];
	const char *why = NULL;
	size_t base = photo_base(name);
	struct stat sb;

	snprintf(path, sizeof(path), "%s/%s", dir, name);
	memset(e, 0, sizeof(*e));
	if (!base) {
		snprintf(side, sizeof(side), "%s/garment.json", path);
		if (!rx_store_id_ok(name) || stat(side, &sb) != 0 || !S_ISREG(sb.st_mode))
			return 0;
		snprintf(e->id, sizeof(e->id), "%.64s", name);
		return (e->dir = rx_strdup(path)) ? 1 : -1;
	}
	snprintf(id, sizeof(id), "%.*s", (int)(base < 70 ? base : 70), name);
	if (base > 5 && !strcmp(id + base - 5, ".mask"))
		return 0; /* a photo's mask */
	if (!rx_store_id_ok(id)) {
		skipped(st, path, "its name is not a garment id (1 to 64 of A-Z a-z 0-9 _ -)");
		return 0;
	}
	snprintf(side, sizeof(side), "%s/%s.json", dir, id);
	if (sidecar_type(st->ctx, side, e->type, sizeof(e->type), &why) != 0) {
		skipped(st, path, why);
		return 0;
	}
	snprintf(e->id, sizeof(e->id), "%s", id);
	e->photo = 1;
	snprintf(side, sizeof(side), "%s/%s.mask.png", dir, id);
	if (!(e->dir = rx_strdup(path)) ||
	    (access(side, F_OK) == 0 && !(e->mask = rx_strdup(side))))
		return -1;
	return 1;
}

enum rx_status rx_store_scan(struct rx_store *st, const char *dir)
{
	DIR *d = opendir(dir);
	struct dirent *de;
	enum rx_status s = RX_OK;
	size_t first = st->n;

	if (!d)
		return rx_error(st->ctx, RX_ERR_IO, "%s: cannot open the catalogue", dir);
	while ((de = readdir(d)) && s == RX_OK) {
		struct entry *e;
		int k;
		if (st->n >= STORE_MAX) {
			s = rx_error(st->ctx, RX_ERR_LIMIT, "%s: more than %d garments", dir,
			             STORE_MAX);
			break;
		}
		e = &st->e[st->n];
		if ((k = garment_of(st, dir, de->d_name, e)) < 0) {
			free(e->dir);
			s = rx_error(st->ctx, RX_ERR_NOMEM, "catalogue: out of memory");
			break;
		}
		if (!k)
			continue;
		for (size_t i = first; i < st->n; i++)
			if (!strcmp(st->e[i].id, e->id))
				k = 0; /* NAME/ and NAME.png: one id */
		if (!k) {
			skipped(st, e->dir, "another garment has its name");
			free(e->dir);
			free(e->mask);
			continue;
		}
		st->n++;
		if ((s = rx_store_entry_read(st, st->ctx, e, &e->item)) != RX_OK ||
		    (s = rx_store_prepared(st, st->ctx, &e->item, &e->from_file)) != RX_OK) {
			rx_ctx_prefix_error(st->ctx, "catalogue %s: ", e->id);
			break;
		}
		snprintf(e->type, sizeof(e->type), "%s", rx_item_type(e->item));
		e->bytes = rx_item_bytes(e->item);
		e->last_use = ++st->clock;
		st->bytes += e->bytes;
		rx_store_evict(st);
	}
	closedir(d);
	qsort(st->e + first, st->n - first, sizeof(*st->e), by_id);
	return s;
}
