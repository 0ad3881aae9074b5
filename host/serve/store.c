/* The server's garments (store.h). */
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fs.h"
#include "core/rx.h"
#include "serve/store.h"
#include "serve/store_file.h"
#include "serve/store_impl.h"

int rx_store_id_ok(const char *id)
{
	size_t n = 0;

	for (; id && id[n]; n++)
		if (!((id[n] >= 'a' && id[n] <= 'z') || (id[n] >= 'A' && id[n] <= 'Z') ||
		      (id[n] >= '0' && id[n] <= '9') || id[n] == '_' || id[n] == '-'))
			return 0;
	return n >= 1 && n <= 64;
}

/* An item read or decoded, then prepared (its part from the cache folder
 * when there: *from_file); NULL (and errors on ctx) if not. */
enum rx_status rx_store_prepared(struct rx_store *st, struct rx_ctx *ctx, struct rx_item **it,
                                 int *from_file)
{
	enum rx_status s = rx_store_file_prepare(&st->files, ctx, &st->eo, *it, from_file);

	if (s != RX_OK) {
		rx_item_destroy(*it);
		*it = NULL;
	}
	return s;
}

/* Puts out least recently used catalogue and loaded items no request holds
 * until the store is within budget (uploads stay). A loaded entry goes
 * altogether (the loader makes it again), so its slot is free again. */
void rx_store_evict(struct rx_store *st)
{
	while (st->budget && st->bytes > st->budget) {
		struct entry *victim = NULL;
		for (size_t i = 0; i < st->n; i++) {
			struct entry *e = &st->e[i];
			if ((e->dir || e->loaded) && e->item && !e->refs &&
			    (!victim || e->last_use < victim->last_use))
				victim = e;
		}
		if (!victim)
			return;
		st->bytes -= victim->bytes;
		rx_item_destroy(victim->item);
		victim->item = NULL;
		if (victim->loaded) {
			size_t i = (size_t)(victim - st->e);
			memmove(victim, victim + 1, (st->n - i - 1) * sizeof(*victim));
			st->n--;
		}
	}
}

void rx_store_set_loader(struct rx_store *st, rx_store_loader load, void *user)
{
	pthread_mutex_lock(&st->lock);
	st->load = load;
	st->load_user = user;
	pthread_mutex_unlock(&st->lock);
}

/* A new entry for id from the loader (under the lock); NULL with the
 * loader's status in *s. */
static struct entry *load_new(struct rx_store *st, struct rx_ctx *ctx, const char *id,
                              enum rx_status *s)
{
	struct rx_item *it = NULL;
	struct entry *e;

	if (st->n >= STORE_MAX) {
		*s = rx_error(ctx, RX_ERR_LIMIT, "garment '%s': more than %d garments in memory",
		              id, STORE_MAX);
		return NULL;
	}
	if ((*s = st->load(st->load_user, ctx, id, &it)) != RX_OK)
		return NULL;
	e = &st->e[st->n++];
	memset(e, 0, sizeof(*e));
	snprintf(e->id, sizeof(e->id), "%.64s", id);
	snprintf(e->type, sizeof(e->type), "%s", rx_item_type(it));
	e->loaded = 1;
	e->item = it;
	e->bytes = rx_item_bytes(it);
	st->bytes += e->bytes;
	return e;
}

static struct entry *find(struct rx_store *st, const char *id)
{
	for (size_t i = 0; i < st->n; i++)
		if (!strcmp(st->e[i].id, id))
			return &st->e[i];
	return NULL;
}

enum rx_status rx_store_open(struct rx_ctx *ctx, const char *catalogue, size_t budget_bytes,
                             const struct rx_engine_opts *eo, struct rx_store **out)
{
	return rx_store_open_cached(ctx, catalogue, budget_bytes, eo, NULL, NULL, NULL, out);
}

static enum rx_status add(struct rx_store *st, struct rx_ctx *ctx, const struct rx_blob *photo,
                          const char *type, const struct rx_blob *mask, char *id, int *created,
                          int keep);

