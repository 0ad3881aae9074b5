/* PLY meshes as rx_mesh_read sees them (rx_mesh_parse_ply on the file's
 * bytes); a mesh it accepts must pass rx_mesh_validate. */
#include "fuzz.h"
#include "mesh/mesh.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct rx_ctx *ctx = NULL;
	struct rx_mesh m;
	enum rx_status st;

	memset(&m, 0, sizeof(m));
	if (rx_ctx_create(&ctx) != RX_OK)
		return 0;
	st = rx_mesh_parse_ply(ctx, "fuzz.ply", data, size, &m);
	fuzz_check_error(ctx, st);
	if (st == RX_OK && rx_mesh_validate(ctx, &m) != RX_OK)
		abort();
	rx_mesh_free(&m);
	rx_ctx_destroy(ctx);
	return 0;
}
