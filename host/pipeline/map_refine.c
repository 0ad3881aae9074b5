/* A dense refinement of a mapping that uses the cloth's near-isometry
 * (issue 15): cloth bends but hardly stretches, so the worn depth mesh,
 * flattened as rigidly as possible, is the flat garment's shape; what is
 * left to find is where it lies on the photo. A mapping fitted to the
 * silhouette gets that wrong in a known way: where the cloth wraps round
 * the body (the sides, over the shoulders) the silhouette is not the
 * garment's edge, the rest is hidden behind, and the print comes out
 * squeezed (measured: the spline's mapping 1.2-1.4x too large locally).
 * So the flattening is placed by what is known: the garment's own edges
 * (hem, cuffs, neckline; map_rim.c) lie on the flat outline, everything
 * lies inside the flat mask, and the initial mapping only weakly.
 * Local/global as-rigid-as-possible (Liu et al. 2008): each triangle's best
 * rotation of its own 3D shape onto its current image, then one sparse
 * linear solve for all coordinates and the global scale (photo pixels per
 * metre) together. A triangle may come out up to REFINE_MAX_GROWTH larger
 * than its 3D shape, never smaller: cloth can hide between two seen points
 * (a crease at the underarm), not shrink. Where the flat photo's sleeve
 * joins the torso (map_hinge.c) triangles may also shear, so that the worn
 * sleeve turns there to the photo's angle. The flat shapes, the weights
 * and the matrices depend on the scene only (map_iso.c). Most rounds
 * run on a coarse level of the mesh, every second pixel each way
 * (map_coarse.c), whose displacement is carried back to the fine mesh for
 * a few rounds more, their solves preconditioned by the coarse level's
 * factor (map_lap.c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/par.h"
#include "core/select.h"
#include "pipeline/map_impl.h"

/* Measured on retex eval (classic, along, beside layouts, t-shirts and long
 * sleeves, seeds 1-10; docs/eval.md): */
#define REFINE_ITERATIONS       15   /* local/global rounds with a hinge, over-relaxed (below) */
#define REFINE_PLAIN_ITERATIONS 10   /* without: 20 gain < 0.2 px */
#define REFINE_MAX_GROWTH       1.3  /* a triangle may map up to this much larger (hidden cloth) */
#define REFINE_HINGE_BAND       0.05 /* of the photo's long side either side of an armhole */
#define REFINE_CHUNKS           8    /* pieces of a round's loops, dealt round the threads */
/* With a coarse level (map_coarse.c; meshes of REFINE_COARSE_MIN vertices
 * or more) the rounds above run there, those with a hinge for longer
 * (each a sixth of a fine one: 15 measured 0.2-0.5 px worse on t-shirts),
 * then a few on the fine mesh for the detail (3 plain: 0.1-0.3 px worse). */
#define REFINE_COARSE_ITERATIONS 25
#define REFINE_FINE_ITERATIONS   4
/* Each round's step taken REFINE_OMEGA times over: the free hinge band
 * follows its neighbours slowly (its target is its own last shape), and 30
 * plain rounds cost twice the frame's budget for what 15 over-relaxed ones
 * give. A round that raises the energy is undone and the factor halved. */
#define REFINE_OMEGA 2.0

/* Nearest outline pixel of every photo pixel (an index y*w + x). */
static enum rx_status outline_nearest(struct rx_ctx *ctx, const struct rx_map_garment *mg,
                                      int32_t **out)
{
	struct rx_image im;
	int32_t *nr = NULL;
	enum rx_status st;
	int w = mg->mask.width, h = mg->mask.height;

	*out = NULL;
	if ((st = rx_image_alloc(ctx, &im, w, h, 1, RX_PIX_U8)) != RX_OK)
		return st;
	memset(im.data, 0, (size_t)w * h);
	for (size_t i = 0; i < mg->full.n; i++) {
		int x = (int)lround(mg->full.pts[i][0]), y = (int)lround(mg->full.pts[i][1]);
		if (x >= 0 && y >= 0 && x < w && y < h)
			((uint8_t *)im.data)[(size_t)y * w + x] = 1;
	}
	if (!(nr = rx_alloc_array((size_t)w * h, sizeof(*nr))))
		st = rx_error(ctx, RX_ERR_NOMEM, "map refine: out of memory");
	else if ((st = rx_image_nearest_set(ctx, &im, nr)) != RX_OK) {
		free(nr);
		nr = NULL;
	}
	rx_image_free(&im);
	*out = nr;
	return st;
}

