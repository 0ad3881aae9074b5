/*
 * The compute rasteriser (host/render/render.h steps 2-3), three passes
 * selected by pc.pass, recorded in one command buffer with barriers between:
 *	0  per triangle: atomicMin of the depth key (float bits of camera z,
 *	   positive, so bit order is depth order) at every covered pixel;
 *	1  per triangle: where its key equals the pixel's, atomicMin of its
 *	   index (equal depth: the lower index wins, as on the CPU);
 *	2  per pixel: the winner's perspective-correct uv, trilinear texture,
 *	   times the shading map, into RGBA8 (A = 255 drawn).
 * The raster rules are those of host/render/render_impl.h (rx_rtri_setup,
 * rx_rtri_eval): change both together.
 *
 * Push constants mirror struct rx_render_vk_push (render_impl.h):
 *	width, height, n_tris, pass, n_levels, mode, fx, fy, cx, cy,
 *	median, gain, gamma, shade_min, shade_max, ambient, n_verts.
 * Storage buffers (set 0), std430:
 *	0 verts  5 floats per vertex: camera x, y, z (metres), garment u, v
 *	1 tris   3 uint vertex indices per triangle
 *	2 tex    uint RGBA8 texels (R low byte) of every mip level
 *	3 levels uvec4 per level: offset into tex, width, height, 0
 *	5 shade  width*height floats (shade.comp's output), read in pass 2
 *	6 zkey   width*height uint, 0xffffffff before pass 0
 *	7 ids    width*height uint, 0xffffffff before pass 1
 *	8 outpx  width*height uint RGBA8, written by pass 2
 * Dispatch: passes 0, 1: gx * gy groups of 64 triangles, triangle index
 * x + y * gx * 64; pass 2: ceil(width / 64) x height groups.
 */
#version 450

layout(local_size_x = 64, local_size_y = 1, local_size_z = 1) in;

layout(std430, set = 0, binding = 0) readonly buffer Verts { float verts[]; };
layout(std430, set = 0, binding = 1) readonly buffer Tris { uint tris[]; };
layout(std430, set = 0, binding = 2) readonly buffer Tex { uint tex[]; };
layout(std430, set = 0, binding = 3) readonly buffer Levels { uvec4 levels[]; };
layout(std430, set = 0, binding = 5) readonly buffer Shade { float shade[]; };
layout(std430, set = 0, binding = 6) buffer ZKey { uint zkey[]; };
layout(std430, set = 0, binding = 7) buffer Ids { uint ids[]; };
layout(std430, set = 0, binding = 8) writeonly buffer OutPx { uint outpx[]; };

layout(push_constant) uniform Push {
	uint width, height, n_tris, pass, n_levels, mode;
	float fx, fy, cx, cy;
	float median, gain, gamma, shade_min, shade_max, ambient;
	uint n_verts;
} pc;

const int SUBPX = 16;
const int MAX_TRI_PX = 256;
const float NEAR_M = 0.05;
const float LOD_BIAS = -1.0; /* RX_RENDER_LOD_BIAS */

/* rx_rtri */
ivec2 P[3];
float IZ[3], UZ[3], VZ[3];
int AREA2;
ivec4 BOX; /* x0, y0, x1, y1 inclusive */
float LOD;

bool setup(uint t)
{
	vec2 s[3];
	float u[3], v[3];
	for (int k = 0; k < 3; k++) {
		uint i = tris[3u * t + uint(k)];
		if (i >= pc.n_verts)
			return false;
		vec3 p = vec3(verts[5u * i], verts[5u * i + 1u], verts[5u * i + 2u]);
		vec2 w = vec2(verts[5u * i + 3u], verts[5u * i + 4u]);
		if (!(p.z >= NEAR_M) || any(isnan(p)) || any(isinf(p)) || any(isnan(w)) ||
		    any(isinf(w)))
			return false;
		s[k] = vec2(pc.fx * (p.x / p.z) + pc.cx, pc.fy * (p.y / p.z) + pc.cy);
		if (!(abs(s[k].x) < 1048576.0 && abs(s[k].y) < 1048576.0))
			return false;
		P[k] = ivec2(floor(s[k] * float(SUBPX) + 0.5));
		IZ[k] = 1.0 / p.z;
		u[k] = w.x;
		v[k] = w.y;
	}
	ivec2 mn = min(min(P[0], P[1]), P[2]), mx = max(max(P[0], P[1]), P[2]);
	if (mx.x - mn.x > MAX_TRI_PX * SUBPX || mx.y - mn.y > MAX_TRI_PX * SUBPX)
		return false;
	AREA2 = (P[1].x - P[0].x) * (P[2].y - P[0].y) - (P[1].y - P[0].y) * (P[2].x - P[0].x);
	if (AREA2 == 0)
		return false;
	if (AREA2 < 0) {
		ivec2 ti = P[1]; P[1] = P[2]; P[2] = ti;
		float tf = IZ[1]; IZ[1] = IZ[2]; IZ[2] = tf;
		tf = u[1]; u[1] = u[2]; u[2] = tf;
		tf = v[1]; v[1] = v[2]; v[2] = tf;
		AREA2 = -AREA2;
	}
	for (int k = 0; k < 3; k++) {
		UZ[k] = u[k] * IZ[k];
		VZ[k] = v[k] * IZ[k];
	}
	BOX.x = max(int(ceil(float(mn.x) / float(SUBPX))), 0);
	BOX.z = min(int(floor(float(mx.x) / float(SUBPX))), int(pc.width) - 1);
	BOX.y = max(int(ceil(float(mn.y) / float(SUBPX))), 0);
	BOX.w = min(int(floor(float(mx.y) / float(SUBPX))), int(pc.height) - 1);
	float e1x = float(P[1].x - P[0].x) / float(SUBPX), e1y = float(P[1].y - P[0].y) / float(SUBPX);
	float e2x = float(P[2].x - P[0].x) / float(SUBPX), e2y = float(P[2].y - P[0].y) / float(SUBPX);
	float det = e1x * e2y - e1y * e2x;
	float t1u = u[1] - u[0], t1v = v[1] - v[0], t2u = u[2] - u[0], t2v = v[2] - v[0];
	float dudx = (t1u * e2y - t2u * e1y) / det, dvdx = (t1v * e2y - t2v * e1y) / det;
	float dudy = (t2u * e1x - t1u * e2x) / det, dvdy = (t2v * e1x - t1v * e2x) / det;
	float rho2 = sqrt((dudx * dudx + dvdx * dvdx) * (dudy * dudy + dvdy * dvdy));
	LOD = rho2 > 1.0 ? 0.5 * log2(rho2) + LOD_BIAS : 0.0;
	LOD = LOD > 0.0 ? LOD : 0.0;
	if (!(LOD <= 30.0))
		LOD = 30.0;
	return BOX.x <= BOX.z && BOX.y <= BOX.w;
}

