/* The Vulkan renderer: shaders/shade.comp, then shaders/render.comp's three
 * passes, in one command buffer per frame. A compute rasteriser rather than
 * the graphics pipeline: the triangles of a garment mesh are about one pixel
 * each (where fixed-function raster buys nothing, least of all on lavapipe,
 * which rasterises on the same CPU cores), and in compute the raster rules
 * are exactly the CPU reference's (integer edge functions, tie rule, depth
 * ties to the lower index), so the two differ by float rounding only, and the
 * output does not depend on a driver's sub-pixel precision. Pipelines, the
 * descriptor set and the buffers are made once and kept; buffers grow when a
 * larger frame or mesh comes. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/vk.h"
#include "render/render_impl.h"

enum { B_VERTS, B_TRIS, B_TEX, B_LEVELS, B_Q, B_SHADE, B_ZKEY, B_IDS, B_OUT, N_BINDINGS };

enum { P_SHADE, P_RASTER };

struct render_vk {
	struct rx_vk *vk;          /* the context's; borrowed */
	struct rx_vk_compute prog; /* shade.comp, render.comp */
	struct rx_vk_buffer buf[N_BINDINGS];
	int dirty; /* a buffer changed since the set was written */
};

struct render_rec {
	struct render_vk *p;
	struct rx_render_vk_push push;
	uint32_t tri_gx, tri_gy;
};

/* Buffer i holds at least bytes (never 0: every binding must be valid). */
static enum rx_status ensure(struct rx_ctx *ctx, struct render_vk *p, int i, size_t bytes)
{
	const VkBufferUsageFlags use =
	        VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;

	if (bytes < 16)
		bytes = 16;
	if (p->buf[i].buf && p->buf[i].size >= bytes)
		return RX_OK;
	rx_vk_buffer_free(p->vk, &p->buf[i]);
	p->dirty = 1;
	return rx_vk_buffer_alloc(ctx, bytes, use, &p->buf[i]);
}

static void write_set(struct render_vk *p)
{
	rx_vk_compute_bind(&p->prog, p->buf);
	p->dirty = 0;
}

static void barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access,
                    VkPipelineStageFlags dst, VkAccessFlags dst_access)
{
	VkMemoryBarrier m = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER};

	m.srcAccessMask = src_access;
	m.dstAccessMask = dst_access;
	vkCmdPipelineBarrier(cmd, src, dst, 0, 1, &m, 0, NULL, 0, NULL);
}

static void push(VkCommandBuffer cmd, struct render_rec *rec, uint32_t pass)
{
	rec->push.pass = pass;
	vkCmdPushConstants(cmd, rec->p->prog.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0,
	                   sizeof(rec->push), &rec->push);
}

static void record(VkCommandBuffer cmd, void *arg)
{
	struct render_rec *rec = arg;
	struct render_vk *p = rec->p;
	const VkPipelineStageFlags cs = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT;
	const VkAccessFlags rw = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
	const uint32_t px_gx = (rec->push.width + 63) / 64, px_gy = rec->push.height;

	vkCmdFillBuffer(cmd, p->buf[B_ZKEY].buf, 0, VK_WHOLE_SIZE, 0xffffffffu);
	vkCmdFillBuffer(cmd, p->buf[B_IDS].buf, 0, VK_WHOLE_SIZE, 0xffffffffu);
	barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, cs, rw);
	vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p->prog.layout, 0, 1,
	                        &p->prog.set, 0, NULL);
	vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p->prog.pipe[P_SHADE]);
	push(cmd, rec, 0);
	vkCmdDispatch(cmd, px_gx, px_gy, 1);
	vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p->prog.pipe[P_RASTER]);
	push(cmd, rec, 0);
	vkCmdDispatch(cmd, rec->tri_gx, rec->tri_gy, 1);
	/* Pass 1 compares with the final depth keys of pass 0. */
	barrier(cmd, cs, VK_ACCESS_SHADER_WRITE_BIT, cs, rw);
	push(cmd, rec, 1);
	vkCmdDispatch(cmd, rec->tri_gx, rec->tri_gy, 1);
	/* Pass 2 reads the winners and the shading map. */
	barrier(cmd, cs, VK_ACCESS_SHADER_WRITE_BIT, cs, rw);
	push(cmd, rec, 2);
	vkCmdDispatch(cmd, px_gx, px_gy, 1);
	barrier(cmd, cs, VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
	        VK_ACCESS_HOST_READ_BIT);
}

static enum rx_status vk_init(struct rx_render *r)
{
	struct render_vk *p = rx_alloc_array(1, sizeof(*p));
	enum rx_status st;