enum rx_status rx_map_garment_outline(struct rx_ctx *ctx, struct rx_map_garment *mg)
{
	int32_t *nr;
	enum rx_status st;

	if (mg->outline)
		return RX_OK;
	if ((st = outline_nearest(ctx, mg, &nr)) == RX_OK)
		mg->outline = nr;
	return st;
}

/* A triangle's flat sides (corner e to the next) and their sums P. */
struct tside {
	double d[3][2];
	double pxx, pxy, pyy;
};

struct refine {
	struct rx_ctx *ctx;  /* its threads */
	const uint32_t *tri; /* the level's triangles */
	const uint8_t *rim;  /* and its vertices' rim (ms->rim's meaning) */
	size_t nv, nt;
	struct tside *sd;          /* each triangle's flat sides, metres (mirrored) */
	double (*rot)[4];          /* its rotation (2x2, row major), scaled */
	double (*rs)[6];           /* its sides turned by it: the global step's, once a round */
	unsigned char *free_t;     /* triangles free to shear (a hinge band), or NULL */
	const unsigned char *keep; /* the scene's: triangles with an extent */
	struct rx_map_lap *lap;    /* the scene's */
	/* the fine level's solves on the coarse one (NULL: lap is factored);
	 * the solutions in buf then start the next round's */
	const struct rx_map_iso_level *coarse;
	const struct rx_map_coarse *co;
	const double *x0; /* the first solve's start (4 columns of nv), NULL: 0 */
	const double *w;  /* the scene's data weight per vertex */
	double *buf;      /* 8 x nv: right-hand sides (data, rotated sides), solutions */
};

/* Side e of triangle t (from corner e to the next) of flat shapes p. */
static inline void flat_side(const double (*p)[3][2], size_t t, int e, double d[2])
{
	int j = (e + 1) % 3;

	d[0] = p[t][e][0] - p[t][j][0];
	d[1] = p[t][e][1] - p[t][j][1];
}

/* The first scale: the median of mapped to 3D side length; and the
 * mapping's handedness against the flat shapes' (all one, the normal's):
 * the shapes mirrored into r->p when the mapping is. */
static double setup(struct refine *r, const double (*p)[3][2], const double *uv, double *ratio)
{
	size_t nr = 0;
	double sdet = 0;

	for (size_t t = 0; t < r->nt; t++) {
		const uint32_t *v = r->tri + 3 * t;
		double pu1, pv1, pu2, pv2;
		if (!r->keep[t])
			continue;
		for (int e = 0; e < 3; e++) {
			int i = e, j = (e + 1) % 3;
			double d[2], du = uv[2 * v[i]] - uv[2 * v[j]],
			             dv = uv[2 * v[i] + 1] - uv[2 * v[j] + 1];
			flat_side(p, t, e, d);
			ratio[nr++] = sqrt((du * du + dv * dv) / (d[0] * d[0] + d[1] * d[1]));
		}
		pu1 = uv[2 * v[1]] - uv[2 * v[0]];
		pv1 = uv[2 * v[1] + 1] - uv[2 * v[0] + 1];
		pu2 = uv[2 * v[2]] - uv[2 * v[0]];
		pv2 = uv[2 * v[2] + 1] - uv[2 * v[0] + 1];
		sdet += pu1 * pv2 - pv1 * pu2;
	}
	if (!nr)
		return 0;
	for (size_t t = 0; t < r->nt; t++) {
		struct tside *q = &r->sd[t];
		q->pxx = q->pxy = q->pyy = 0;
		for (int e = 0; e < 3; e++) {
			flat_side(p, t, e, q->d[e]);
			if (sdet < 0)
				q->d[e][1] = -q->d[e][1];
			q->pxx += q->d[e][0] * q->d[e][0];
			q->pxy += q->d[e][0] * q->d[e][1];
			q->pyy += q->d[e][1] * q->d[e][1];
		}
	}
	return rx_select_kth_f64(ratio, nr, nr / 2);
}

