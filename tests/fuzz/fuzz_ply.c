/* PLY meshes as rx_mesh_read sees them (rx_mesh_parse_ply on the file's
 * bytes); a mesh it accepts must pass rx_mesh_validate. */
#include "fuzz_mesh.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	return fuzz_mesh(rx_mesh_parse_ply, "fuzz.ply", data, size);
}
