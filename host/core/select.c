#include "core/select.h"

/* One algorithm for both element types. */
#define RX_SELECT_KTH(name, T)                                                                     \
	T name(T *v, size_t n, size_t k)                                                           \
	{                                                                                          \
		size_t lo = 0, hi = n - 1;                                                         \
                                                                                                   \
		while (lo < hi) {                                                                  \
			T pivot = v[lo + (hi - lo) / 2], t;                                        \
			size_t i = lo, j = hi;                                                     \
			while (i <= j) {                                                           \
				while (v[i] < pivot)                                               \
					i++;                                                       \
				while (v[j] > pivot)                                               \
					j--;                                                       \
				if (i <= j) {                                                      \
					t = v[i], v[i] = v[j], v[j] = t;                           \
					i++;                                                       \
					if (j == 0)                                                \
						break;                                             \
					j--;                                                       \
				}                                                                  \
			}                                                                          \
			/* v[lo..j] <= pivot, v[i..hi] >= pivot, in between == pivot */            \
			if (k <= j && j != (size_t)-1)                                             \
				hi = j;                                                            \
			else if (k >= i)                                                           \
				lo = i;                                                            \
			else                                                                       \
				return v[k];                                                       \
		}                                                                                  \
		return v[k];                                                                       \
	}

RX_SELECT_KTH(rx_select_kth_f32, float)
RX_SELECT_KTH(rx_select_kth_f64, double)