/* Local step on triangles t0..t1: each kept triangle's rotation closest
 * to its mapped shape (the best affine map in a hinge band), and its sides
 * turned by it (the global step's). Returns the sides' energy at uv for
 * those targets, from the same sums: sum |d uv|^2 - 2 s tr(Q^T M) +
 * s^2 tr(Q P Q^T), M = sum d uv d^T, P = sum d d^T. */
static double local_step(struct refine *r, const double *uv, double s, double smax, size_t t0,
                         size_t t1)
{
	double energy = 0;

	for (size_t t = t0; t < t1; t++) {
		const uint32_t *v = r->tri + 3 * t;
		const struct tside *sd = &r->sd[t];
		double m00 = 0, m01 = 0, m10 = 0, m11 = 0, c, sn, h, sg, uu = 0;
		double pxx = sd->pxx, pxy = sd->pxy, pyy = sd->pyy, *q = r->rot[t], det;
		if (!r->keep[t])
			continue;
		for (int e = 0; e < 3; e++) {
			int i = e, j = (e + 1) % 3;
			const double *d = sd->d[e];
			double du = uv[2 * v[i]] - uv[2 * v[j]],
			       dv = uv[2 * v[i] + 1] - uv[2 * v[j] + 1];
			m00 += du * d[0];
			m01 += du * d[1];
			m10 += dv * d[0];
			m11 += dv * d[1];
			uu += du * du + dv * dv;
		}
		det = pxx * pyy - pxy * pxy;
		if (r->free_t && r->free_t[t] && s > 0 && det > 0) {
			double i00 = pyy / det, i01 = -pxy / det, i11 = pxx / det;
			q[0] = (m00 * i00 + m01 * i01) / s;
			q[1] = (m00 * i01 + m01 * i11) / s;
			q[2] = (m10 * i00 + m11 * i01) / s;
			q[3] = (m10 * i01 + m11 * i11) / s;
		} else {
			c = m00 + m11;
			sn = m10 - m01;
			h = sqrt(c * c + sn * sn);
			/* cloth may hide between two seen points (a crease), never
			 * shrink: a triangle may come out larger than its 3D shape,
			 * up to smax */
			sg = pxx + pyy > 0 && s > 0 ? h / (s * (pxx + pyy)) : 1;
			sg = sg < 1 ? 1 : sg > smax ? smax : sg;
			q[0] = h > 0 ? sg * c / h : 1;
			q[1] = h > 0 ? -sg * sn / h : 0;
			q[2] = h > 0 ? sg * sn / h : 0;
			q[3] = q[0];
		}
		for (int e = 0; e < 3; e++) {
			const double *d = sd->d[e];
			r->rs[t][2 * e] = q[0] * d[0] + q[1] * d[1];
			r->rs[t][2 * e + 1] = q[2] * d[0] + q[3] * d[1];
		}
		energy += uu - 2 * s * (q[0] * m00 + q[1] * m01 + q[2] * m10 + q[3] * m11) +
		          s * s *
		                  (q[0] * q[0] * pxx + 2 * q[0] * q[1] * pxy + q[1] * q[1] * pyy +
		                   q[2] * q[2] * pxx + 2 * q[2] * q[3] * pxy + q[3] * q[3] * pyy);
	}
	return energy;
}

/* The data terms, with weights fixed so that the matrix is factored once:
 * every vertex weakly to the initial mapping; a cloth edge's vertex onto the
 * flat outline's nearest point; another boundary vertex (a wrap, an
 * occlusion) onto the flat mask's nearest pixel when it is outside, else
 * where it is (no force: the constraint is one-sided). */
/* Fills tw = w0 u0 + wk t (t each vertex's target) and returns the data
 * terms' energy at uv. */
