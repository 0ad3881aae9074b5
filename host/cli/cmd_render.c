/* retex render: texture a scene's garment with a garment photo through a
 * mapping, shade it from IR and write the composited frame. */
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"
#include "core/registry.h"
#include "io/bundle.h"
#include "io/imageio.h"
#include "render/render.h"

void rx_usage_render(void)
{
	printf("usage: retex render --scene DIR --garment DIR --mapping UV.pfm -o OUT.png\n"
	       "                    [--render cpu|vulkan] [--shading OUT.pfm] [--gain X] [--gamma "
	       "X]\n"
	       "\n"
	       "Renders the scene's garment with the garment bundle's photo: a mesh of the\n"
	       "garment pixels (depth back-projected with the intrinsics), texture coordinates\n"
	       "from the mapping (a 3-channel PFM the scene's size: garment x, y, 1; as\n"
	       "truth/uv.pfm), shading from the scene's IR (Lambert from depth without IR),\n"
	       "composited into the colour frame; pixels outside the garment mask are\n"
	       "unchanged. Pixels whose mapping is not finite or lies outside the photo are\n"
	       "not drawn.\n"
	       "\n"
	       "options:\n"
	       "  --render IMPL     cpu (the reference) or vulkan (default vulkan)\n"
	       "  --shading FILE    also write the shading map (1-channel PFM)\n"
	       "  --gain X, --gamma X  shading map S = gain * (IR / median IR)^gamma, clamped to\n"
	       "                    [0.2, 2] (defaults in host/render/render.h)\n");
}

int rx_cmd_render(struct rx_ctx *ctx, int argc, char **argv)
{
	const char *scene_dir = NULL, *garment_dir = NULL, *map_path = NULL, *out_path = NULL;
	const char *shade_path = NULL;
	enum rx_impl impl = RX_IMPL_VULKAN;
	struct rx_scene scene;
	struct rx_garment garment;
	struct rx_image uv = {0}, out = {0}, shade = {0};
	struct rx_render_mesh_buf mesh;
	struct rx_render_info info;
	struct rx_render *r = NULL;
	struct rx_render_params params;
	enum rx_status st;
	double d;

	memset(&scene, 0, sizeof(scene));
	memset(&garment, 0, sizeof(garment));
	memset(&mesh, 0, sizeof(mesh));
	rx_render_defaults(&params);
	for (int i = 1; i < argc; i += 2) {
		const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
		if (!v || !*v)
			return rx_cli_usage_error("render", "%s takes a value", a);
		if (!strcmp(a, "--scene"))
			scene_dir = v;
		else if (!strcmp(a, "--garment"))
			garment_dir = v;
		else if (!strcmp(a, "--mapping"))
			map_path = v;
		else if (!strcmp(a, "-o") || !strcmp(a, "--output"))
			out_path = v;
		else if (!strcmp(a, "--shading"))
			shade_path = v;
		else if (!strcmp(a, "--gain") || !strcmp(a, "--gamma")) {
			if (rx_cli_parse_double(v, &d) || !(d > 0 && d <= 100))
				return rx_cli_usage_error("render", "%s takes a number in (0, 100]",
				                          a);
			*(!strcmp(a, "--gain") ? &params.gain : &params.gamma) = (float)d;
		} else if (!strcmp(a, "--render")) {
			const struct rx_impl_entry *e;
			if (rx_cli_impl("render", a, &rx_render_registry, v, &e))
				return 2;
			impl = (enum rx_impl)e->impl;
		} else
			return rx_cli_usage_error("render", "unknown option '%s'", a);
	}
	if (!scene_dir || !garment_dir || !map_path || !out_path)
		return rx_cli_usage_error("render",
		                          "--scene, --garment, --mapping and -o are required");
	if (rx_cli_parse_only)
		return 0;
	if ((st = rx_scene_read(ctx, scene_dir, &scene)) != RX_OK)
		goto done;
	if ((st = rx_garment_read(ctx, garment_dir, &garment)) != RX_OK)
		goto done;
	if ((st = rx_pfm_read(ctx, map_path, &uv)) != RX_OK)
		goto done;
	if (uv.width != scene.width || uv.height != scene.height || uv.channels != 3) {
		st = rx_error(ctx, RX_ERR_FORMAT, "%s: %dx%d with %d channels, the scene is %dx%d",
		              map_path, uv.width, uv.height, uv.channels, scene.width,
		              scene.height);
		goto done;
	}
	if (!scene.mask.data) {
		st = rx_error(ctx, RX_ERR_FORMAT, "%s: the scene has no garment mask", scene_dir);
		goto done;
	}
	if ((st = rx_render_mesh_from_uv(ctx, &scene, &uv, garment.image.width,
	                                 garment.image.height, &mesh)) != RX_OK)
		goto done;
	if ((st = rx_render_create(ctx, impl, &r)) != RX_OK)
		goto done;
	if ((st = rx_render_set_garment(r, &garment.image)) != RX_OK)
		goto done;
	if ((st = rx_render_frame(r, &scene, &mesh.mesh, &params, &out, &shade, &info)) != RX_OK)
		goto done;
	if ((st = rx_png_write(ctx, out_path, &out)) != RX_OK)
		goto done;
	if (shade_path && (st = rx_pfm_write(ctx, shade_path, &shade)) != RX_OK)
		goto done;
	printf("retex render: %s, %zu triangles, shading %s, %zu pixels drawn, %zu filled -> %s\n",
	       rx_render_name(r), mesh.mesh.n_triangles,
	       info.shading == RX_RENDER_SHADE_IR ? "IR" : "Lambert (no usable IR)",
	       info.pixels_drawn, info.pixels_filled, out_path);
done:
	rx_render_destroy(r);
	rx_render_mesh_free(&mesh);
	rx_image_free(&uv);
	rx_image_free(&out);
	rx_image_free(&shade);
	rx_scene_free(&scene);
	rx_garment_free(&garment);
	return st == RX_OK ? 0 : rx_cli_fail(ctx, st);
}
