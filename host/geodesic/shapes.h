/*
 * Analytic surfaces with known geodesics, seen by a depth camera: the
 * accuracy cases of the geodesic stage (tests, `retex bench geodesic`).
 * A shape is rendered into a noise-free depth frame like a Kinect v2 frame
 * (U16 millimetres, the nominal intrinsics scaled with the frame size) with a
 * mask of the region to mesh, so its mesh comes from rx_mesh_from_depth like
 * a garment's.
 */
#ifndef RX_GEODESIC_SHAPES_H
#define RX_GEODESIC_SHAPES_H

#include "io/bundle.h"

enum rx_geodesic_shape {
	RX_SHAPE_PLANE,      /* tilted 35° about y and 20° about x, 1.8 m away */
	RX_SHAPE_SPHERE_CAP, /* radius 0.30 m, front 1.6 m away, cap of 60° half-angle */
	RX_SHAPE_CYLINDER,   /* vertical axis, radius 0.20 m, front 1.7 m away, ±60° */
};
const char *rx_geodesic_shape_name(enum rx_geodesic_shape s); /* "plane", "sphere-cap", ... */

/* A scene of the shape at scale × 512 × 424 pixels (scale 1..8), depth in
 * units of depth_unit_m (0.001 for a Kinect); only depth and mask are set.
 * *out owned by the caller (rx_scene_free). */
enum rx_status rx_geodesic_shape_scene(struct rx_ctx *ctx, enum rx_geodesic_shape s, int scale,
                                       double depth_unit_m, struct rx_scene *out);

/* The exact geodesic distance between the points of the surface nearest to
 * p and q (camera coordinates, metres). */
double rx_geodesic_shape_exact(enum rx_geodesic_shape s, const float p[3], const float q[3]);

#endif
