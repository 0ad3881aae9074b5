/* Analytic surfaces: ray casting into depth, and their exact geodesics. */
#include <math.h>
#include <string.h>

#include "geodesic/shapes.h"

#define DEG (M_PI / 180.0)

/* Plane through (0, 0, 1.8) with unit normal n. */
static void plane_normal(double n[3])
{
	double a = 35 * DEG, b = 20 * DEG;
	n[0] = sin(a) * cos(b);
	n[1] = sin(b);
	n[2] = -cos(a) * cos(b);
}

static const double sphere_c[3] = {0.0, 0.0, 1.6 + 0.30}, sphere_r = 0.30;
static const double cyl_c[2] = {0.0, 1.7 + 0.20}, cyl_r = 0.20; /* axis at x, z */

const char *rx_geodesic_shape_name(enum rx_geodesic_shape s)
{
	switch (s) {
	case RX_SHAPE_PLANE: return "plane";
	case RX_SHAPE_SPHERE_CAP: return "sphere-cap";
	case RX_SHAPE_CYLINDER: return "cylinder";
	}
	return "?";
}

/* Depth z (metres) where the ray through direction d = (dx, dy, 1) meets the
 * shape's region; 0 when it misses. */
static double cast(enum rx_geodesic_shape s, double dx, double dy)
{
	double d[3] = {dx, dy, 1.0}, t, a, b, c, disc;

	switch (s) {
	case RX_SHAPE_PLANE: {
		double n[3], p[3];
		plane_normal(n);
		t = 1.8 * n[2] / (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]);
		for (int k = 0; k < 3; k++)
			p[k] = t * d[k];
		p[2] -= 1.8;
		/* a disc of 0.45 m radius in the plane */
		return p[0] * p[0] + p[1] * p[1] + p[2] * p[2] < 0.45 * 0.45 ? t : 0.0;
	}
	case RX_SHAPE_SPHERE_CAP:
		a = d[0] * d[0] + d[1] * d[1] + 1.0;
		b = -2.0 * (d[0] * sphere_c[0] + d[1] * sphere_c[1] + sphere_c[2]);
		c = sphere_c[0] * sphere_c[0] + sphere_c[1] * sphere_c[1] +
		    sphere_c[2] * sphere_c[2] - sphere_r * sphere_r;
		disc = b * b - 4 * a * c;
		if (disc < 0)
			return 0.0;
		t = (-b - sqrt(disc)) / (2 * a);
		/* the cap: within 60° of the point facing the camera */
		return (sphere_c[2] - t) / sphere_r > cos(60 * DEG) ? t : 0.0;
	case RX_SHAPE_CYLINDER:
		a = d[0] * d[0] + 1.0;
		b = -2.0 * (d[0] * cyl_c[0] + cyl_c[1]);
		c = cyl_c[0] * cyl_c[0] + cyl_c[1] * cyl_c[1] - cyl_r * cyl_r;
		disc = b * b - 4 * a * c;
		if (disc < 0)
			return 0.0;
		t = (-b - sqrt(disc)) / (2 * a);
		if ((cyl_c[1] - t) / cyl_r <= cos(60 * DEG) || fabs(t * d[1]) > 0.30)
			return 0.0;
		return t;
	}
	return 0.0;
}

enum rx_status rx_geodesic_shape_scene(struct rx_ctx *ctx, enum rx_geodesic_shape s, int scale,
                                       double depth_unit_m, struct rx_scene *out)
{
	enum rx_status st;
	double fx, fy, cx, cy;

	memset(out, 0, sizeof(*out));
	if (scale < 1 || scale > 8 || !(depth_unit_m > 0 && depth_unit_m <= 0.01) ||
	    (s != RX_SHAPE_PLANE && s != RX_SHAPE_SPHERE_CAP && s != RX_SHAPE_CYLINDER))
		return rx_error(
		        ctx, RX_ERR_INVALID_ARG,
		        "geodesic shape: scale 1..8, depth unit in (0, 0.01] m, a known shape");
	out->width = RX_KINECT2_WIDTH * scale;
	out->height = RX_KINECT2_HEIGHT * scale;
	/* Pixel centres at integers: the principal point moves with the grid. */
	fx = RX_KINECT2_FX * scale;
	fy = RX_KINECT2_FY * scale;
	cx = (RX_KINECT2_CX + 0.5) * scale - 0.5;
	cy = (RX_KINECT2_CY + 0.5) * scale - 0.5;
	out->intrinsics = (struct rx_intrinsics){fx, fy, cx, cy};
	out->depth_unit_m = depth_unit_m;
	if ((st = rx_image_alloc(ctx, &out->depth, out->width, out->height, 1, RX_PIX_U16)) ||
	    (st = rx_image_alloc(ctx, &out->mask, out->width, out->height, 1, RX_PIX_U8))) {
		rx_scene_free(out);
		return st;
	}
	for (int y = 0; y < out->height; y++)
		for (int x = 0; x < out->width; x++) {
			double z = cast(s, (x - cx) / fx, (y - cy) / fy);
			long q = lround(z / depth_unit_m);
			if (z <= 0 || q <= 0 || q > 65535)
				continue;
			*rx_image_u16(&out->depth, x, y) = (uint16_t)q;
			*rx_image_u8(&out->mask, x, y) = 255;
		}
	return RX_OK;
}

double rx_geodesic_shape_exact(enum rx_geodesic_shape s, const float p[3], const float q[3])
{
	double a[3], b[3];

	for (int k = 0; k < 3; k++) {
		a[k] = p[k];
		b[k] = q[k];
	}
	switch (s) {
	case RX_SHAPE_PLANE: {
		double n[3], da = 0, db = 0, d2 = 0;
		plane_normal(n);
		for (int k = 0; k < 3; k++) {
			da += (a[k] - (k == 2 ? 1.8 : 0)) * n[k];
			db += (b[k] - (k == 2 ? 1.8 : 0)) * n[k];
		}
		for (int k = 0; k < 3; k++) {
			double e = (a[k] - da * n[k]) - (b[k] - db * n[k]);
			d2 += e * e;
		}
		return sqrt(d2);
	}
	case RX_SHAPE_SPHERE_CAP: {
		double u[3], v[3], nu = 0, nv = 0, dot = 0, cr[3];
		for (int k = 0; k < 3; k++) {
			u[k] = a[k] - sphere_c[k];
			v[k] = b[k] - sphere_c[k];
			nu += u[k] * u[k];
			nv += v[k] * v[k];
			dot += u[k] * v[k];
		}
		cr[0] = u[1] * v[2] - u[2] * v[1];
		cr[1] = u[2] * v[0] - u[0] * v[2];
		cr[2] = u[0] * v[1] - u[1] * v[0];
		(void)nu;
		(void)nv;
		/* atan2 keeps small angles accurate */
		return sphere_r * atan2(sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]), dot);
	}
	case RX_SHAPE_CYLINDER: {
		double ta = atan2(a[0] - cyl_c[0], -(a[2] - cyl_c[1]));
		double tb = atan2(b[0] - cyl_c[0], -(b[2] - cyl_c[1]));
		double arc = cyl_r * fabs(ta - tb), h = a[1] - b[1];
		return sqrt(arc * arc + h * h);
	}
	}
	return NAN;
}
