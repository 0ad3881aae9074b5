/* retex bench synth: time to generate one scene in memory, per garment
 * type, and to write it as bundles. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bench/bench.h"
#include "core/fs.h"
#include "synth/synth.h"

struct synth_case {
	struct rx_ctx *ctx;
	struct rx_synth_params p;
	struct rx_synth_out out;
	const char *dir; /* set: also write the bundles there */
};

static enum rx_status run_synth(void *arg)
{
	struct synth_case *c = arg;
	enum rx_status st;

	rx_synth_free(&c->out);
	st = rx_synth_generate(c->ctx, &c->p, &c->out);
	if (st == RX_OK && c->dir)
		st = rx_synth_write(c->ctx, c->dir, &c->out);
	return st;
}

enum rx_status rx_bench_synth(struct rx_bench *b)
{
	static const enum rx_garment_type types[] = {RX_GARMENT_TSHIRT, RX_GARMENT_LONGSLEEVE,
	                                             RX_GARMENT_PANTS};
	struct rx_ctx *ctx = rx_bench_ctx(b);
	char tmp[] = "/tmp/retex-bench-synth.XXXXXX";
	enum rx_status st = RX_OK;

	if (!mkdtemp(tmp))
		return rx_error(ctx, RX_ERR_IO, "bench synth: cannot create a temporary folder");
	for (size_t t = 0; t < sizeof(types) / sizeof(types[0]) && st == RX_OK; t++) {
		for (int write = 0; write < 2 && st == RX_OK; write++) {
			struct synth_case c;
			struct rx_bench_result r;
			size_t garment_px = 0;
			memset(&c, 0, sizeof(c));
			memset(&r, 0, sizeof(r));
			c.ctx = ctx;
			rx_synth_defaults(&c.p, types[t], 1);
			c.dir = write ? tmp : NULL;
			snprintf(r.case_name, sizeof(r.case_name), "%s",
			         rx_garment_type_name(types[t]));
			snprintf(r.impl, sizeof(r.impl), "%s", write ? "cpu+write" : "cpu");
			st = rx_bench_time(b, run_synth, &c, &r);
			if (st == RX_OK && r.runs) {
				const struct rx_image *m = &c.out.scene.mask;
				for (size_t i = 0; i < (size_t)m->width * m->height; i++)
					garment_px += ((const uint8_t *)m->data)[i] != 0;
				rx_bench_metric(&r, "width", m->width);
				rx_bench_metric(&r, "height", m->height);
				rx_bench_metric(&r, "garment_pixels", (double)garment_px);
				rx_bench_metric(&r, "supersample", c.p.supersample);
				st = rx_bench_add(b, &r);
			}
			rx_synth_free(&c.out);
		}
	}
	rx_fs_remove_tree(NULL, tmp);
	return st;
}