bool owns(ivec2 a, ivec2 b)
{
	ivec2 d = b - a;
	return d.y < 0 || (d.y == 0 && d.x > 0);
}

bool eval(int px, int py, out vec3 l)
{
	ivec2 X = ivec2(px, py) * SUBPX;
	int w[3];
	for (int k = 0; k < 3; k++) {
		ivec2 a = P[(k + 1) % 3], b = P[(k + 2) % 3];
		w[k] = (b.x - a.x) * (X.y - a.y) - (b.y - a.y) * (X.x - a.x);
		if (w[k] < 0 || (w[k] == 0 && !owns(a, b)))
			return false;
	}
	l = vec3(float(w[0]), float(w[1]), float(w[2])) / float(AREA2);
	return true;
}

vec3 texel(uint i)
{
	uint q = tex[i];
	return vec3(float(q & 255u), float((q >> 8) & 255u), float((q >> 16) & 255u));
}

vec3 bilinear(int lv, float u, float v)
{
	uvec4 L = levels[lv];
	int w = int(L.y), h = int(L.z);
	float s = 1.0 / float(1u << uint(lv));
	float x = clamp((u + 0.5) * s - 0.5, 0.0, float(w - 1));
	float y = clamp((v + 0.5) * s - 0.5, 0.0, float(h - 1));
	int x0 = int(floor(x)), y0 = int(floor(y));
	int x1 = x0 + 1 < w ? x0 + 1 : x0, y1 = y0 + 1 < h ? y0 + 1 : y0;
	float fx = x - float(x0), fy = y - float(y0);
	vec3 a = texel(L.x + uint(y0 * w + x0)), b = texel(L.x + uint(y0 * w + x1));
	vec3 c = texel(L.x + uint(y1 * w + x0)), d = texel(L.x + uint(y1 * w + x1));
	vec3 top = a + fx * (b - a), bot = c + fx * (d - c);
	return (top + fy * (bot - top)) / 255.0;
}

vec3 trilinear(float lod, float u, float v)
{
	int last = int(pc.n_levels) - 1;
	int l = int(floor(lod));
	float f = lod - float(l);
	if (l >= last) {
		l = last;
		f = 0.0;
	}
	vec3 c = bilinear(l, u, v);
	if (f > 0.0)
		c = c + f * (bilinear(l + 1, u, v) - c);
	return c;
}

void main()
{
	vec3 l;
	if (pc.pass == 2u) {
		uint x = gl_GlobalInvocationID.x, y = gl_GlobalInvocationID.y;
		if (x >= pc.width || y >= pc.height)
			return;
		uint i = y * pc.width + x, t = ids[i];
		outpx[i] = 0u;
		if (t == 0xffffffffu || !setup(t) || !eval(int(x), int(y), l))
			return;
		float iz = l.x * IZ[0] + l.y * IZ[1] + l.z * IZ[2];
		vec3 c = trilinear(LOD, (l.x * UZ[0] + l.y * UZ[1] + l.z * UZ[2]) / iz,
		                   (l.x * VZ[0] + l.y * VZ[1] + l.z * VZ[2]) / iz);
		uvec3 b = uvec3(floor(clamp(c * shade[i], 0.0, 1.0) * 255.0 + 0.5));
		outpx[i] = b.x | (b.y << 8) | (b.z << 16) | (255u << 24);
		return;
	}
	uint t = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u;
	if (t >= pc.n_tris || !setup(t))
		return;
	for (int y = BOX.y; y <= BOX.w; y++)
		for (int x = BOX.x; x <= BOX.z; x++) {
			if (!eval(x, y, l))
				continue;
			uint i = uint(y) * pc.width + uint(x);
			uint key = floatBitsToUint(1.0 / (l.x * IZ[0] + l.y * IZ[1] + l.z * IZ[2]));
			if (pc.pass == 0u)
				atomicMin(zkey[i], key);
			else if (zkey[i] == key)
				atomicMin(ids[i], t);
		}
}
