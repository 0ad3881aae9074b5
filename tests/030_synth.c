/* retex synth: determinism, bundles the readers accept, ground truth that is
 * consistent with the garment, a worn surface close to isometric to the
 * flat garment, and a physically sensible frame. */
#include <stdlib.h>
#include <string.h>

#include "core/fs.h"
#include "io/bundle.h"
#include "rxtest.h"
#include "synth/synth.h"

static int images_equal(const struct rx_image *a, const struct rx_image *b)
{
	if (!a->data || !b->data)
		return !a->data && !b->data;
	return a->width == b->width && a->height == b->height && a->channels == b->channels &&
	       a->type == b->type && memcmp(a->data, b->data, rx_image_bytes(a)) == 0;
}

static void check_same(const struct rx_synth_out *a, const struct rx_synth_out *b, const char *what)
{
	RXT_CHECK(images_equal(&a->scene.color, &b->scene.color), "%s: color", what);
	RXT_CHECK(images_equal(&a->scene.depth, &b->scene.depth), "%s: depth", what);
	RXT_CHECK(images_equal(&a->scene.ir, &b->scene.ir), "%s: ir", what);
	RXT_CHECK(images_equal(&a->scene.mask, &b->scene.mask), "%s: mask", what);
	RXT_CHECK(images_equal(&a->garment.image, &b->garment.image), "%s: garment", what);
	RXT_CHECK(images_equal(&a->garment.mask, &b->garment.mask), "%s: garment mask", what);
	RXT_CHECK(images_equal(&a->truth.uv, &b->truth.uv), "%s: uv", what);
	RXT_CHECK(a->truth.n_landmarks == b->truth.n_landmarks &&
	                  memcmp(a->truth.landmarks, b->truth.landmarks,
	                         a->truth.n_landmarks * sizeof(*a->truth.landmarks)) == 0,
	          "%s: truth landmarks", what);
	RXT_CHECK(memcmp(a->scene.joints, b->scene.joints, sizeof(a->scene.joints)) == 0,
	          "%s: joints", what);
}

/* Bilinear uv at scene point (x, y); 0 where it is not defined: one of the 4
 * pixels is off the garment, or they show cloth from different places (an
 * occluding edge, where interpolating garment coordinates means nothing). */
static int uv_at(const struct rx_image *uv, double x, double y, double max_spread, double out[2])
{
	int x0 = (int)floor(x), y0 = (int)floor(y);
	double fx = x - x0, fy = y - y0;

	if (x0 < 0 || y0 < 0 || x0 + 1 >= uv->width || y0 + 1 >= uv->height)
		return 0;
	for (int j = 0; j < 2; j++)
		for (int i = 0; i < 2; i++) {
			const float *p = rx_image_f32(uv, x0 + i, y0 + j),
			            *q = rx_image_f32(uv, x0, y0);
			if (p[2] != 1.0f || hypot(p[0] - q[0], p[1] - q[1]) > max_spread)
				return 0;
		}
	/* Bilinear interpolation is only as good as the mapping is close to
	 * affine around the block (second differences over the 4x4 pixels); on
	 * the flank of a fold seen edge-on it is not, and no interpolation of
	 * pixel samples can say what the sub-pixel value is. */
	if (x0 < 1 || y0 < 1 || x0 + 2 >= uv->width || y0 + 2 >= uv->height)
		return 0;
	for (int j = -1; j <= 2; j++)
		for (int i = -1; i <= 2; i++)
			if (rx_image_f32(uv, x0 + i, y0 + j)[2] != 1.0f)
				return 0;
	for (int k = 0; k < 2; k++)
		for (int c = 0; c < 2; c++) {
			const float *m = rx_image_f32(uv, x0 - (k == 0), y0 - (k == 1));
			const float *a = rx_image_f32(uv, x0, y0);
			const float *b = rx_image_f32(uv, x0 + (k == 0), y0 + (k == 1));
			const float *e = rx_image_f32(uv, x0 + 2 * (k == 0), y0 + 2 * (k == 1));
			if (fabs(m[c] + b[c] - 2 * a[c]) > 5.0 ||
			    fabs(a[c] + e[c] - 2 * b[c]) > 5.0)
				return 0;
		}
	for (int c = 0; c < 2; c++)
		out[c] = (1 - fx) * (1 - fy) * rx_image_f32(uv, x0, y0)[c] +
		         fx * (1 - fy) * rx_image_f32(uv, x0 + 1, y0)[c] +
		         (1 - fx) * fy * rx_image_f32(uv, x0, y0 + 1)[c] +
		         fx * fy * rx_image_f32(uv, x0 + 1, y0 + 1)[c];
	return 1;
}

