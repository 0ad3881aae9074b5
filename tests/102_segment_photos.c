/* Segmentation of real flat-garment photos (../shared/photos, never copied
 * into the project; skipped when RETEX_PHOTOS does not name that folder).
 * There is no ground truth for them, so the checks are what a correct mask
 * must satisfy: a plausible share of the frame, clear of the border as the
 * photos are laid out, the contour conventions, determinism, and agreement
 * between full-size GrabCut and GrabCut on the shrunk photo. The overlays
 * were also checked by eye (docs/segment.md). */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>

#include "io/imageio.h"
#include "rxtest.h"
#include "segcheck.h"
#include "segment/segment.h"

static void one_photo(struct rx_ctx *ctx, const char *path, const char *name)
{
	struct rx_garment g = {0};
	struct rx_image m = {0}, m2 = {0}, small = {0}, rgb = {0};
	struct rx_segment_opts o;
	struct rx_segment_info info;
	size_t on = 0;
	int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1, margin;
	double frac, iou;

	RXT_OK(ctx, rx_png_read(ctx, path, &rgb));
	if (!rgb.data)
		return;
	/* The photos are RGB JPEGs; the garment reader would convert others. */
	RXT_CHECK(rgb.channels == 3 && rgb.type == RX_PIX_U8, "%s: RGB", name);
	g.type = RX_GARMENT_TSHIRT;
	g.image = rgb;
	rx_segment_defaults(&o);
	RXT_OK(ctx, rx_segment_garment(ctx, &g, &o, &m, &info));
	if (!m.data)
		goto out;
	for (int y = 0; y < m.height; y++)
		for (int x = 0; x < m.width; x++)
			if (*rx_image_u8(&m, x, y)) {
				on++;
				x0 = x < x0 ? x : x0;
				x1 = x > x1 ? x : x1;
				y0 = y < y0 ? y : y0;
				y1 = y > y1 ? y : y1;
			}
	frac = (double)on / ((double)m.width * m.height);
	margin = m.width / 50;
	fprintf(stderr, "%s: %.1f%% of the frame, box %d..%d x %d..%d\n", name, 100 * frac, x0, x1,
	        y0, y1);
	RXT_CHECK(frac > 0.15 && frac < 0.75, "%s: garment covers %.1f%% of the frame", name,
	          100 * frac);
	RXT_CHECK(x0 > margin && y0 > margin && x1 < m.width - margin && y1 < m.height - margin,
	          "%s: clear of the border", name);
	RXT_CHECK(x1 - x0 > m.width / 3 && y1 - y0 > m.height / 3, "%s: not a fragment", name);
	segchk_contour(ctx, &m, RX_SEGMENT_POINTS_REGISTER, name);
	RXT_OK(ctx, rx_segment_garment(ctx, &g, &o, &m2, &info));
	RXT_CHECK(m2.data && memcmp(m.data, m2.data, rx_image_bytes(&m)) == 0, "%s: deterministic",
	          name);
	o.max_side = 384;
	RXT_OK(ctx, rx_segment_garment(ctx, &g, &o, &small, &info));
	iou = small.data ? rx_segment_iou(&m, &small) : 0;
	fprintf(stderr, "%s: GrabCut at %dx%d vs full size: IoU %.4f\n", name, info.work_width,
	        info.work_height, iou);
	RXT_CHECK(iou >= 0.97, "%s: shrunk and full size agree: IoU %.4f", name, iou);
out:
	rx_image_free(&m);
	rx_image_free(&m2);
	rx_image_free(&small);
	rx_image_free(&rgb);
}

int main(void)
{
	const char *dir = getenv("RETEX_PHOTOS");
	struct rx_ctx *ctx;
	struct dirent *e;
	DIR *d;
	int n = 0;

	if (!dir || !(d = opendir(dir)))
		RXT_SKIP("no photos: RETEX_PHOTOS (%s) is not a folder", dir ? dir : "unset");
	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	while ((e = readdir(d)) != NULL) {
		char path[4096];
		size_t len = strlen(e->d_name);
		if (len < 5 || strcmp(e->d_name + len - 4, ".jpg"))
			continue;
		snprintf(path, sizeof(path), "%s/%s", dir, e->d_name);
		one_photo(ctx, path, e->d_name);
		n++;
	}
	closedir(d);
	rx_ctx_destroy(ctx);
	if (n == 0)
		RXT_SKIP("no .jpg photos in %s", dir);
	return rxt_done();
}
