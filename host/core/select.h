/* The k-th smallest of an array (k 0-based, k < n, n >= 1), reordering it
 * so that v[0..k) are no larger: Hoare's selection, linear on average, for
 * the medians of a frame (the renderer's shading, the refinement's side
 * ratios) where sorting tens of thousands of values was a visible share.
 * NaNs are not ordered: callers pass finite values. */
#ifndef RX_CORE_SELECT_H
#define RX_CORE_SELECT_H

#include <stddef.h>

float rx_select_kth_f32(float *v, size_t n, size_t k);
double rx_select_kth_f64(double *v, size_t n, size_t k);

#endif