static double data_terms(struct refine *r, const struct rx_map_garment *mg, const int32_t *onr,
                         const double *u0, const double *uv, const double w[3], double *tw,
                         size_t i0, size_t i1)
{
	int gw = mg->mask.width, gh = mg->mask.height;
	double c = 0;

	for (size_t i = i0; i < i1; i++) {
		long x = lround(uv[2 * i]), y = lround(uv[2 * i + 1]);
		double t0 = uv[2 * i], t1 = uv[2 * i + 1], wk = r->w[i] - w[0];
		int32_t here, k;
		x = x < 0 ? 0 : x >= gw ? gw - 1 : x;
		y = y < 0 ? 0 : y >= gh ? gh - 1 : y;
		here = (int32_t)(y * gw + x);
		k = r->rim[i] == 1                                       ? onr[here]
		    : mg->inside[(uint32_t)here >> 6] >> (here & 63) & 1 ? here
		                                                         : mg->nearest[here];
		if (r->rim[i] == 1 || k != here || x != lround(uv[2 * i]) ||
		    y != lround(uv[2 * i + 1])) {
			t0 = k % gw;
			t1 = k / gw;
		}
		tw[2 * i] = w[0] * u0[2 * i] + wk * t0;
		tw[2 * i + 1] = w[0] * u0[2 * i + 1] + wk * t1;
		/* w0 |u - u0|^2 + wk |u - t|^2 */
		c += r->w[i] * (uv[2 * i] * uv[2 * i] + uv[2 * i + 1] * uv[2 * i + 1]) -
		     2 * (uv[2 * i] * tw[2 * i] + uv[2 * i + 1] * tw[2 * i + 1]) +
		     w[0] * (u0[2 * i] * u0[2 * i] + u0[2 * i + 1] * u0[2 * i + 1]) +
		     wk * (t0 * t0 + t1 * t1);
	}
	return c;
}

/* Global step: u = A^-1 (data + s b1) with b1 the rotated sides at unit
 * scale, and the scale s that minimises the whole energy along that line
 * (a joint solve for the coordinates and the scale: alternating them creeps,
 * the scale being the slowest mode of all). */
static enum rx_status global_step(struct rx_ctx *ctx, struct refine *r, const double *tw,
                                  double *uv, double *s_io)
{
	size_t nv = r->nv;
	double *ba = r->buf, *bb = r->buf + 2 * nv, *xa = r->buf + 4 * nv, *xb = r->buf + 6 * nv;
	double num = 0, den = 0, s;
	enum rx_status st;

	memset(bb, 0, 2 * nv * sizeof(double));
	for (size_t t = 0; t < r->nt; t++) {
		const uint32_t *v = r->tri + 3 * t;
		if (!r->keep[t])
			continue;
		for (int e = 0; e < 3; e++) {
			int i = e, j = (e + 1) % 3;
			double ru = r->rs[t][2 * e], rv = r->rs[t][2 * e + 1];
			bb[v[i]] += ru;
			bb[nv + v[i]] += rv;
			bb[v[j]] -= ru;
			bb[nv + v[j]] -= rv;
		}
	}
	for (size_t i = 0; i < nv; i++) {
		ba[i] = tw[2 * i];
		ba[nv + i] = tw[2 * i + 1];
	}
	/* four right-hand sides, one factor: xa, xb (u then v columns each) */
	if ((st = r->coarse ? rx_map_lap_solve_2grid(ctx, r->lap, r->coarse->lap,
	                                             (const uint32_t(*)[3])r->co->pv,
	                                             (const float(*)[3])r->co->pw, ba, 4, xa)
	                    : rx_map_lap_solve(ctx, r->lap, ba, 4, xa)) != RX_OK)
		return st;
	/* E(s) = sum_sides |D xa + s (D xb - R p)|^2 + sum_i w_i |xa - t + s xb|^2,
	 * with w_i t = tw: a parabola in s. */
	for (size_t t = 0; t < r->nt; t++) {
		const uint32_t *v = r->tri + 3 * t;
		if (!r->keep[t])
			continue;
		for (int e = 0; e < 3; e++) {
			int i = e, j = (e + 1) % 3;
			double ru = r->rs[t][2 * e], rv = r->rs[t][2 * e + 1], au, av, bu, bv;
			au = xa[v[i]] - xa[v[j]];
			av = xa[nv + v[i]] - xa[nv + v[j]];
			bu = xb[v[i]] - xb[v[j]] - ru;
			bv = xb[nv + v[i]] - xb[nv + v[j]] - rv;
			num += au * bu + av * bv;
			den += bu * bu + bv * bv;
		}
	}
	for (size_t i = 0; i < nv; i++) {
		double wi = r->w[i];
		if (!(wi > 0))
			continue;
		num += xb[i] * (wi * xa[i] - tw[2 * i]) +
		       xb[nv + i] * (wi * xa[nv + i] - tw[2 * i + 1]);
		den += wi * (xb[i] * xb[i] + xb[nv + i] * xb[nv + i]);
	}
	s = den > 0 ? -num / den : *s_io;
	if (!(s > 0))
		s = *s_io;
	for (size_t i = 0; i < nv; i++) {
		uv[2 * i] = xa[i] + s * xb[i];
		uv[2 * i + 1] = xa[nv + i] + s * xb[nv + i];
	}
	*s_io = s;
	return RX_OK;
}

