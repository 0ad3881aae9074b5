/* Masked Gaussian smoothing on Vulkan (shaders/smooth.comp): one compute
 * pipeline run twice (rows, then columns) in one command buffer, with a
 * barrier between; buffers are kept for the next call of the same size. */
#include <stdlib.h>
#include <string.h>

#include "core/vk.h"
#include "mesh/smooth_impl.h"

enum { B_SRC, B_MASK, B_WEIGHTS, B_NUM, B_DEN, B_OUT, N_BINDINGS };

struct smooth_vk {
	struct rx_vk *vk; /* the context's; borrowed */
	struct rx_vk_compute prog;
	struct rx_vk_buffer buf[N_BINDINGS]; /* image buffers sized for n_pixels */
	size_t n_pixels;                     /* 0: no image buffers yet */
};

/* What record() needs; lives on vk_run's stack during the submit. */
struct smooth_rec {
	struct smooth_vk *p;
	struct rx_smooth_vk_push push;
};

static void free_images(struct smooth_vk *p)
{
	for (int i = 0; i < N_BINDINGS; i++)
		if (i != B_WEIGHTS)
			rx_vk_buffer_free(p->vk, &p->buf[i]);
	p->n_pixels = 0;
}

/* (Re)allocates the image buffers for n pixels and points the set at them. */
static enum rx_status ensure_buffers(struct rx_smooth *s, struct smooth_vk *p, size_t n)
{
	const VkBufferUsageFlags use = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
	VkDeviceSize bytes[N_BINDINGS];
	enum rx_status st;

	if (p->n_pixels == n)
		return RX_OK;
	free_images(p);
	/* src as float covers both types; mask bytes rounded up to whole words. */
	bytes[B_SRC] = bytes[B_NUM] = bytes[B_DEN] = bytes[B_OUT] = n * sizeof(float);
	bytes[B_MASK] = (n + 3) / 4 * 4;
	for (int i = 0; i < N_BINDINGS; i++) {
		if (i == B_WEIGHTS)
			continue;
		if ((st = rx_vk_buffer_alloc(s->ctx, bytes[i], use, &p->buf[i])) != RX_OK) {
			free_images(p);
			return st;
		}
	}
	rx_vk_compute_bind(&p->prog, p->buf);
	p->n_pixels = n;
	return RX_OK;
}

static void barrier(VkCommandBuffer cmd, VkPipelineStageFlags dst_stage, VkAccessFlags dst,
                    const VkBufferMemoryBarrier *b, uint32_t n)
{
	VkBufferMemoryBarrier bb[2];

	for (uint32_t i = 0; i < n; i++) {
		bb[i] = b[i];
		bb[i].dstAccessMask = dst;
	}
	vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, dst_stage, 0, 0, NULL, n,
	                     bb, 0, NULL);
}

static VkBufferMemoryBarrier written(const struct rx_vk_buffer *b)
{
	VkBufferMemoryBarrier m = {.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER};

	m.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
	m.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
	m.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
	m.buffer = b->buf;
	m.offset = 0;
	m.size = VK_WHOLE_SIZE;
	return m;
}

static void record(VkCommandBuffer cmd, void *arg)
{
	struct smooth_rec *rec = arg;
	struct smooth_vk *p = rec->p;
	const uint32_t gx = (rec->push.width + 15) / 16, gy = (rec->push.height + 15) / 16;
	const VkBufferMemoryBarrier sums[2] = {written(&p->buf[B_NUM]), written(&p->buf[B_DEN])};
	const VkBufferMemoryBarrier out[1] = {written(&p->buf[B_OUT])};

	vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p->prog.pipe[0]);
	vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p->prog.layout, 0, 1,
	                        &p->prog.set, 0, NULL);
	rec->push.pass = 0;
	vkCmdPushConstants(cmd, p->prog.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(rec->push),
	                   &rec->push);
	vkCmdDispatch(cmd, gx, gy, 1);
	/* The column pass reads the row pass's sums. */
	barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT, sums, 2);
	rec->push.pass = 1;
	vkCmdPushConstants(cmd, p->prog.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(rec->push),
	                   &rec->push);
	vkCmdDispatch(cmd, gx, gy, 1);
	/* The host reads out through the mapping after the fence. */
	barrier(cmd, VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT, out, 1);
}

static enum rx_status vk_init(struct rx_smooth *s)
{
	struct smooth_vk *p;
	enum rx_status st;

	p = rx_alloc_array(1, sizeof(*p));
	if (!p)
		return rx_error(s->ctx, RX_ERR_NOMEM, "smooth vulkan: out of memory");
	s->priv = p;
	if ((st = rx_vk_get(s->ctx, &p->vk)) != RX_OK)
		return st;
	if ((st = rx_vk_compute_create(s->ctx, (const char *const[]){"smooth.comp"}, 1, N_BINDINGS,
	                               sizeof(struct rx_smooth_vk_push), &p->prog)) != RX_OK)
		return st;
	return rx_vk_buffer_alloc(s->ctx, (RX_SMOOTH_MAX_RADIUS + 1) * sizeof(float),
	                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, &p->buf[B_WEIGHTS]);
}

static enum rx_status vk_run(struct rx_smooth *s, const struct rx_smooth_job *j)
{
	struct smooth_vk *p = s->priv;
	const size_t n = (size_t)j->width * (size_t)j->height;
	struct smooth_rec rec;
	enum rx_status st;

	if ((st = ensure_buffers(s, p, n)) != RX_OK)
		return st;
	memcpy(p->buf[B_SRC].map, j->src, n * (j->src_u16 ? 2 : 4));
	if (j->mask)
		memcpy(p->buf[B_MASK].map, j->mask, n);
	memcpy(p->buf[B_WEIGHTS].map, j->weights_f, (size_t)(j->radius + 1) * sizeof(float));
	memset(&rec, 0, sizeof(rec));
	rec.p = p;
	rec.push.width = (uint32_t)j->width;
	rec.push.height = (uint32_t)j->height;
	rec.push.radius = (uint32_t)j->radius;
	rec.push.src_u16 = (uint32_t)j->src_u16;
	rec.push.has_mask = j->mask != NULL;
	if ((st = rx_vk_submit(s->ctx, record, &rec)) != RX_OK)
		return st;
	memcpy(j->out, p->buf[B_OUT].map, n * sizeof(float));
	return RX_OK;
}

static void vk_fini(struct rx_smooth *s)
{
	struct smooth_vk *p = s->priv;

	if (!p)
		return;
	if (p->vk) {
		free_images(p);
		rx_vk_buffer_free(p->vk, &p->buf[B_WEIGHTS]);
	}
	rx_vk_compute_destroy(&p->prog);
	free(p);
	s->priv = NULL;
}

const struct rx_smooth_ops rx_smooth_vk_ops = {"vulkan", vk_init, vk_run, vk_fini};
