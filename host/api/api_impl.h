/* The public handles' insides, for host/api only (include/retex.h). */
#ifndef RX_API_IMPL_H
#define RX_API_IMPL_H

#include "io/bundle.h"
#include "pipeline/pipeline.h"

struct rx_capture {
	struct rx_scene s;
};

struct rx_item {
	struct rx_garment g;
	struct rx_map_garment *part; /* rx_item_prepare's; g.prepared points here */
};

/* The pipeline options of engine options (errors on ctx). */
enum rx_status rx_api_pipeline_opts(struct rx_ctx *ctx, const struct rx_engine_opts *eo,
                                    struct rx_pipeline_opts *po);

#endif
