/* Every op of every device stage on every implementation this machine has,
 * against the scalar C reference (after ggml's test-backend-ops): rows are
 * ops (backend_ops_*.h: each a fixed input, a reference run, a run on one
 * implementation, a compare under the op's stated tolerance), columns the
 * SIMD levels the build knows (scalar is the reference), OpenCL and Vulkan.
 * A level this CPU lacks, a device that cannot be opened or an op without
 * that implementation prints "SKIP op impl: why"; never a silent pass. At
 * the end the table and one line per op: passed, skipped, failed. */
#include "backend_ops.h"
#include "backend_ops_geo.h"
#include "backend_ops_img.h"
#include "backend_ops_reg.h"
#include "backend_ops_tps.h"
#include "core/vk.h"

static const struct bo_op ops[] = {
        {"smooth", BO_OPENCL | BO_VULKAN, "rel 1e-4 valid px, 0 elsewhere", bi_smooth_setup,
         bi_smooth_run, bi_smooth_cmp, bi_smooth_teardown},
        {"gmm-sums", BO_SIMD | BO_OPENCL, "1e-9 of each sum's max", br_setup, br_sums_run,
         br_sums_cmp, br_teardown},
        {"k-products", BO_SIMD | BO_OPENCL, "1e-13 cpu, 1e-12 device, of max", br_setup,
         br_kmul_run, br_kmul_cmp, br_teardown},
        {"cpd-mstep", BO_SIMD, "the bits of the reference loops", bc_setup, bc_run, bc_cmp,
         br_teardown},
        {"gmm-cost-grad", BO_SIMD | BO_OPENCL, "cost 1e-9 rel, grad 1e-9 of max", br_setup,
         br_cost_run, br_cost_cmp, br_teardown},
        {"geodesic-fields", BO_SIMD | BO_OPENCL, "mean rel 1e-3 vs fast marching", bg_fields_setup,
         bg_run, bg_fields_cmp, bg_teardown},
        {"geodesic-tiles", BO_OPENCL, "mean rel 1e-3 vs fast marching", bg_tiles_setup, bg_run,
         bg_fields_cmp, bg_teardown},
        {"sweep-bits", BO_SIMD, "the bits of the scalar sweep", bg_bits_setup, bg_run, bg_bits_cmp,
         bg_teardown},
        {"tps-eval", BO_SIMD | BO_OPENCL, "1e-13 cpu, 1e-5 device, of max |W|", bt_setup, bt_run,
         bt_cmp, bt_teardown},
        {"tps-eval-fp32", BO_OPENCL, "1e-5 of max |W|", bt_setup_fp32, bt_run, bt_cmp, bt_teardown},
        {"render", BO_VULKAN, ">= 40 dB, shade 1e-3, outside exact", bi_render_setup, bi_render_run,
         bi_render_cmp, bi_render_teardown},
};
#define N_OPS (sizeof(ops) / sizeof(ops[0]))

static const struct bo_col cols[] = {
        {"sse2", RX_IMPL_CPU, RX_SIMD_SSE2},       {"avx2", RX_IMPL_CPU, RX_SIMD_AVX2},
        {"avx512", RX_IMPL_CPU, RX_SIMD_AVX512},   {"neon", RX_IMPL_CPU, RX_SIMD_NEON},
        {"opencl", RX_IMPL_OPENCL, RX_SIMD_COUNT}, {"vulkan", RX_IMPL_VULKAN, RX_SIMD_COUNT},
};
#define N_COLS (sizeof(cols) / sizeof(cols[0]))

enum { CELL_PASS, CELL_SKIP, CELL_FAIL };

struct cell {
	int state;
	char text[40];
};

/* Why col cannot run op here, or NULL when it can be tried. */
static const char *why_not(const struct bo_op *op, const struct bo_col *col)
{
	if (col->impl == RX_IMPL_CPU) {
		if (!(op->impls & BO_SIMD))
			return "no vector path (one C loop at every level)";
		if (!rx_simd_supported(col->simd))
			return "not on this CPU or build";
		return NULL;
	}
	if (col->impl == RX_IMPL_OPENCL && !(op->impls & BO_OPENCL))
		return "no OpenCL implementation of this op";
	if (col->impl == RX_IMPL_VULKAN && !(op->impls & BO_VULKAN))
		return "no Vulkan implementation of this op";
	return NULL;
}