/* The triangles the initial mapping puts within the hinge band of a flat
 * top's armholes: free to shear there (map_hinge.c says why). */
static enum rx_status hinge_band(struct rx_ctx *ctx, struct refine *r,
                                 const struct rx_map_iso_level *l, const double seg[2][4], int n,
                                 double band, const double *uv)
{
	unsigned char *ft;

	free(r->free_t);
	r->free_t = NULL;
	if (!n)
		return RX_OK;
	if (!(ft = rx_alloc_array(l->nt, 1)))
		return rx_error(ctx, RX_ERR_NOMEM, "map refine: out of memory");
	for (size_t t = 0; t < l->nt; t++) {
		const uint32_t *v = l->tri + 3 * t;
		double cx = (uv[2 * v[0]] + uv[2 * v[1]] + uv[2 * v[2]]) / 3;
		double cy = (uv[2 * v[0] + 1] + uv[2 * v[1] + 1] + uv[2 * v[2] + 1]) / 3;
		for (int k = 0; k < n; k++) {
			double ex = seg[k][2] - seg[k][0], ey = seg[k][3] - seg[k][1];
			double l2 = ex * ex + ey * ey, tt;
			tt = l2 > 0 ? ((cx - seg[k][0]) * ex + (cy - seg[k][1]) * ey) / l2 : 0;
			tt = tt < 0 ? 0 : tt > 1 ? 1 : tt;
			if (hypot(cx - seg[k][0] - tt * ex, cy - seg[k][1] - tt * ey) < band)
				ft[t] = 1;
		}
	}
	r->free_t = ft;
	return RX_OK;
}

/* A round's local step and data terms, split into REFINE_CHUNKS pieces
 * of triangles and vertices, dealt round the threads; the energy summed
 * piece by piece in order, so that it does not depend on the threads. */
struct round_job {
	struct refine *r;
	const struct rx_map_garment *mg;
	const int32_t *onr;
	const double *u0, *uv, *w;
	double *tw, s, *e; /* e: REFINE_CHUNKS energies */
	size_t k, nth;
};

static void round_run(void *arg)
{
	struct round_job *j = arg;
	struct refine *r = j->r;

	for (size_t c = j->k; c < REFINE_CHUNKS; c += j->nth)
		j->e[c] = local_step(r, j->uv, j->s, REFINE_MAX_GROWTH, r->nt * c / REFINE_CHUNKS,
		                     r->nt * (c + 1) / REFINE_CHUNKS) +
		          data_terms(r, j->mg, j->onr, j->u0, j->uv, j->w, j->tw,
		                     r->nv * c / REFINE_CHUNKS, r->nv * (c + 1) / REFINE_CHUNKS);
}

