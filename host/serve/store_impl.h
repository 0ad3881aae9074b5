/* The garment store's insides (store.h), shared by store.c (lookups,
 * uploads, eviction) and store_catalogue.c (the catalogue folder). */
#ifndef RX_SERVE_STORE_IMPL_H
#define RX_SERVE_STORE_IMPL_H

#include <pthread.h>

#include "serve/store.h"
#include "serve/store_file.h"

#define STORE_MAX 4096 /* garments, catalogue and uploads together */

struct entry {
	char id[72];
	char type[16];
	char *dir;            /* catalogue bundle or photo; NULL for an upload */
	char *mask;           /* a catalogue photo's mask file; NULL: none */
	int photo;            /* dir is a photo file of type, not a bundle folder */
	int loaded;           /* made by the loader: put out like the catalogue's */
	struct rx_item *item; /* NULL while put out */
	size_t bytes;
	int refs;
	unsigned long last_use;
	int from_file; /* its part was read from the cache folder */
};

struct rx_store {
	pthread_mutex_t lock;
	struct rx_ctx *ctx;
	struct rx_engine_opts eo;
	size_t budget, bytes;
	unsigned long clock, hits, misses;
	struct entry *e;
	size_t n;
	rx_store_loader load;
	void *load_user;
	struct rx_store_files files;
};

/* An item read or decoded, then prepared (its part from the cache folder
 * when there: *from_file); *it NULL (and errors on ctx) if not. */
enum rx_status rx_store_prepared(struct rx_store *st, struct rx_ctx *ctx, struct rx_item **it,
                                 int *from_file);
/* Puts out catalogue items no request holds until within budget. */
void rx_store_evict(struct rx_store *st);
/* The catalogue folder's garments into st (store_catalogue.c). */
enum rx_status rx_store_scan(struct rx_store *st, const char *dir);
/* A catalogue entry's item read again from its bundle or photo. */
enum rx_status rx_store_entry_read(struct rx_store *st, struct rx_ctx *ctx, const struct entry *e,
                                   struct rx_item **out);

#endif
