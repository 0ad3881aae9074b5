/*
 * Masked Gaussian smoothing (host/mesh/smooth.h), both separable passes in one
 * shader; pc.pass selects which. The host records pass 0, a buffer barrier on
 * num/den, then pass 1, in one command buffer.
 *
 * Push constants mirror struct rx_smooth_vk_push (host/mesh/smooth_impl.h):
 *	width, height, radius, pass (0 rows, 1 columns), src_u16, has_mask.
 * Storage buffers (set 0), all std430, rows packed:
 *	0 src     uint words: two uint16 samples each (low half first) when
 *	          src_u16, else float bits; 0 = no reading for uint16
 *	1 mask    uint words: four uint8 mask bytes each (lowest byte first);
 *	          ignored when has_mask == 0
 *	2 weights radius+1 floats g(0..radius), g(0) = 1
 *	3 num     width*height floats: written by pass 0, read by pass 1
 *	4 den     width*height floats: as num
 *	5 out     width*height floats: written by pass 1
 * Dispatch: ceil(width/16) × ceil(height/16) groups.
 */
#version 450

layout(local_size_x = 16, local_size_y = 16, local_size_z = 1) in;

layout(std430, set = 0, binding = 0) readonly buffer Src { uint src_words[]; };
layout(std430, set = 0, binding = 1) readonly buffer Mask { uint mask_words[]; };
layout(std430, set = 0, binding = 2) readonly buffer Weights { float weights[]; };
layout(std430, set = 0, binding = 3) buffer Num { float num[]; };
layout(std430, set = 0, binding = 4) buffer Den { float den[]; };
layout(std430, set = 0, binding = 5) writeonly buffer Out { float outv[]; };

layout(push_constant) uniform Push {
	uint width;
	uint height;
	uint radius;
	uint pass;
	uint src_u16;
	uint has_mask;
} pc;

float sample_at(uint i)
{
	if (pc.src_u16 != 0u)
		return float((src_words[i >> 1] >> ((i & 1u) * 16u)) & 0xffffu);
	return uintBitsToFloat(src_words[i]);
}

/* m(i): in the mask and, for depth, a reading. */
bool valid_at(uint i)
{
	if (pc.has_mask != 0u && ((mask_words[i >> 2] >> ((i & 3u) * 8u)) & 0xffu) == 0u)
		return false;
	if (pc.src_u16 != 0u && ((src_words[i >> 1] >> ((i & 1u) * 16u)) & 0xffffu) == 0u)
		return false;
	return true;
}

void main()
{
	uint x = gl_GlobalInvocationID.x, y = gl_GlobalInvocationID.y;
	int r = int(pc.radius);
	float n = 0.0, d = 0.0;

	if (x >= pc.width || y >= pc.height)
		return;
	uint p = y * pc.width + x;
	if (pc.pass == 0u) {
		int lo = max(int(x) - r, 0), hi = min(int(x) + r, int(pc.width) - 1);
		for (int xx = lo; xx <= hi; xx++) {
			uint i = y * pc.width + uint(xx);
			if (!valid_at(i))
				continue;
			float g = weights[abs(xx - int(x))];
			n += g * sample_at(i);
			d += g;
		}
		num[p] = n;
		den[p] = d;
		return;
	}
	if (!valid_at(p)) {
		outv[p] = 0.0;
		return;
	}
	int lo = max(int(y) - r, 0), hi = min(int(y) + r, int(pc.height) - 1);
	for (int yy = lo; yy <= hi; yy++) {
		uint i = uint(yy) * pc.width + x;
		float g = weights[abs(yy - int(y))];
		n += g * num[i];
		d += g * den[i];
	}
	outv[p] = n / d; /* d >= 1: p itself is valid */
}
