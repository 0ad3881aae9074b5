/* Counting sorts of index pairs (sort.h). */
#include <stdlib.h>
#include <string.h>

#include "core/rx.h"
#include "core/sort.h"

/* One stable pass: src's pairs into dst in order of member m. count: nkeys
 * + 1 entries. */
static void pass(const uint32_t *src, uint32_t *dst, size_t n, uint32_t nkeys, int m, size_t *count)
{
	memset(count, 0, ((size_t)nkeys + 1) * sizeof(*count));
	for (size_t k = 0; k < n; k++)
		count[src[2 * k + m] + 1]++;
	for (size_t key = 0; key < nkeys; key++)
		count[key + 1] += count[key];
	for (size_t k = 0; k < n; k++) {
		size_t at = count[src[2 * k + m]]++;
		dst[2 * at] = src[2 * k];
		dst[2 * at + 1] = src[2 * k + 1];
	}
}

int rx_sort_pairs_u32(uint32_t *p, size_t n, uint32_t nkeys, int major)
{
	uint32_t *tmp;
	size_t *count;

	if (n < 2)
		return 0;
	tmp = rx_malloc_array(n, 2 * sizeof(*tmp));
	count = rx_malloc_array((size_t)nkeys + 1, sizeof(*count));
	if (!tmp || !count) {
		free(tmp);
		free(count);
		return -1;
	}
	pass(p, tmp, n, nkeys, !major, count); /* the minor member first */
	pass(tmp, p, n, nkeys, major, count);  /* stable: the minor order kept */
	free(tmp);
	free(count);
	return 0;
}
