/* Pairs of small integers (vertex indices: the edges of a mesh) sorted by
 * one member then the other, by two counting passes (least significant
 * first, each stable): linear where qsort's n log n compares through a
 * function pointer were ~7 % of a try-on's CPU time (the Laplacian's and
 * the rim's edge lists, ~100 000 pairs a frame). */
#ifndef RX_CORE_SORT_H
#define RX_CORE_SORT_H

#include <stddef.h>
#include <stdint.h>

/* Sorts the n pairs at p (p[2k], p[2k + 1]) ascending by p[2k + major],
 * ties by the other member; every member < nkeys. Returns 0, or -1 when
 * out of memory (p unchanged). */
int rx_sort_pairs_u32(uint32_t *p, size_t n, uint32_t nkeys, int major);

#endif
