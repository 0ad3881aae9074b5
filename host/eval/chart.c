/* The per-landmark chart (the paper's Figure 9 c/d), drawn with OpenCV. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/cvwrap.h"
#include "core/fs.h"
#include "eval/table.h"
#include "io/imageio.h"

#define PLOT_L 64 /* plot area inside a panel, pixels */
#define PLOT_R (RX_EVAL_CHART_WIDTH - 20)
#define PLOT_T 70
#define PLOT_B (RX_EVAL_CHART_PANEL_H - 52)

static const uint8_t black[3] = {0, 0, 0}, grid[3] = {220, 220, 220}, white[3] = {255, 255, 255};

/* The paper's colours are not given; these tell the methods apart. */
static const uint8_t *method_colour(const char *m)
{
	static const uint8_t geo[3] = {31, 119, 180}, euc[3] = {255, 127, 14},
	                     cpd[3] = {44, 160, 44}, nricp[3] = {214, 39, 40},
	                     region[3] = {148, 103, 189}, iso[3] = {23, 190, 207},
	                     other[3] = {127, 127, 127};
	return !strcmp(m, "geodesic")    ? geo
	       : !strcmp(m, "euclidean") ? euc
	       : !strcmp(m, "cpd")       ? cpd
	       : !strcmp(m, "nricp")     ? nricp
	       : !strcmp(m, "region")    ? region
	       : !strcmp(m, "isometric") ? iso
	                                 : other;
}

static int drawn(const struct rx_eval_row *r)
{
	return !r->unavailable[0] && r->lm_n > 0;
}

static enum rx_status rect(struct rx_ctx *ctx, struct rx_image *img, double x0, double y0,
                           double x1, double y1, const uint8_t *c)
{
	const double p[4][2] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
	return rx_cv_fill_poly(ctx, img, p, 4, c);
}

static enum rx_status text(struct rx_ctx *ctx, struct rx_image *img, const char *s, double x,
                           double y, double scale, int align_right)
{
	int w, h;
	double at[2];
	rx_cv_text_size(s, scale, 1, &w, &h);
	at[0] = align_right ? x - w : x;
	at[1] = y;
	return rx_cv_text(ctx, img, s, at, scale, 1, black);
}

/* A round axis step giving about five ticks up to top. */
static double nice_step(double top)
{
	double raw = top / 5, p = pow(10, floor(log10(raw))), m = raw / p;
	return (m <= 1 ? 1 : m <= 2 ? 2 : m <= 5 ? 5 : 10) * p;
}

