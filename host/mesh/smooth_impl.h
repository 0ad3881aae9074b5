/* What an implementation of rx_smooth provides (host/mesh only). */
#ifndef RX_MESH_SMOOTH_IMPL_H
#define RX_MESH_SMOOTH_IMPL_H

#include <stdint.h>

#include "mesh/smooth.h"

#define RX_SMOOTH_MAX_RADIUS 192 /* ceil(3 * RX_SMOOTH_SIGMA_MAX) */

/* One checked call, as the implementations see it. All pointers are borrowed
 * for the duration of run(). */
struct rx_smooth_job {
	int width, height;
	int src_u16;            /* 1: src is uint16_t, 0 = no reading; 0: float */
	const void *src;        /* width × height samples, rows packed */
	const uint8_t *mask;    /* width × height, nonzero = valid; NULL = all valid */
	int radius;             /* ceil(3σ), 1..RX_SMOOTH_MAX_RADIUS */
	const double *weights;  /* radius + 1 taps g(0..radius), g(0) = 1 */
	const float *weights_f; /* the same taps as float, for devices */
	float *out;             /* width × height, written */
};

struct rx_smooth_ops {
	const char *name;
	enum rx_status (*init)(struct rx_smooth *s);
	enum rx_status (*run)(struct rx_smooth *s, const struct rx_smooth_job *job);
	void (*fini)(struct rx_smooth *s); /* also after a failed init */
};

struct rx_smooth {
	struct rx_ctx *ctx; /* borrowed */
	const struct rx_smooth_ops *ops;
	void *priv; /* the implementation's state, owned by it */
};

extern const struct rx_smooth_ops rx_smooth_cl_ops;
extern const struct rx_smooth_ops rx_smooth_vk_ops;

/* Vulkan push constants; mirrored by the push block in shaders/smooth.comp. */
struct rx_smooth_vk_push {
	uint32_t width, height;
	uint32_t radius;
	uint32_t pass;     /* 0: rows (src → num, den), 1: columns (num, den → out) */
	uint32_t src_u16;  /* 1: src words hold two uint16 samples; 0: float bits */
	uint32_t has_mask; /* 0: every pixel is in the mask */
};

#endif
