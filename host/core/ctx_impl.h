/* The context's insides, for host/core only (devices hook their state here). */
#ifndef RX_CORE_CTX_IMPL_H
#define RX_CORE_CTX_IMPL_H

#include "core/rx.h"
#include "core/simd.h"

#define RX_MSG_MAX 8192 /* room for an OpenCL build log excerpt */

struct rx_cl;
struct rx_vk;

struct rx_ctx {
	enum rx_status status;
	int threads;       /* rx_ctx_set_threads; 0: the online CPUs */
	enum rx_simd simd; /* read from RETEX_SIMD by rx_ctx_create */
	char msg[RX_MSG_MAX];
	char place[128];
	/* Devices are opened on first use and closed with the context. */
	struct rx_cl *cl;
	void (*cl_release)(struct rx_ctx *ctx);
	struct rx_vk *vk;
	void (*vk_release)(struct rx_ctx *ctx);
};

#endif
