/* Every `retex bench STAGE`; one line per benchmark file. */
#include "bench/bench.h"

enum rx_status rx_bench_synth(struct rx_bench *b);
enum rx_status rx_bench_segment(struct rx_bench *b);
enum rx_status rx_bench_register(struct rx_bench *b);
enum rx_status rx_bench_geodesic(struct rx_bench *b);
enum rx_status rx_bench_tps(struct rx_bench *b);
enum rx_status rx_bench_render(struct rx_bench *b);
enum rx_status rx_bench_pipeline(struct rx_bench *b);
enum rx_status rx_bench_simd(struct rx_bench *b);

const struct rx_bench_def rx_bench_defs[] = {
        {"synth", "generate one scene (cases tshirt, longsleeve, pants)", rx_bench_synth},
        {"segment", "GrabCut masks and contours (cases scene, scene-nojoints, garment, contour)",
         rx_bench_segment},
        {"register", "contour registration, default schedule (case warp400)", rx_bench_register},
        {"geodesic", "geodesic fields: accuracy, tshirt-120, mesh631k-1 (cpu-fmm, opencl)",
         rx_bench_geodesic},
        {"tps", "solve + evaluate a spline, n 120, N 15000 (case tshirt-120)", rx_bench_tps},
        {"render", "shade, raster and composite one 512x424 frame (case frame512)",
         rx_bench_render},
        {"pipeline", "end to end without GrabCut: one 512x424 frame, one scene x 20 garments",
         rx_bench_pipeline},
        {"simd", "each vector kernel at every SIMD level this CPU has, beside scalar (1 thread)",
         rx_bench_simd},
        {0, 0, 0},
};