/* ---- geodesics on the grid: Dijkstra with a 32-direction stencil, whose
 * metrication error is well under 1%, on the worn (3D) or flat (2D) grid ---- */

struct heap {
	int *node;
	double *key;
	int n;
};

static void heap_push(struct heap *h, int node, double key)
{
	int i = h->n++;
	while (i > 0) {
		int p = (i - 1) / 2;
		if (h->key[p] <= key)
			break;
		h->node[i] = h->node[p];
		h->key[i] = h->key[p];
		i = p;
	}
	h->node[i] = node;
	h->key[i] = key;
}

static int heap_pop(struct heap *h, double *key)
{
	int top = h->node[0], i = 0, last = --h->n;
	*key = h->key[0];
	for (;;) {
		int c = 2 * i + 1;
		if (c >= h->n)
			break;
		if (c + 1 < h->n && h->key[c + 1] < h->key[c])
			c++;
		if (h->key[last] <= h->key[c])
			break;
		h->node[i] = h->node[c];
		h->key[i] = h->key[c];
		i = c;
	}
	h->node[i] = h->node[last];
	h->key[i] = h->key[last];
	return top;
}

static int gcd(int a, int b)
{
	a = abs(a);
	b = abs(b);
	while (b) {
		int t = a % b;
		a = b;
		b = t;
	}
	return a;
}

/* Distances from src to every grid node; worn = 1 uses 3D chords. */
static void grid_dijkstra(const struct rx_synth_out *o, int src, int worn, double step_m,
                          double *dist)
{
	int w = o->grid_w, h = o->grid_h, n = w * h, nd = 0, off[64][2];
	struct heap hp;

	for (int dy = -3; dy <= 3; dy++)
		for (int dx = -3; dx <= 3; dx++)
			if ((dx || dy) && gcd(dx, dy) == 1) {
				off[nd][0] = dx;
				off[nd][1] = dy;
				nd++;
			}
	hp.node = malloc(sizeof(int) * (size_t)n * nd);
	hp.key = malloc(sizeof(double) * (size_t)n * nd);
	hp.n = 0;
	for (int i = 0; i < n; i++)
		dist[i] = INFINITY;
	dist[src] = 0;
	heap_push(&hp, src, 0);
	while (hp.n) {
		double d;
		int u = heap_pop(&hp, &d), ux = u % w, uy = u / w;
		if (d > dist[u])
			continue;
		for (int k = 0; k < nd; k++) {
			int vx = ux + off[k][0], vy = uy + off[k][1], v = vy * w + vx;
			double len;
			if (vx < 0 || vy < 0 || vx >= w || vy >= h || !o->grid_inside[v])
				continue;
			if (worn) {
				const float *a = &o->grid_xyz[3 * u], *b = &o->grid_xyz[3 * v];
				double ex = a[0] - b[0], ey = a[1] - b[1], ez = a[2] - b[2];
				len = sqrt(ex * ex + ey * ey + ez * ez);
			} else {
				len = step_m *
				      sqrt((double)(off[k][0] * off[k][0] + off[k][1] * off[k][1]));
			}
			if (d + len < dist[v]) {
				dist[v] = d + len;
				heap_push(&hp, v, dist[v]);
			}
		}
	}
	free(hp.node);
	free(hp.key);
}

static int grid_node(const struct rx_synth_out *o, double px, double py)
{
	int i = (int)lround((px - o->grid_origin_px[0]) / o->grid_step_px);
	int j = (int)lround((py - o->grid_origin_px[1]) / o->grid_step_px);
	if (i < 0 || j < 0 || i >= o->grid_w || j >= o->grid_h ||
	    !o->grid_inside[j * o->grid_w + i])
		return -1;
	return j * o->grid_w + i;
}

