/*
 * The shading map S (host/render/render.h step 1), one invocation per pixel.
 * mode 0 (IR): S = clamp(gain * (q / median)^gamma) where q > 0;
 * mode 1 (Lambert): q is depth in metres; the normal from the tangents to the
 * neighbouring pixels' camera points (central differences, one-sided where a
 * neighbour has no depth), light at the camera:
 *	S = clamp(ambient + (1 - ambient) |n . v|);
 * S = 1 (clamped) where q is 0 or no normal exists. The CPU twin is shade()
 * in host/render/render_cpu.c: change both together.
 *
 * Push constants mirror struct rx_render_vk_push (host/render/render_impl.h):
 *	width, height, n_tris, pass, n_levels, mode, fx, fy, cx, cy,
 *	median, gain, gamma, shade_min, shade_max, ambient, n_verts
 * (only width, height, mode, fx..cy, median..ambient are read here).
 * Storage buffers (set 0), std430, the set render.comp uses:
 *	4 q      width*height floats: smoothed IR, or smoothed depth (metres)
 *	5 shade  width*height floats, written
 * Dispatch: ceil(width / 64) x height groups.
 */
#version 450

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

layout(std430, set = 0, binding = 4) readonly buffer Q { float q[]; };
layout(std430, set = 0, binding = 5) writeonly buffer Shade { float shade[]; };

layout(push_constant) uniform Push {
	uint width, height, n_tris, pass, n_levels, mode;
	float fx, fy, cx, cy;
	float median, gain, gamma, shade_min, shade_max, ambient;
	uint n_verts;
} pc;

vec3 point_at(int x, int y, float z)
{
	return vec3((float(x) - pc.cx) / pc.fx * z, (float(y) - pc.cy) / pc.fy * z, z);
}

bool tangent(int x, int y, int dx, int dy, out vec3 t)
{
	int w = int(pc.width), h = int(pc.height);
	int xa = x - dx, ya = y - dy, xb = x + dx, yb = y + dy;
	float za = xa >= 0 && ya >= 0 ? q[ya * w + xa] : 0.0;
	float zb = xb < w && yb < h ? q[yb * w + xb] : 0.0;
	if (!(za > 0.0)) {
		xa = x; ya = y; za = q[y * w + x];
	}
	if (!(zb > 0.0)) {
		xb = x; yb = y; zb = q[y * w + x];
	}
	t = vec3(0.0);
	if (xa == xb && ya == yb)
		return false;
	t = point_at(xb, yb, zb) - point_at(xa, ya, za);
	return true;
}

void main()
{
	int x = int(gl_GlobalInvocationID.x), y = int(gl_GlobalInvocationID.y);
	if (x >= int(pc.width) || y >= int(pc.height))
		return;
	int i = y * int(pc.width) + x;
	float v = q[i], s = 1.0;
	vec3 tx, ty;
	if (v > 0.0 && pc.mode == 0u) {
		s = pc.gain * pow(v / pc.median, pc.gamma);
	} else if (v > 0.0 && tangent(x, y, 1, 0, tx) && tangent(x, y, 0, 1, ty)) {
		vec3 n = vec3(tx.y * ty.z - tx.z * ty.y, tx.z * ty.x - tx.x * ty.z,
		              tx.x * ty.y - tx.y * ty.x);
		vec3 p = point_at(x, y, v);
		float nn = sqrt(dot(n, n)), pp = sqrt(dot(p, p));
		float c = abs(dot(n, p)) / (nn * pp);
		if (nn > 0.0 && !isnan(c) && !isinf(c))
			s = pc.ambient + (1.0 - pc.ambient) * min(c, 1.0);
	}
	shade[i] = clamp(s, pc.shade_min, pc.shade_max);
}
