/* Fault injection (core/fault.h): a process-wide hit counter, the site table
 * RETEX_FAULT_COUNT asks for, written at exit. Only built with
 * RETEX_FAULT_INJECTION; it never allocates, so the allocation helpers can
 * call it. */
#ifdef RETEX_FAULT_INJECTION

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fault.h"

#define SITES_MAX 4096

struct site {
	const char *name;
	unsigned long first, last, count;
};

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static int inited;
static unsigned long target; /* 0: inject nothing */
static unsigned long hits;
static const char *site_filter; /* RETEX_FAULT_SITE: k counts these hits only */
static unsigned long site_hits;
static const char *count_path;
static const char *injected_site;
static struct site sites[SITES_MAX];
static size_t n_sites;

static void write_table(void)
{
	FILE *f = fopen(count_path, "w");

	if (!f)
		return;
	if (injected_site)
		fprintf(f, "injected %lu%s%s %s\n", target, site_filter ? " of " : "",
		        site_filter ? site_filter : "", injected_site);
	for (size_t i = 0; i < SITES_MAX; i++)
		if (sites[i].name)
			fprintf(f, "%lu %lu %lu %s\n", sites[i].first, sites[i].last,
			        sites[i].count, sites[i].name);
	fclose(f);
}

static void init(void)
{
	const char *k = getenv("RETEX_FAULT");

	inited = 1;
	target = k ? strtoul(k, NULL, 10) : 0;
	site_filter = getenv("RETEX_FAULT_SITE");
	if (site_filter && !*site_filter)
		site_filter = NULL;
	count_path = getenv("RETEX_FAULT_COUNT");
	if (count_path && *count_path)
		atexit(write_table);
	else
		count_path = NULL;
}

/* Sites are string literals, so equal pointers are equal sites; the string
 * compare catches a literal the compiler did not merge. */
static void record(const char *name, unsigned long hit)
{
	size_t h = 5381, i;

	for (const char *p = name; *p; p++)
		h = h * 33 + (unsigned char)*p;
	for (i = h % SITES_MAX;; i = (i + 1) % SITES_MAX) {
		struct site *s = &sites[i];
		if (!s->name) {
			if (n_sites + 1 >= SITES_MAX)
				return;
			s->name = name;
			s->first = hit;
			n_sites++;
		} else if (s->name != name && strcmp(s->name, name) != 0) {
			continue;
		}
		s->last = hit;
		s->count++;
		return;
	}
}

int rx_fault_hit(const char *site)
{
	int fail;

	pthread_mutex_lock(&lock);
	if (!inited)
		init();
	hits++;
	if (count_path)
		record(site, hits);
	if (site_filter)
		fail = strstr(site, site_filter) && ++site_hits == target;
	else
		fail = target && hits == target;
	if (fail)
		injected_site = site;
	pthread_mutex_unlock(&lock);
	return fail;
}

#else
/* ISO C wants something in every translation unit. */
typedef int rx_fault_unused;
#endif