static void check_isometry(const struct rx_synth_out *o, const char *what)
{
	size_t n = (size_t)o->grid_w * o->grid_h, nl = o->garment.n_landmarks;
	double *d3 = malloc(n * sizeof(double)), *d2 = malloc(n * sizeof(double));
	double step_m = o->grid_step_px / o->garment_px_per_m, sum = 0, worst = 0;
	int pairs = 0;

	for (size_t a = 0; a < nl; a++) {
		int na = grid_node(o, o->garment.landmarks[a][0], o->garment.landmarks[a][1]);
		RXT_CHECK(na >= 0, "%s: landmark %zu on the garment grid", what, a);
		if (na < 0)
			continue;
		grid_dijkstra(o, na, 1, step_m, d3);
		grid_dijkstra(o, na, 0, step_m, d2);
		for (size_t b = a + 1; b < nl; b++) {
			int nb = grid_node(o, o->garment.landmarks[b][0],
			                   o->garment.landmarks[b][1]);
			double r;
			if (nb < 0 || !(d2[nb] > 0.05) || !isfinite(d3[nb]))
				continue;
			r = fabs(d3[nb] / d2[nb] - 1);
			if (getenv("RX_SHOW_PAIRS") && r > 0.05)
				fprintf(stderr, "  pair %zu-%zu: worn %.3f flat %.3f\n", a, b,
				        d3[nb], d2[nb]);
			sum += r;
			worst = fmax(worst, r);
			pairs++;
		}
	}
	fprintf(stderr,
	        "%s: worn/flat geodesic over %d landmark pairs: mean |ratio-1| %.2f%%, worst "
	        "%.2f%%\n",
	        what, pairs, 100 * sum / pairs, 100 * worst);
	RXT_CHECK(pairs >= 100, "%s: %d pairs", what, pairs);
	RXT_CHECK(sum / pairs <= 0.05, "%s: mean stretch %.3f", what, sum / pairs);
	free(d3);
	free(d2);
}

static void check_truth(const struct rx_synth_out *o, const char *what, int min_visible)
{
	int visible = 0, tested = 0;
	double worst = 0;

	for (size_t i = 0; i < o->truth.n_landmarks; i++) {
		double uv[2], e;
		if (!o->truth.landmarks[i][2])
			continue;
		visible++;
		/* A scene pixel spans about px_per_m * z / fx garment pixels (5 at
		 * 1.8 m); more than 4 times that between neighbours is an edge. */
		if (!uv_at(&o->truth.uv, o->truth.landmarks[i][0], o->truth.landmarks[i][1],
		           4 * o->garment_px_per_m * 2.2 / o->scene.intrinsics.fx, uv))
			continue;
		tested++;
		e = hypot(uv[0] - o->garment.landmarks[i][0], uv[1] - o->garment.landmarks[i][1]);
		worst = fmax(worst, e);
		RXT_CHECK(e <= 1.5, "%s: landmark %zu: uv %.2f,%.2f vs garment %.2f,%.2f (%.2f px)",
		          what, i, uv[0], uv[1], o->garment.landmarks[i][0],
		          o->garment.landmarks[i][1], e);
	}
	fprintf(stderr, "%s: %d landmarks visible, %d checked against uv, worst %.3f px\n", what,
	        visible, tested, worst);
	RXT_CHECK(visible >= min_visible, "%s: only %d landmarks visible", what, visible);
	/* Landmarks on fold flanks or tube sides seen obliquely are skipped above;
	 * most must remain. */
	RXT_CHECK(2 * tested >= visible, "%s: %d of %d visible landmarks checked", what, tested,
	          visible);
}

/* The frame looks like a Kinect v2 recording of a person at 1.4-2.2 m. */
static void check_physics(const struct rx_synth_out *o, const char *what)
{
	const struct rx_scene *s = &o->scene;
	size_t garment = 0, invalid = 0, ir = 0;
	double zsum = 0;

	for (int y = 0; y < s->height; y++)
		for (int x = 0; x < s->width; x++) {
			uint16_t d = *rx_image_u16(&s->depth, x, y);
			if (!*rx_image_u8(&s->mask, x, y))
				continue;
			garment++;
			ir += *rx_image_u16(&s->ir, x, y) > 200;
			if (!d)
				invalid++;
			else
				zsum += d * s->depth_unit_m;
		}
	RXT_CHECK(garment > 3000, "%s: garment covers %zu pixels", what, garment);
	RXT_CHECK(invalid < garment / 10, "%s: %zu of %zu garment depths missing", what, invalid,
	          garment);
	RXT_CHECK(zsum / (garment - invalid) > 1.35 && zsum / (garment - invalid) < 2.4,
	          "%s: garment at %.2f m", what, zsum / (garment - invalid));
	RXT_CHECK(ir > garment * 9 / 10, "%s: IR lit on %zu of %zu", what, ir, garment);
	RXT_CHECK(s->joints_present == (1u << RX_JOINT_COUNT) - 1, "%s: all joints", what);
}

