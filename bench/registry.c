/* Every `retex bench STAGE`; one line per benchmark file. */
#include "bench/bench.h"

enum rx_status rx_bench_synth(struct rx_bench *b);
enum rx_status rx_bench_segment(struct rx_bench *b);

const struct rx_bench_def rx_bench_defs[] = {
	{"synth", "generate one scene (cases tshirt, longsleeve, pants)", rx_bench_synth},
	{"segment", "GrabCut masks and contours (cases scene, scene-nojoints, garment, contour)",
	 rx_bench_segment},
	{0, 0, 0},
};