/* One round's local step and data terms at uv; its energy. */
static double round_start(struct refine *r, const struct rx_map_garment *mg, const int32_t *onr,
                          const double *u0, const double *uv, const double w[3], double *tw,
                          double s)
{
	struct round_job jobs[RX_PAR_MAX_THREADS];
	double e[REFINE_CHUNKS], sum = 0;
	size_t nth = rx_par_threads(r->ctx, REFINE_CHUNKS);

	for (size_t k = 0; k < nth; k++)
		jobs[k] = (struct round_job){r, mg, onr, u0, uv, w, tw, s, e, k, nth};
	rx_par_run(nth, round_run, jobs, sizeof(jobs[0]));
	for (int c = 0; c < REFINE_CHUNKS; c++)
		sum += e[c];
	return sum;
}

/* Scratch for a level's rounds, sized for the fine level. */
struct scratch {
	double *tw, *prev, *plain;
};

/* rounds local/global rounds of level l from uv (its vertices' mapping,
 * held weakly to u0), over-relaxed by om (1: plain); *s the scale in and
 * out (0 in: the median side ratio of uv). */
static enum rx_status run_level(struct rx_ctx *ctx, struct refine *r,
                                const struct rx_map_iso_level *l, const struct rx_map_garment *mg,
                                const int32_t *onr, const double *u0, double *uv, int rounds,
                                double om, double *s, struct scratch *sc)
{
	double e, e_prev = INFINITY, s0;
	enum rx_status st;

	r->tri = l->tri;
	r->rim = l->rim;
	r->nv = l->nv;
	r->nt = l->nt;
	r->keep = l->keep;
	r->w = l->w;
	r->lap = l->lap;
	s0 = setup(r, (const double(*)[3][2])l->p, uv, r->buf);
	if (!(*s > 0))
		*s = s0;
	if (r->x0)
		memcpy(r->buf + 4 * r->nv, r->x0, 4 * r->nv * sizeof(double));
	else
		memset(r->buf + 4 * r->nv, 0, 4 * r->nv * sizeof(double));
	if (!(*s > 0))
		return RX_OK; /* no triangle with an extent: nothing to refine */
	for (int it = 0;; it++) {
		e = round_start(r, mg, onr, u0, uv, l->wt, sc->tw, *s);
		if (om > 1 && it > 1 && !(e <= e_prev)) {
			/* the extrapolation overshot: back to the plain round's result,
			 * which a local/global round never makes worse */
			memcpy(uv, sc->plain, r->nv * 2 * sizeof(double));
			om = 1 + (om - 1) / 2;
			om = om < 1.2 ? 1 : om;
			e = round_start(r, mg, onr, u0, uv, l->wt, sc->tw, *s);
		}
		e_prev = e;
		if (it == rounds)
			break;
		memcpy(sc->prev, uv, r->nv * 2 * sizeof(double));
		if ((st = global_step(ctx, r, sc->tw, uv, s)) != RX_OK)
			return st;
		if (om > 1 && it > 0) {
			memcpy(sc->plain, uv, r->nv * 2 * sizeof(double));
			for (size_t i = 0; i < 2 * r->nv; i++)
				uv[i] = sc->prev[i] + om * (uv[i] - sc->prev[i]);
		}
	}
	return RX_OK;
}