/* An upload of the cache folder taken back at open. */
static void add_kept(void *user, const char *id, const struct rx_blob *photo, const char *type,
                     const struct rx_blob *mask)
{
	struct rx_store *st = user;
	char got[24];
	int created;

	if (add(st, st->ctx, photo, type, mask, got, &created, 0) != RX_OK || strcmp(got, id)) {
		char msg[1300];
		snprintf(msg, sizeof(msg), "cache folder: upload %s not taken back: %s", id,
		         strcmp(got, id) ? "its content is another's" : rx_ctx_errmsg(st->ctx));
		rx_ctx_clear_error(st->ctx);
		atomic_fetch_add(&st->files.rejected, 1);
		if (st->files.warn)
			st->files.warn(st->files.warn_user, msg);
	}
}

enum rx_status rx_store_open_cached(struct rx_ctx *ctx, const char *catalogue, size_t budget_bytes,
                                    const struct rx_engine_opts *eo, const char *cache_dir,
                                    rx_store_warn warn, void *warn_user, struct rx_store **out)
{
	struct rx_store *st;
	enum rx_status s;

	*out = NULL;
	if (!(st = rx_alloc_array(1, sizeof(*st))))
		return rx_error(ctx, RX_ERR_NOMEM, "store: out of memory");
	if (!(st->e = rx_alloc_array(STORE_MAX, sizeof(*st->e)))) {
		free(st);
		return rx_error(ctx, RX_ERR_NOMEM, "store: out of memory");
	}
	if (pthread_mutex_init(&st->lock, NULL)) {
		free(st->e);
		free(st);
		return rx_error(ctx, RX_ERR_NOMEM, "store: no lock");
	}
	st->ctx = ctx;
	st->eo = *eo;
	st->budget = budget_bytes;
	st->files.warn = warn;
	st->files.warn_user = warn_user;
	if (cache_dir && !(st->files.dir = rx_strdup(cache_dir))) {
		rx_store_close(st);
		return rx_error(ctx, RX_ERR_NOMEM, "store: out of memory");
	}
	/* The folder made if missing, the catalogue's garments (their parts
	 * from it or into it), then the uploads kept there. */
	if ((cache_dir && (s = rx_fs_mkdir_p(ctx, cache_dir)) != RX_OK) ||
	    (catalogue && (s = rx_store_scan(st, catalogue)) != RX_OK) ||
	    (s = rx_store_file_uploads(&st->files, ctx, add_kept, st)) != RX_OK) {
		rx_store_close(st);
		return s;
	}
	*out = st;
	return RX_OK;
}

void rx_store_close(struct rx_store *st)
{
	if (!st)
		return;
	for (size_t i = 0; i < st->n; i++) {
		rx_item_destroy(st->e[i].item);
		free(st->e[i].dir);
		free(st->e[i].mask);
	}
	pthread_mutex_destroy(&st->lock);
	free(st->files.dir);
	free(st->e);
	free(st);
}

enum rx_status rx_store_get(struct rx_store *st, struct rx_ctx *ctx, const char *id,
                            const struct rx_item **item, int *hit)
{
	struct entry *e;
	enum rx_status s = RX_OK;

	*item = NULL;
	*hit = 0;
	pthread_mutex_lock(&st->lock);
	if (!(e = find(st, id)) && st->load && rx_store_id_ok(id)) {
		/* Made under the lock, as a catalogue miss is. */
		st->misses++;
		if (!(e = load_new(st, ctx, id, &s))) {
			pthread_mutex_unlock(&st->lock);
			return s;
		}
	} else if (!e) {
		pthread_mutex_unlock(&st->lock);
		return rx_error(ctx, RX_ERR_INVALID_ARG, "garment '%s': no such garment", id);
	} else if (e->item) {
		*hit = 1 | (e->from_file ? 2 : 0);
		st->hits++;
	} else {
		/* Read under the lock: a miss is rare and two readers of one
		 * bundle would only do the work twice. */
		st->misses++;
		if ((s = rx_store_entry_read(st, ctx, e, &e->item)) == RX_OK &&
		    (s = rx_store_prepared(st, ctx, &e->item, &e->from_file)) == RX_OK) {
			*hit = e->from_file ? 2 : 0;
			e->bytes = rx_item_bytes(e->item);
			st->bytes += e->bytes;
		}
	}
	if (s == RX_OK) {
		e->refs++;
		e->last_use = ++st->clock;
		*item = e->item;
		rx_store_evict(st);
	}
	pthread_mutex_unlock(&st->lock);
	return s;
}

