/* Every `retex bench STAGE`; one line per benchmark file. */
#include "bench/bench.h"

enum rx_status rx_bench_synth(struct rx_bench *b);
enum rx_status rx_bench_tps(struct rx_bench *b);

const struct rx_bench_def rx_bench_defs[] = {
	{"synth", "generate one scene (cases tshirt, longsleeve, pants)", rx_bench_synth},
	{"tps", "solve + evaluate a spline, n 120, N 15000 (case tshirt-120)", rx_bench_tps},
	{0, 0, 0},
};
