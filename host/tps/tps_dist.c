/* The Euclidean distance tables (tps.h): a scene's straight tables are
 * 1.7 M distances (every mesh vertex to every source), on the scene's side
 * of a frame. b goes in blocks of points transposed to three arrays, so the
 * loop over them vectorises (the square root too), with the
 * operations of the plain loop in its order: the same bits. */
#ifndef __clang__          /* clang has no optimize pragma; the fuzz build is the only clang one */
#pragma GCC optimize("O3") /* and -fno-math-errno: CMakeLists.txt */
#endif
#include <math.h>

#include "tps/tps_impl.h"

#define DIST_BLOCK 64

enum rx_status rx_tps_dist_table(struct rx_ctx *ctx, size_t n_a, const double *a, size_t n_b,
                                 const double *b, float *out)
{
	double bx[DIST_BLOCK], by[DIST_BLOCK], bz[DIST_BLOCK];

	if (!a || !b || !out)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "tps distance table: NULL argument");
	for (size_t j0 = 0; j0 < n_b; j0 += DIST_BLOCK) {
		const size_t nj = n_b - j0 < DIST_BLOCK ? n_b - j0 : DIST_BLOCK;
		for (size_t j = 0; j < nj; j++) {
			bx[j] = b[3 * (j0 + j)];
			by[j] = b[3 * (j0 + j) + 1];
			bz[j] = b[3 * (j0 + j) + 2];
		}
		for (size_t i = 0; i < n_a; i++) {
			const double px = a[3 * i], py = a[3 * i + 1], pz = a[3 * i + 2];
			float *o = out + i * n_b + j0;
			for (size_t j = 0; j < nj; j++) {
				const double dx = px - bx[j], dy = py - by[j], dz = pz - bz[j];
				o[j] = (float)sqrt(dx * dx + dy * dy + dz * dz);
			}
		}
	}
	return RX_OK;
}
