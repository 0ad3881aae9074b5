/* The body of the PLY and OBJ targets: a mesh the parser accepts must pass
 * rx_mesh_validate. */
#ifndef RX_TESTS_FUZZ_MESH_H
#define RX_TESTS_FUZZ_MESH_H

#include "fuzz.h"
#include "mesh/mesh.h"

typedef enum rx_status (*fuzz_mesh_parser)(struct rx_ctx *ctx, const char *name, const void *buf,
                                           size_t len, struct rx_mesh *m);

static inline int fuzz_mesh(fuzz_mesh_parser parse, const char *name, const uint8_t *data,
                            size_t size)
{
	struct rx_ctx *ctx = NULL;
	struct rx_mesh m;
	enum rx_status st;

	memset(&m, 0, sizeof(m));
	if (rx_ctx_create(&ctx) != RX_OK)
		return 0;
	st = parse(ctx, name, data, size, &m);
	fuzz_check_error(ctx, st);
	if (st == RX_OK && rx_mesh_validate(ctx, &m) != RX_OK)
		abort();
	rx_mesh_free(&m);
	rx_ctx_destroy(ctx);
	return 0;
}

#endif