static void run_cell(struct rx_ctx *ctx, const struct bo_op *op, void *st, const struct bo_col *col,
                     const struct bo_out *ref, struct cell *c)
{
	struct bo_out got = {0};
	const char *why = why_not(op, col);
	enum rx_status s;
	double t0;

	if (why) {
		fprintf(stderr, "SKIP %s %s: %s\n", op->name, col->name, why);
		c->state = CELL_SKIP;
		snprintf(c->text, sizeof(c->text), "skip");
		return;
	}
	RXT_OK(ctx, rx_ctx_set_simd(ctx, col->impl == RX_IMPL_CPU ? col->simd : rx_simd_best()));
	t0 = rx_now_ms();
	s = op->run(ctx, st, col, &got);
	if (col->impl != RX_IMPL_CPU && (s == RX_ERR_NO_DEVICE || s == RX_ERR_UNSUPPORTED)) {
		fprintf(stderr, "SKIP %s %s: %s\n", op->name, col->name, rx_ctx_errmsg(ctx));
		c->state = CELL_SKIP;
		snprintf(c->text, sizeof(c->text), "skip");
	} else if (s != RX_OK || got.n != ref->n) {
		RXT_CHECK(0, "%s %s: %s: %s", op->name, col->name, rx_status_str(s),
		          rx_ctx_errmsg(ctx));
		c->state = CELL_FAIL;
		snprintf(c->text, sizeof(c->text), "FAIL run");
	} else {
		char msg[32];
		int ok = op->cmp(st, col, ref, &got, msg, sizeof(msg));
		rxt_checks++;
		rxt_failures += !ok;
		fprintf(stderr, "%s %s %s: error %s (%s) %.0f ms\n", ok ? "PASS" : "FAIL", op->name,
		        col->name, msg, op->tol, rx_now_ms() - t0);
		c->state = ok ? CELL_PASS : CELL_FAIL;
		snprintf(c->text, sizeof(c->text), "%s %s", ok ? "ok" : "FAIL", msg);
	}
	free(got.v);
}

int main(void)
{
	static struct cell cells[N_OPS][N_COLS];
	struct rx_ctx *ctx = NULL;
	int ran_other = 0;

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	for (size_t o = 0; o < N_OPS; o++) {
		struct bo_out ref = {0};
		void *st = NULL;
		enum rx_status s = ops[o].setup(ctx, &st);

		RXT_CHECK(s == RX_OK, "%s: setup: %s", ops[o].name, rx_ctx_errmsg(ctx));
		if (s == RX_OK) {
			RXT_OK(ctx, rx_ctx_set_simd(ctx, RX_SIMD_SCALAR));
			s = ops[o].run(ctx, st, NULL, &ref);
			RXT_CHECK(s == RX_OK, "%s: reference: %s", ops[o].name, rx_ctx_errmsg(ctx));
		}
		for (size_t c = 0; c < N_COLS; c++) {
			if (s != RX_OK) {
				cells[o][c].state = CELL_FAIL;
				snprintf(cells[o][c].text, sizeof(cells[o][c].text), "FAIL ref");
				continue;
			}
			run_cell(ctx, &ops[o], st, &cols[c], &ref, &cells[o][c]);
			ran_other += cells[o][c].state != CELL_SKIP;
		}
		free(ref.v);
		if (st)
			ops[o].teardown(st);
	}
	{
		struct rx_vk *vk;
		if (rx_vk_get(ctx, &vk) == RX_OK)
			RXT_CHECK(rx_vk_validation_count(vk) == 0,
			          "vulkan validation messages: %lu", rx_vk_validation_count(vk));
	}
	fprintf(stderr, "\n%-16s", "op \\ impl");
	for (size_t c = 0; c < N_COLS; c++)
		fprintf(stderr, " %-18s", cols[c].name);
	fputc('\n', stderr);
	for (size_t o = 0; o < N_OPS; o++) {
		fprintf(stderr, "%-16s", ops[o].name);
		for (size_t c = 0; c < N_COLS; c++)
			fprintf(stderr, " %-18s", cells[o][c].text);
		fputc('\n', stderr);
	}
	fputc('\n', stderr);
	for (size_t o = 0; o < N_OPS; o++) {
		int k[3] = {0, 0, 0};
		for (size_t c = 0; c < N_COLS; c++)
			k[cells[o][c].state]++;
		fprintf(stderr, "%s: %d passed, %d skipped, %d failed (%s)\n", ops[o].name, k[0],
		        k[1], k[2], ops[o].tol);
	}
	rx_ctx_destroy(ctx);
	if (!rxt_failures && !ran_other)
		RXT_SKIP("nothing but the reference ran (see SKIP lines above)");
	return rxt_done();
}
