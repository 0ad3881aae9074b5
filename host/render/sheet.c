#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render/sheet.h"

#define GAP 8

static double sample(const struct rx_image *im, double x, double y, int c)
{
	int x0, y0, x1, y1, ch = im->channels == 1 ? 0 : c;
	double fx, fy;

	x = x < 0 ? 0 : x > im->width - 1 ? im->width - 1 : x;
	y = y < 0 ? 0 : y > im->height - 1 ? im->height - 1 : y;
	x0 = (int)x;
	y0 = (int)y;
	x1 = x0 + 1 < im->width ? x0 + 1 : x0;
	y1 = y0 + 1 < im->height ? y0 + 1 : y0;
	fx = x - x0;
	fy = y - y0;
	return (1 - fx) * (1 - fy) * rx_image_u8(im, x0, y0)[ch] +
	       fx * (1 - fy) * rx_image_u8(im, x1, y0)[ch] +
	       (1 - fx) * fy * rx_image_u8(im, x0, y1)[ch] + fx * fy * rx_image_u8(im, x1, y1)[ch];
}

enum rx_status rx_sheet_compose(struct rx_ctx *ctx, const struct rx_image *const *imgs, int rows,
                                int cols, int cell_h, struct rx_image *out)
{
	int colw[64], W = GAP, H = GAP + rows * (cell_h + GAP), x0 = GAP;
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	if (rows < 1 || cols < 1 || cols > 64 || cell_h < 8)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "sheet: bad layout %dx%d, cell %d", rows,
		                cols, cell_h);
	for (int c = 0; c < cols; c++) {
		colw[c] = 0;
		for (int r = 0; r < rows; r++) {
			const struct rx_image *im = imgs[r * cols + c];
			if (!im || !im->data)
				continue;
			if (im->type != RX_PIX_U8 || (im->channels != 1 && im->channels != 3))
				return rx_error(ctx, RX_ERR_INVALID_ARG,
				                "sheet: cell %d,%d is not 8-bit gray or RGB", r, c);
			int w = (int)lround((double)im->width * cell_h / im->height);
			colw[c] = w > colw[c] ? w : colw[c];
		}
		W += colw[c] + GAP;
	}
	st = rx_image_alloc(ctx, out, W, H, 3, RX_PIX_U8);
	if (st != RX_OK)
		return st;
	memset(out->data, 255, rx_image_bytes(out));
	for (int c = 0; c < cols; c++) {
		for (int r = 0; r < rows; r++) {
			const struct rx_image *im = imgs[r * cols + c];
			int y0 = GAP + r * (cell_h + GAP), w;
			double s;
			if (!im || !im->data)
				continue;
			s = (double)im->height / cell_h;
			w = (int)lround(im->width / s);
			for (int y = 0; y < cell_h; y++)
				for (int x = 0; x < w && x < colw[c]; x++) {
					uint8_t *o = rx_image_u8(out, x0 + x, y0 + y);
					for (int k = 0; k < 3; k++)
						o[k] = (uint8_t)lround(
						        sample(im, (x + 0.5) * s - 0.5,
						               (y + 0.5) * s - 0.5, k));
				}
		}
		x0 += colw[c] + GAP;
	}
	return RX_OK;
}

/* A perceptually ordered ramp (dark blue -> green -> yellow). */
static void ramp(double t, uint8_t *o)
{
	t = t < 0 ? 0 : t > 1 ? 1 : t;
	o[0] = (uint8_t)lround(255 * (t < 0.5 ? 0.1 + 0.2 * t : 0.2 + 1.6 * (t - 0.5)));
	o[1] = (uint8_t)lround(255 * (0.05 + 0.85 * t));
	o[2] = (uint8_t)lround(255 * (t < 0.5 ? 0.45 + 0.3 * t : 0.6 - 1.1 * (t - 0.5)));
}

enum rx_status rx_sheet_depth(struct rx_ctx *ctx, const struct rx_image *depth, double near_mm,
                              double far_mm, struct rx_image *out)
{
	enum rx_status st;

	if (depth->type != RX_PIX_U16 || depth->channels != 1 || !(far_mm > near_mm))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "sheet: depth must be 16-bit, 1 channel");
	st = rx_image_alloc(ctx, out, depth->width, depth->height, 3, RX_PIX_U8);
	if (st != RX_OK)
		return st;
	for (int y = 0; y < depth->height; y++)
		for (int x = 0; x < depth->width; x++) {
			uint16_t d = *rx_image_u16(depth, x, y);
			uint8_t *o = rx_image_u8(out, x, y);
			if (d)
				ramp(1 - (d - near_mm) / (far_mm - near_mm), o);
			else
				o[0] = o[1] = o[2] = 0;
		}
	return RX_OK;
}