	if (!p)
		return rx_error(r->ctx, RX_ERR_NOMEM, "render vulkan: out of memory");
	r->priv = p;
	if ((st = rx_vk_get(r->ctx, &p->vk)) != RX_OK)
		return st;
	return rx_vk_compute_create(r->ctx, (const char *const[]){"shade.comp", "render.comp"}, 2,
	                            N_BINDINGS, sizeof(struct rx_render_vk_push), &p->prog);
}

static enum rx_status vk_set_texture(struct rx_render *r, const struct rx_render_tex *t)
{
	struct render_vk *p = r->priv;
	uint32_t lv[RX_RENDER_MAX_LEVELS][4];
	enum rx_status st;

	if ((st = ensure(r->ctx, p, B_TEX, t->n_texels * sizeof(uint32_t))) != RX_OK)
		return st;
	if ((st = ensure(r->ctx, p, B_LEVELS, sizeof(lv))) != RX_OK)
		return st;
	memset(lv, 0, sizeof(lv));
	for (int l = 0; l < t->n_levels; l++) {
		lv[l][0] = t->off[l];
		lv[l][1] = t->w[l];
		lv[l][2] = t->h[l];
	}
	memcpy(p->buf[B_TEX].map, t->texels, t->n_texels * sizeof(uint32_t));
	memcpy(p->buf[B_LEVELS].map, lv, sizeof(lv));
	return RX_OK;
}

static enum rx_status vk_run(struct rx_render *r, struct rx_render_job *j)
{
	struct render_vk *p = r->priv;
	const struct rx_render_mesh *m = j->mesh;
	const size_t n = (size_t)j->width * (size_t)j->height;
	const uint32_t groups = (uint32_t)((m->n_triangles + 63) / 64);
	struct render_rec rec;
	enum rx_status st;
	float *v;

	if ((st = ensure(r->ctx, p, B_VERTS, m->n_vertices * 5 * sizeof(float))) != RX_OK ||
	    (st = ensure(r->ctx, p, B_TRIS, m->n_triangles * 3 * sizeof(uint32_t))) != RX_OK)
		return st;
	for (int i = B_Q; i <= B_OUT; i++)
		if ((st = ensure(r->ctx, p, i, n * 4)) != RX_OK)
			return st;
	if (p->dirty)
		write_set(p);
	v = p->buf[B_VERTS].map;
	for (size_t i = 0; i < m->n_vertices; i++) {
		memcpy(v + 5 * i, m->xyz + 3 * i, 3 * sizeof(float));
		memcpy(v + 5 * i + 3, m->uv + 2 * i, 2 * sizeof(float));
	}
	if (m->n_triangles)
		memcpy(p->buf[B_TRIS].map, m->tri, m->n_triangles * 3 * sizeof(uint32_t));
	memcpy(p->buf[B_Q].map, j->q, n * sizeof(float));
	memset(&rec, 0, sizeof(rec));
	rec.p = p;
	rec.push.width = (uint32_t)j->width;
	rec.push.height = (uint32_t)j->height;
	rec.push.n_tris = (uint32_t)m->n_triangles;
	rec.push.n_levels = (uint32_t)j->tex->n_levels;
	rec.push.mode = (uint32_t)j->mode;
	rec.push.fx = j->fx;
	rec.push.fy = j->fy;
	rec.push.cx = j->cx;
	rec.push.cy = j->cy;
	rec.push.median = j->median;
	rec.push.gain = j->p.gain;
	rec.push.gamma = j->p.gamma;
	rec.push.shade_min = j->p.shade_min;
	rec.push.shade_max = j->p.shade_max;
	rec.push.ambient = j->p.ambient;
	rec.push.n_verts = (uint32_t)m->n_vertices;
	rec.tri_gx = groups < 65535 ? groups : 65535;
	rec.tri_gy = rec.tri_gx ? (groups + rec.tri_gx - 1) / rec.tri_gx : 0;
	if ((st = rx_vk_submit(r->ctx, record, &rec)) != RX_OK)
		return st;
	memcpy(j->shade, p->buf[B_SHADE].map, n * sizeof(float));
	memcpy(j->rgba, p->buf[B_OUT].map, n * sizeof(uint32_t));
	/* Drops are counted on the host: the same set-up, no device counter. */
	j->dropped = 0;
	for (uint32_t t = 0; t < (uint32_t)m->n_triangles; t++) {
		struct rx_rtri o;
		int dropped;
		rx_rtri_setup(j, t, &o, &dropped);
		j->dropped += (size_t)dropped;
	}
	return RX_OK;
}

static void vk_fini(struct rx_render *r)
{
	struct render_vk *p = r->priv;

	if (!p)
		return;
	if (p->vk)
		for (int i = 0; i < N_BINDINGS; i++)
			rx_vk_buffer_free(p->vk, &p->buf[i]);
	rx_vk_compute_destroy(&p->prog);
	free(p);
	r->priv = NULL;
}

const struct rx_render_ops rx_render_vk_ops = {"vulkan", vk_init, vk_set_texture, vk_run, vk_fini};
