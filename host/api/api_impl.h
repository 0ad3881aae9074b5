/* The public handles' insides, for host/api only (include/retex.h). */
#ifndef RX_API_IMPL_H
#define RX_API_IMPL_H

#include "io/bundle.h"

struct rx_capture {
	struct rx_scene s;
};

struct rx_item {
	struct rx_garment g;
};

#endif