enum rx_status rx_sheet_uv(struct rx_ctx *ctx, const struct rx_image *uv, int gw, int gh,
                           struct rx_image *out)
{
	enum rx_status st;

	if (uv->type != RX_PIX_F32 || uv->channels != 3 || gw < 1 || gh < 1)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "sheet: uv must be float, 3 channels");
	st = rx_image_alloc(ctx, out, uv->width, uv->height, 3, RX_PIX_U8);
	if (st != RX_OK)
		return st;
	for (int y = 0; y < uv->height; y++)
		for (int x = 0; x < uv->width; x++) {
			const float *p = rx_image_f32(uv, x, y);
			uint8_t *o = rx_image_u8(out, x, y);
			if (p[2] > 0.5f) {
				/* x in red, y in green, and a 40 px checker so shear shows. */
				int chk = ((int)floor(p[0] / 40) + (int)floor(p[1] / 40)) & 1;
				o[0] = (uint8_t)lround(255 * fmin(fmax(p[0] / gw, 0), 1));
				o[1] = (uint8_t)lround(255 * fmin(fmax(p[1] / gh, 0), 1));
				o[2] = chk ? 200 : 60;
			} else {
				o[0] = o[1] = o[2] = 235;
			}
		}
	return RX_OK;
}

/* ---- the paper's Figure 2: both contours and lines between partners ---- */

static void put(struct rx_image *img, int x, int y, const uint8_t rgb[3])
{
	if (x < 0 || y < 0 || x >= img->width || y >= img->height)
		return;
	memcpy(rx_image_u8(img, x, y), rgb, 3);
}

static void line(struct rx_image *img, const double a[2], const double b[2], const uint8_t rgb[3])
{
	int steps = (int)ceil(fmax(fabs(b[0] - a[0]), fabs(b[1] - a[1]))) + 1;

	for (int i = 0; i <= steps; i++) {
		double u = (double)i / steps;
		put(img, (int)lround(a[0] + u * (b[0] - a[0])),
		    (int)lround(a[1] + u * (b[1] - a[1])), rgb);
	}
}

/* Points of a contour in picture pixels: its own bounding box to the frame. */
static void to_pic(const double (*p)[2], size_t n, const double (*box)[2], size_t nbox, int side,
                   double (*out)[2])
{
	double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};

	for (size_t i = 0; i < nbox; i++)
		for (int a = 0; a < 2; a++) {
			lo[a] = fmin(lo[a], box[i][a]);
			hi[a] = fmax(hi[a], box[i][a]);
		}
	for (size_t i = 0; i < n; i++)
		for (int a = 0; a < 2; a++)
			out[i][a] = side / 16.0 + (p[i][a] - lo[a]) / fmax(hi[a] - lo[a], 1e-12) *
			                                  (side - side / 8.0);
}

enum rx_status rx_sheet_correspondences(struct rx_ctx *ctx, const double (*scene)[2], size_t ns,
                                        const double (*garment)[2], size_t ng,
                                        const double (*sp)[2], const double (*gp)[2], size_t k,
                                        int side, struct rx_image *out)
{
	static const uint8_t red[3] = {220, 30, 30}, blue[3] = {30, 60, 220},
	                     grey[3] = {90, 160, 90};
	double(*a)[2] = rx_alloc_array(ns + ng + 2 * k, sizeof(*a)), (*b)[2], (*c)[2], (*d)[2];
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	if (!a)
		return rx_error(ctx, RX_ERR_NOMEM, "sheet: out of memory");
	b = a + ns;
	c = b + ng;
	d = c + k;
	if ((st = rx_image_alloc(ctx, out, side, side, 3, RX_PIX_U8)) != RX_OK)
		goto done;
	memset(out->data, 255, rx_image_bytes(out));
	/* Each contour fills the frame by its own bounding box, as in the paper. */
	to_pic(scene, ns, scene, ns, side, a);
	to_pic(garment, ng, garment, ng, side, b);
	to_pic(sp, k, scene, ns, side, c);
	to_pic(gp, k, garment, ng, side, d);
	for (size_t j = 0; j < k; j++)
		line(out, c[j], d[j], grey);
	for (size_t i = 0; i < ns; i++)
		line(out, a[i], a[(i + 1) % ns], red);
	for (size_t i = 0; i < ng; i++)
		line(out, b[i], b[(i + 1) % ng], blue);
done:
	free(a);
	return st;
}