void rx_store_put(struct rx_store *st, const char *id)
{
	struct entry *e;

	pthread_mutex_lock(&st->lock);
	if ((e = find(st, id)) && e->refs > 0)
		e->refs--;
	rx_store_evict(st);
	pthread_mutex_unlock(&st->lock);
}

/* FNV-1a, 64 bits: an id, not a defence (ids are not secrets). */
static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
	const unsigned char *b = p;

	for (size_t i = 0; i < n; i++)
		h = (h ^ b[i]) * 1099511628211ull;
	return h;
}

enum rx_status rx_store_add(struct rx_store *st, struct rx_ctx *ctx, const struct rx_blob *photo,
                            const char *type, const struct rx_blob *mask, char *id, int *created)
{
	return add(st, ctx, photo, type, mask, id, created, 1);
}

/* keep: the upload's bytes to the cache folder (0: they came from there). */
static enum rx_status add(struct rx_store *st, struct rx_ctx *ctx, const struct rx_blob *photo,
                          const char *type, const struct rx_blob *mask, char *id, int *created,
                          int keep)
{
	uint64_t h = 1469598103934665603ull;
	struct rx_item *it = NULL;
	struct entry *e;
	enum rx_status s;
	size_t bytes;
	int from_file = 0;

	*created = 0;
	h = fnv(h, type, strlen(type) + 1);
	h = fnv(h, photo->data, photo->size);
	if (mask && mask->data)
		h = fnv(h, mask->data, mask->size);
	snprintf(id, 24, "u%016llx", (unsigned long long)h);
	pthread_mutex_lock(&st->lock);
	e = find(st, id);
	pthread_mutex_unlock(&st->lock);
	if (e)
		return RX_OK;
	/* Decoded outside the lock: a photo takes milliseconds. */
	if ((s = rx_item_from_photo(ctx, photo, type, mask, &it)) != RX_OK ||
	    (s = rx_store_prepared(st, ctx, &it, &from_file)) != RX_OK)
		return s;
	bytes = rx_item_bytes(it);
	pthread_mutex_lock(&st->lock);
	if (find(st, id)) {
		s = RX_OK; /* a concurrent upload of the same photo won */
	} else if (st->n >= STORE_MAX || (st->budget && st->bytes + bytes > st->budget &&
	                                  (rx_store_evict(st), st->bytes + bytes > st->budget))) {
		s = rx_error(ctx, RX_ERR_LIMIT, "photo: the garment store is full (--cache-mb)");
	} else {
		e = &st->e[st->n++];
		memset(e, 0, sizeof(*e));
		snprintf(e->id, sizeof(e->id), "%s", id);
		snprintf(e->type, sizeof(e->type), "%s", rx_item_type(it));
		e->item = it;
		e->bytes = bytes;
		e->last_use = ++st->clock;
		e->from_file = from_file;
		st->bytes += bytes;
		it = NULL;
		*created = 1;
	}
	pthread_mutex_unlock(&st->lock);
	rx_item_destroy(it);
	if (*created && keep)
		rx_store_file_keep_upload(&st->files, ctx, id, photo, type, mask);
	return s;
}

char *rx_store_list_json(struct rx_store *st)
{
	size_t cap, len = 0;
	char *s;

	pthread_mutex_lock(&st->lock);
	cap = 32 + st->n * 128;
	if ((s = rx_alloc_array(cap, 1))) {
		len += (size_t)snprintf(s, cap, "{\"garments\":[");
		for (size_t i = 0; i < st->n; i++)
			len += (size_t)snprintf(s + len, cap - len,
			                        "%s{\"id\":\"%s\",\"type\":\"%s\"}", i ? "," : "",
			                        st->e[i].id, st->e[i].type);
		snprintf(s + len, cap - len, "]}");
	}
	pthread_mutex_unlock(&st->lock);
	return s;
}

void rx_store_stats(struct rx_store *st, unsigned long *hits, unsigned long *misses, size_t *bytes,
                    size_t *n)
{
	pthread_mutex_lock(&st->lock);
	*hits = st->hits;
	*misses = st->misses;
	*bytes = st->bytes;
	*n = st->n;
	pthread_mutex_unlock(&st->lock);
}

void rx_store_file_stats(struct rx_store *st, unsigned long *hits, unsigned long *misses,
                         unsigned long *rejected)
{
	*hits = atomic_load(&st->files.hits);
	*misses = atomic_load(&st->files.misses);
	*rejected = atomic_load(&st->files.rejected);
}