int main(void)
{
	static const enum rx_garment_type types[] = {RX_GARMENT_TSHIRT, RX_GARMENT_LONGSLEEVE,
	                                             RX_GARMENT_PANTS};
	struct rx_ctx *ctx = NULL;
	char dir[] = "/tmp/rx030.XXXXXX";
	/* RX030_SEED runs the same checks on other seeds (a sweep outside CI). */
	uint64_t seed0 = getenv("RX030_SEED") ? strtoull(getenv("RX030_SEED"), NULL, 10) : 11;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_REQUIRE(mkdtemp(dir) != NULL, "tmpdir");
	for (size_t t = 0; t < sizeof(types) / sizeof(types[0]); t++) {
		struct rx_synth_params p;
		struct rx_synth_out a, b;
		struct rx_scene rs;
		struct rx_garment rg;
		struct rx_truth rt;
		char sub[2048], path[4096];
		const char *what = rx_garment_type_name(types[t]);

		rx_synth_defaults(&p, types[t], seed0 + t);
		RXT_OK(ctx, rx_synth_generate(ctx, &p, &a));
		RXT_OK(ctx, rx_synth_generate(ctx, &p, &b));
		check_same(&a, &b, what);
		rx_synth_free(&b);

		/* A different seed gives a different scene. */
		p.seed += 100;
		RXT_OK(ctx, rx_synth_generate(ctx, &p, &b));
		RXT_CHECK(!images_equal(&a.scene.depth, &b.scene.depth), "%s: seed matters", what);
		rx_synth_free(&b);

		check_truth(&a, what, 12);
		check_isometry(&a, what);
		check_physics(&a, what);

		/* Written bundles read back identical. */
		snprintf(sub, sizeof(sub), "%s/%s", dir, what);
		RXT_OK(ctx, rx_synth_write(ctx, sub, &a));
		snprintf(path, sizeof(path), "%s/scene", sub);
		RXT_OK(ctx, rx_scene_read(ctx, path, &rs));
		snprintf(path, sizeof(path), "%s/garment", sub);
		RXT_OK(ctx, rx_garment_read(ctx, path, &rg));
		snprintf(path, sizeof(path), "%s/truth", sub);
		RXT_OK(ctx, rx_truth_read(ctx, path, rs.width, rs.height, &rt));
		RXT_CHECK(images_equal(&rs.color, &a.scene.color) &&
		                  images_equal(&rs.depth, &a.scene.depth) &&
		                  images_equal(&rs.ir, &a.scene.ir) &&
		                  images_equal(&rs.mask, &a.scene.mask),
		          "%s: scene read back", what);
		RXT_CHECK(images_equal(&rg.image, &a.garment.image) && rg.n_landmarks == 16,
		          "%s: garment read back", what);
		RXT_CHECK(images_equal(&rt.uv, &a.truth.uv) && rt.n_landmarks == 16,
		          "%s: truth read back", what);
		RXT_CHECK(rs.garment_type == types[t] && rg.type == types[t], "%s: types", what);
		rx_scene_free(&rs);
		rx_garment_free(&rg);
		rx_truth_free(&rt);
		rx_synth_free(&a);
	}
	for (int l = RX_SYNTH_LAYOUT_ALONG; l <= RX_SYNTH_LAYOUT_SPREAD; l++) {
		/* The shop layouts, worn in the varied pose: deterministic, the
		 * truth consistent, the frame sensible. */
		struct rx_synth_params p;
		struct rx_synth_out a, b;
		char what[64];
		rx_synth_defaults(&p, RX_GARMENT_LONGSLEEVE, seed0 + (uint64_t)l);
		p.layout = (enum rx_synth_layout)l;
		/* The turned pose on one layout: the person turned about the
		 * vertical, drawn turned, the truth turned with it. */
		p.pose = l == RX_SYNTH_LAYOUT_BESIDE ? RX_SYNTH_POSE_TURNED : RX_SYNTH_POSE_VARIED;
		snprintf(what, sizeof(what), "longsleeve %s %s", rx_synth_layout_name(p.layout),
		         rx_synth_pose_name(p.pose));
		RXT_OK(ctx, rx_synth_generate(ctx, &p, &a));
		RXT_OK(ctx, rx_synth_generate(ctx, &p, &b));
		check_same(&a, &b, what);
		rx_synth_free(&b);
		/* Arms up to 60 deg and bent elbows hide more of the sleeves and the
		 * shoulders (11 of 16 on beside, seed 13). */
		check_truth(&a, what, 10);
		check_physics(&a, what);
		if (l == RX_SYNTH_LAYOUT_ALONG) {
			/* Sleeves touching the torso: the middle rows of the flat mask
			 * are one run each (no notch at the armpit, as in shop photos). */
			const struct rx_image *m = &a.garment.mask;
			int y0 = m->height, y1 = -1, split = 0;
			for (int y = 0; y < m->height; y++)
				for (int x = 0; x < m->width; x++)
					if (*rx_image_u8(m, x, y)) {
						y0 = y < y0 ? y : y0;
						y1 = y;
					}
			for (int y = y0 + (y1 - y0) / 5; y < y1 - (y1 - y0) / 5; y++) {
				int runs = 0;
				for (int x = 0; x < m->width; x++)
					runs += *rx_image_u8(m, x, y) &&
					        (x == 0 || !*rx_image_u8(m, x - 1, y));
				split += runs != 1;
			}
			RXT_CHECK(split == 0, "%s: %d middle rows of the flat mask split", what,
			          split);
		}
		rx_synth_free(&a);
	}
	{
		/* A photo as the garment (retex synth --photo), here a procedural
		 * one with its own mask so the test needs no files: the bundle is
		 * the photo, the truth consistent with it, the bytes repeatable. */
		struct rx_synth_params p;
		struct rx_synth_out src, a, b;
		rx_synth_defaults(&p, RX_GARMENT_LONGSLEEVE, 5);
		RXT_OK(ctx, rx_synth_generate(ctx, &p, &src));
		rx_synth_defaults(&p, RX_GARMENT_LONGSLEEVE, 6);
		p.layout = RX_SYNTH_LAYOUT_ALONG;
		p.photo = &src.garment;
		RXT_OK(ctx, rx_synth_generate(ctx, &p, &a));
		RXT_OK(ctx, rx_synth_generate(ctx, &p, &b));
		check_same(&a, &b, "photo garment");
		RXT_CHECK(images_equal(&a.garment.image, &src.garment.image),
		          "photo garment: the bundle's image is the photo");
		check_truth(&a, "photo garment", 10);
		check_physics(&a, "photo garment");
		rx_synth_free(&b);
		rx_synth_free(&a);
		rx_synth_free(&src);
	}
	{
		/* Knobs out of range are refused with a message. */
		struct rx_synth_params p;
		struct rx_synth_out o;
		rx_synth_defaults(&p, RX_GARMENT_NONE, 1);
		RXT_CHECK(rx_synth_generate(ctx, &p, &o) == RX_ERR_INVALID_ARG, "type none");
		rx_synth_defaults(&p, RX_GARMENT_TSHIRT, 1);
		p.distance_m = 9;
		RXT_CHECK(rx_synth_generate(ctx, &p, &o) == RX_ERR_INVALID_ARG, "distance 9");
		RXT_CHECK(strstr(rx_ctx_errmsg(ctx), "distance") != NULL, "message names it");
		/* An ideal sensor: no holes in the garment's depth. */
		rx_synth_defaults(&p, RX_GARMENT_TSHIRT, 3);
		p.noise_scale = 0;
		p.fold_scale = 0;
		RXT_OK(ctx, rx_synth_generate(ctx, &p, &o));
		check_truth(&o, "tshirt ideal", 12);
		check_isometry(&o, "tshirt ideal");
		rx_synth_free(&o);
	}
	rx_fs_remove_tree(ctx, dir);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