enum rx_status rx_map_refine(struct rx_ctx *ctx, struct rx_map_scene *ms,
                             const struct rx_map_garment *mg, double *uv)
{
	struct refine r;
	struct scratch sc = {0};
	const struct rx_map_iso *iso;
	const int32_t *onr = mg->outline;
	int32_t *own = NULL; /* onr when the part has none */
	double *u0 = NULL, *cu = NULL, *cu0 = NULL, *x0 = NULL, s = 0, seg[2][4], band;
	int nh = 0, hinge;
	size_t nv = ms->mesh.n_vertices, nt = ms->mesh.n_triangles;
	enum rx_status st;

	memset(&r, 0, sizeof(r));
	if (!nv || !nt)
		return RX_OK;
	if (!mg->inside)
		return rx_error(
		        ctx, RX_ERR_INVALID_ARG,
		        "map refine: a garment part without its mask bits (rx_map_garment_derive)");
	if ((st = rx_map_scene_isometric(ms)) != RX_OK ||
	    (!onr && (st = outline_nearest(ctx, mg, &own)) != RX_OK) ||
	    (st = rx_map_hinges(ctx, mg, seg, &nh)) != RX_OK)
		goto out;
	if (!onr)
		onr = own;
	iso = ms->iso;
	hinge = nh > 0;
	band = REFINE_HINGE_BAND *
	       (mg->mask.width > mg->mask.height ? mg->mask.width : mg->mask.height);
	r.ctx = ctx;
	r.sd = rx_alloc_array(nt, sizeof(*r.sd));
	r.rot = rx_alloc_array(nt, sizeof(*r.rot));
	r.rs = rx_alloc_array(nt, sizeof(*r.rs));
	r.buf = rx_alloc_array(nv * 8 + 3 * nt, sizeof(double));
	u0 = rx_alloc_array(nv * 2, sizeof(double));
	sc.tw = rx_alloc_array(nv * 2, sizeof(double));
	sc.prev = rx_alloc_array(nv * 4, sizeof(double));
	if (!r.sd || !r.rot || !r.rs || !r.buf || !u0 || !sc.tw || !sc.prev) {
		st = rx_error(ctx, RX_ERR_NOMEM, "map refine: out of memory");
		goto out;
	}
	sc.plain = sc.prev + 2 * nv;
	memcpy(u0, uv, nv * 2 * sizeof(double));
	/* without a hinge the plain rounds of before: more of them, converged
	 * further, lost 0.1-1 px on the pants and long-sleeve photos */
	if (iso->co) { /* most rounds on the coarse level, its displacement carried back */
		size_t nc = iso->coarse.nv;
		if (!(cu = rx_alloc_array(nc * 2, sizeof(double))) ||
		    !(cu0 = rx_alloc_array(nc * 2, sizeof(double)))) {
			st = rx_error(ctx, RX_ERR_NOMEM, "map refine: out of memory");
			goto out;
		}
		for (size_t i = 0; i < nc; i++) {
			cu0[2 * i] = uv[2 * (size_t)iso->co->fine[i]];
			cu0[2 * i + 1] = uv[2 * (size_t)iso->co->fine[i] + 1];
		}
		memcpy(cu, cu0, nc * 2 * sizeof(double));
		if ((st = hinge_band(ctx, &r, &iso->coarse, (const double(*)[4])seg, nh, band,
		                     cu)) != RX_OK ||
		    (st = run_level(ctx, &r, &iso->coarse, mg, onr, cu0, cu,
		                    hinge ? REFINE_COARSE_ITERATIONS : REFINE_PLAIN_ITERATIONS,
		                    hinge ? REFINE_OMEGA : 1, &s, &sc)) != RX_OK)
			goto out;
		rx_map_coarse_prolong(iso->co, nv, cu, cu0, uv);
		/* the coarse level's last solutions carried over: the fine one's
		 * first solve starts near its end */
		if (!(x0 = rx_malloc_array(4 * nv, sizeof(double)))) {
			st = rx_error(ctx, RX_ERR_NOMEM, "map refine: out of memory");
			goto out;
		}
		for (int c = 0; c < 4; c++)
			rx_map_coarse_interp(iso->co, nv, r.buf + 4 * nc + c * nc, x0 + c * nv);
		r.x0 = x0;
	}
	if (iso->co) {
		r.coarse = &iso->coarse;
		r.co = iso->co;
	}
	if ((st = hinge_band(ctx, &r, &iso->fine, (const double(*)[4])seg, nh, band, u0)) !=
	            RX_OK ||
	    (st = run_level(ctx, &r, &iso->fine, mg, onr, u0, uv,
	                    iso->co ? REFINE_FINE_ITERATIONS
	                    : hinge ? REFINE_ITERATIONS
	                            : REFINE_PLAIN_ITERATIONS,
	                    hinge ? REFINE_OMEGA : 1, &s, &sc)) != RX_OK)
		goto out;
out:
	free(own);
	free(u0);
	free(cu);
	free(cu0);
	free(x0);
	free(sc.tw);
	free(sc.prev);
	free(r.sd);
	free(r.rot);
	free(r.rs);
	free(r.buf);
	free(r.free_t);
	return st;
}