static enum rx_status panel(struct rx_ctx *ctx, struct rx_image *img, int y_off,
                            const struct rx_eval_row *rows, size_t n, const char *type)
{
	size_t nl = 0, nm = 0, scenes = 0;
	double top = 0, step, gw, bw;
	char s[128];
	enum rx_status st = RX_OK;

	for (size_t i = 0; i < n; i++) {
		if (strcmp(rows[i].garment_type, type) || !drawn(&rows[i]))
			continue;
		nm++;
		nl = rows[i].n_landmarks > nl ? rows[i].n_landmarks : nl;
		scenes = rows[i].scenes > scenes ? rows[i].scenes : scenes;
		for (size_t k = 0; k < rows[i].n_landmarks; k++) {
			double v = rx_eval_row_landmark(&rows[i], k);
			top = isfinite(v) && v > top ? v : top;
		}
	}
	snprintf(s, sizeof(s), "%s: mean error per landmark (scene px), %zu scene%s", type, scenes,
	         scenes == 1 ? "" : "s");
	if ((st = text(ctx, img, s, PLOT_L, y_off + 28, 0.6, 0)) != RX_OK)
		return st;
	if (!nm || !nl)
		return text(ctx, img, "no measurements", PLOT_L, y_off + PLOT_B - 20, 0.6, 0);
	step = nice_step(top > 0 ? top : 1);
	top = step * ceil((top > 0 ? top : 1) / step);
	for (double v = 0; v <= top + 1e-9 && st == RX_OK; v += step) {
		double y = y_off + PLOT_B - (PLOT_B - PLOT_T) * v / top;
		const double a[2] = {PLOT_L, y}, b[2] = {PLOT_R, y};
		snprintf(s, sizeof(s), "%g", v);
		if ((st = rx_cv_line(ctx, img, a, b, 1, v > 0 ? grid : black)) == RX_OK)
			st = text(ctx, img, s, PLOT_L - 6, y + 5, 0.45, 1);
	}
	gw = (double)(PLOT_R - PLOT_L) / (double)nl;
	bw = 0.8 * gw / (double)nm;
	for (size_t k = 0; k < nl && st == RX_OK; k++) {
		size_t m = 0;
		snprintf(s, sizeof(s), "%zu", k + 1);
		st = text(ctx, img, s, PLOT_L + gw * ((double)k + 0.5) - 5, y_off + PLOT_B + 20,
		          0.45, 0);
		for (size_t i = 0; i < n && st == RX_OK; i++) {
			double v, x0;
			if (strcmp(rows[i].garment_type, type) || !drawn(&rows[i]))
				continue;
			v = rx_eval_row_landmark(&rows[i], k);
			x0 = PLOT_L + gw * ((double)k + 0.1) + bw * (double)m++;
			if (!isfinite(v)) /* measured in no scene */
				st = text(ctx, img, "-", x0 + bw / 2 - 4, y_off + PLOT_B - 4, 0.45,
				          0);
			else if (v > 0)
				st = rect(ctx, img, x0,
				          y_off + PLOT_B - (PLOT_B - PLOT_T) * v / top, x0 + bw - 1,
				          y_off + PLOT_B, method_colour(rows[i].method));
		}
	}
	if (st == RX_OK)
		st = text(ctx, img, "landmark", (PLOT_L + PLOT_R) / 2.0 - 30, y_off + PLOT_B + 42,
		          0.5, 0);
	/* legend, right, under the title, right to left */
	for (size_t i = n, x = PLOT_R; i-- > 0 && st == RX_OK;) {
		int w, h;
		if (strcmp(rows[i].garment_type, type) || !drawn(&rows[i]))
			continue;
		rx_cv_text_size(rows[i].method, 0.5, 1, &w, &h);
		x -= (size_t)w;
		if ((st = text(ctx, img, rows[i].method, (double)x, y_off + 52, 0.5, 0)) == RX_OK)
			st = rect(ctx, img, (double)x - 18, y_off + 40, (double)x - 6, y_off + 52,
			          method_colour(rows[i].method));
		x -= 36;
	}
	return st;
}

enum rx_status rx_eval_chart(struct rx_ctx *ctx, const struct rx_eval_row *rows, size_t n,
                             struct rx_image *out)
{
	const char *types[64];
	size_t nt = 0;
	enum rx_status st;

	memset(out, 0, sizeof(*out));
	for (size_t i = 0; i < n; i++) {
		size_t k = 0;
		while (k < nt && strcmp(types[k], rows[i].garment_type))
			k++;
		if (k == nt && nt < sizeof(types) / sizeof(types[0]))
			types[nt++] = rows[i].garment_type;
	}
	if (!nt)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "eval chart: no rows");
	if ((st = rx_image_alloc(ctx, out, RX_EVAL_CHART_WIDTH, RX_EVAL_CHART_PANEL_H * (int)nt, 3,
	                         RX_PIX_U8)) != RX_OK)
		return st;
	memset(out->data, white[0], rx_image_bytes(out));
	for (size_t t = 0; t < nt && st == RX_OK; t++)
		st = panel(ctx, out, RX_EVAL_CHART_PANEL_H * (int)t, rows, n, types[t]);
	if (st != RX_OK)
		rx_image_free(out);
	return st;
}

enum rx_status rx_eval_chart_write(struct rx_ctx *ctx, const char *path,
                                   const struct rx_eval_row *rows, size_t n)
{
	struct rx_image img = {0};
	char dir[4096], *slash;
	enum rx_status st;

	if (strlen(path) >= sizeof(dir))
		return rx_error(ctx, RX_ERR_LIMIT, "eval chart: path too long: %s", path);
	snprintf(dir, sizeof(dir), "%s", path);
	slash = strrchr(dir, '/');
	if (slash && slash != dir) {
		*slash = 0;
		if ((st = rx_fs_mkdir_p(ctx, dir)) != RX_OK)
			return st;
	}
	if ((st = rx_eval_chart(ctx, rows, n, &img)) == RX_OK)
		st = rx_png_write(ctx, path, &img); /* atomic: rx_fs_write */
	rx_image_free(&img);
	return st;
}
