/*
 * retex: garment retexturing. This header is the whole public API: an
 * embedder includes it alone and links libretex (pkg-config retex, or CMake
 * find_package(retex) and target retex::retex). Nothing here names an
 * OpenCL, Vulkan, OpenCV or cJSON type.
 *
 * The flow: a context; a capture (the scene: colour, depth and optionally
 * IR, mask, intrinsics and joints, from a bundle folder, from files or from
 * encoded bytes in memory); items (garments: a bundle folder, or a photo
 * plus its type); an engine (the warm state: devices opened, kernels built,
 * the renderer made) that tries one capture with one or many items; results
 * (pixels, PNG bytes, a JSON report).
 *
 * Conventions:
 *  - every fallible call returns enum rx_status: RX_OK (0) or a negative
 *    error; the context then holds a one-line message (rx_ctx_errmsg) and the
 *    place in the source that raised it (rx_ctx_errplace). The library never
 *    prints, exits or aborts, and frees everything it made on every error;
 *  - handles are opaque; each *_create / *_load / *_from_* has its
 *    *_destroy (NULL is fine). Outputs are set to NULL on error;
 *  - buffers a call returns are owned as its comment says; rx_free frees
 *    those the caller owns.
 *
 * Threads (which calls may run concurrently):
 *  - a context is used by one thread at a time; different contexts run
 *    concurrently. Every handle is made on a context and reports its errors
 *    there; destroy it before its context;
 *  - captures and items are immutable once made: any number of engines on
 *    any threads may read the same one at once (their context's rule
 *    applies only while they are being made or destroyed);
 *  - an engine runs one try-on at a time (its context's thread); for
 *    concurrent try-ons make one context and one engine per worker thread;
 *  - results are plain data: read from any thread, destroyed once.
 *
 * Process-wide state: rx_ctx_create installs retex's allocator as cJSON's
 * (the same every time; it only counts failures) and, where the BLAS is
 * OpenBLAS, sets its thread count to 1 (retex splits its own work; OpenBLAS's
 * threads only spin against it). Work split over the CPUs runs on helper
 * threads that retex starts on first use and keeps for the process (at most
 * 64, idle between frames; a fork() child starts its own): a program must
 * not unload the library while they exist. Devices are picked by
 * RETEX_CL_DEVICE and RETEX_VK_DEVICE (an index of rx_device_list or a
 * substring of the name).
 * The allocator is the program's: under glibc's defaults a frame's large
 * buffers go back to the kernel when freed and are faulted in again by the
 * next (~4 000 page faults a frame, 8-10 % of it); a program that tries on
 * many frames should keep them, as retex's own does (mallopt M_MMAP_THRESHOLD
 * 32 MiB, M_TRIM_THRESHOLD 128 MiB; a server also M_ARENA_MAX: its try-ons
 * at once, and one).
 */
#ifndef RETEX_H
#define RETEX_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The library's exported symbols; everything else in it is hidden. */
#if defined(__GNUC__) || defined(__clang__)
#define RX_API __attribute__((visibility("default")))
#else
#define RX_API
#endif

#define RETEX_VERSION_MAJOR 0
#define RETEX_VERSION_MINOR 1
#define RETEX_VERSION_PATCH 0
/* "0.1.0": the library's version (may differ from the header's above). */
RX_API const char *rx_version(void);

enum rx_status {
	RX_OK = 0,
	RX_ERR_INVALID_ARG = -1,      /* caller passed something meaningless */
	RX_ERR_NOMEM = -2,            /* allocation failed */
	RX_ERR_IO = -3,               /* a file could not be read or written */
	RX_ERR_FORMAT = -4,           /* an input file is malformed or inconsistent */
	RX_ERR_LIMIT = -5,            /* an input is beyond a documented limit */
	RX_ERR_UNSUPPORTED = -6,      /* valid, but not something retex handles */
	RX_ERR_NO_DEVICE = -7,        /* no OpenCL / Vulkan device matches */
	RX_ERR_OPENCL = -8,           /* an OpenCL call failed */
	RX_ERR_VULKAN = -9,           /* a Vulkan call failed */
	RX_ERR_NOT_CONVERGED = -10,   /* an iterative solver hit its cap */
	RX_ERR_SINGULAR = -11,        /* a linear system has no unique solution */
	RX_ERR_NOT_IMPLEMENTED = -12, /* a stage that is not there yet */
	RX_ERR_INTERNAL = -13,        /* a bug in retex */
};

/* Static string for a status ("RX_ERR_IO: input/output error"). */
RX_API const char *rx_status_str(enum rx_status st);

/* Which implementation of a device stage to use. */
enum rx_impl {
	RX_IMPL_CPU = 0, /* the C reference */
	RX_IMPL_OPENCL,
	RX_IMPL_VULKAN,
};
RX_API const char *rx_impl_name(enum rx_impl impl); /* "cpu", "opencl", "vulkan" */

/* Frees a buffer this API handed to the caller (rx_result_png). */
RX_API void rx_free(void *p);

/* ---- context ---------------------------------------------------------- */

struct rx_ctx; /* opaque: the last error, lazily opened devices */

/* Reads RETEX_SIMD once (scalar, sse2, avx2, avx512, neon; unset: the
 * widest this CPU runs): an unknown level is RX_ERR_INVALID_ARG, one this
 * CPU lacks RX_ERR_UNSUPPORTED, and no context is made. */
RX_API enum rx_status rx_ctx_create(struct rx_ctx **out);
RX_API void rx_ctx_destroy(struct rx_ctx *ctx); /* NULL is fine */

/* Last error message; "" when none. Owned by ctx, valid until the next call. */
RX_API const char *rx_ctx_errmsg(const struct rx_ctx *ctx);
/* Source place (file:line) of the last error; "" when none. */
RX_API const char *rx_ctx_errplace(const struct rx_ctx *ctx);
/* Status of the last error (RX_OK when none). */
RX_API enum rx_status rx_ctx_errstatus(const struct rx_ctx *ctx);
RX_API void rx_ctx_clear_error(struct rx_ctx *ctx);
/* The threads a stage may split its work over under ctx: n >= 1, or 0 (the
 * default) for the online CPUs. A caller that runs several contexts at once
 * gives each its share. Results never depend on it. rx_ctx_threads: the
 * number in effect (>= 1). */
RX_API int rx_ctx_set_threads(struct rx_ctx *ctx, int n); /* returns the setting it replaced */
RX_API int rx_ctx_threads(const struct rx_ctx *ctx);
/* The vector width the context's kernels run at, by name as RETEX_SIMD
 * takes it. Every level gives the same results within each kernel's stated
 * tolerance (docs/architecture.md); the choice is only about speed. An
 * unknown name: RX_ERR_INVALID_ARG; a level this CPU lacks:
 * RX_ERR_UNSUPPORTED; the setting is then unchanged. Contexts a try-on
 * makes for its workers take this level. */
RX_API enum rx_status rx_ctx_set_simd_name(struct rx_ctx *ctx, const char *level);
RX_API const char *rx_ctx_simd_name(const struct rx_ctx *ctx); /* "avx2", ... (static) */

/* ---- devices ------------------------------------------------------------ */

struct rx_device_info {
	enum rx_impl impl; /* RX_IMPL_OPENCL or RX_IMPL_VULKAN */
	int index;         /* the value RETEX_CL_DEVICE / RETEX_VK_DEVICE takes */
	char name[256];    /* OpenCL: "platform: device" */
	int is_gpu, is_cpu;
};
/* The devices of impl (OpenCL or Vulkan): at most max into out, *n the
 * total. None is RX_ERR_NO_DEVICE (with a message saying why). */
RX_API enum rx_status rx_device_list(struct rx_ctx *ctx, enum rx_impl impl,
                                     struct rx_device_info *out, size_t max, size_t *n);

/* ---- inputs ------------------------------------------------------------- */

/* An encoded image (PNG or JPEG) either in a file (path) or in memory
 * (data, size; borrowed for the call only). Neither: not given. */
struct rx_blob {
	const char *path;
	const void *data;
	size_t size;
};

/* A capture from images. color: 8-bit gray, RGB or RGBA (made RGB); depth:
 * 16-bit one-channel PNG of the colour's size, 0 = no reading (an 8-bit
 * depth is refused); ir: optional 16-bit, same size; mask: optional 8-bit,
 * same size, non-zero = garment. */
struct rx_capture_desc {
	struct rx_blob color, depth, ir, mask;
	/* Pinhole intrinsics of the depth camera, pixels. has_intrinsics 0: only
	 * a 512x424 depth (Kinect v2) may leave them out (nominal values). */
	int has_intrinsics;
	double fx, fy, cx, cy;
	double depth_unit_m; /* metres per depth step; 0: 0.001 (millimetres) */
	/* Optional: a JSON object as scene.json's "joints" ({"SpineBase":
	 * [x, y], ...}, depth pixels); NULL or "" when none. */
	const char *joints_json;
};

struct rx_capture; /* opaque, immutable: one RGB-D scene */

/* A scene bundle folder (docs/formats.md). */
RX_API enum rx_status rx_capture_load(struct rx_ctx *ctx, const char *dir, struct rx_capture **out);
/* From images (files or bytes; each member of d as documented above). */
RX_API enum rx_status rx_capture_create(struct rx_ctx *ctx, const struct rx_capture_desc *d,
                                        struct rx_capture **out);
RX_API void rx_capture_destroy(struct rx_capture *c); /* NULL is fine */
RX_API void rx_capture_size(const struct rx_capture *c, int *width, int *height);

struct rx_item; /* opaque, immutable: one garment */

/* A garment bundle folder (docs/formats.md). */
RX_API enum rx_status rx_item_load(struct rx_ctx *ctx, const char *dir, struct rx_item **out);
/* A flat photo (8-bit gray, RGB or RGBA) of a garment of type ("tshirt",
 * "longsleeve", "pants") with an optional 8-bit mask of its size (mask NULL
 * or empty: segmented by GrabCut). */
RX_API enum rx_status rx_item_from_photo(struct rx_ctx *ctx, const struct rx_blob *photo,
                                         const char *type, const struct rx_blob *mask,
                                         struct rx_item **out);
RX_API void rx_item_destroy(struct rx_item *it);           /* NULL is fine */
RX_API const char *rx_item_type(const struct rx_item *it); /* "tshirt", ... (owned by it) */

/* ---- try-on ------------------------------------------------------------- */

struct rx_engine_opts {
	enum rx_impl compute; /* geodesic fields and spline: RX_IMPL_CPU or RX_IMPL_OPENCL */
	enum rx_impl render;  /* RX_IMPL_VULKAN or RX_IMPL_CPU, when render_auto is 0 */
	int render_fallback;  /* 1 (default): no Vulkan device -> CPU render, a warning */
	int render_auto;      /* 1 (default): Vulkan only on a GPU, else the CPU raster,
	                         the faster there (render ignored); 0: render as given */
	const char *method;   /* "default" (the most accurate measured, docs/eval.md; now
	                         "isometric"), "geodesic" (the paper's GM-TPS), "euclidean",
	                         "region", "isometric", "cpd", "nricp" */
	double lambda_rel;    /* spline regulariser, relative (2: docs/tps.md) */
	int segment;          /* 1: GrabCut even where a mask is given (0) */
	int workers;          /* garments side by side on CPU compute: 0 = one per thread */
};
RX_API void rx_engine_defaults(struct rx_engine_opts *o);

struct rx_engine; /* opaque: devices, kernels, renderer, try-on pool */

/* Opens the devices o asks for and makes the renderer (o NULL: defaults).
 * Bound to ctx: its runs report there and use ctx's threads. */
RX_API enum rx_status rx_engine_create(struct rx_ctx *ctx, const struct rx_engine_opts *o,
                                       struct rx_engine **out);
RX_API void rx_engine_destroy(struct rx_engine *e); /* NULL is fine */
/* The renderer's fallback warning, "" when none (owned by e). */
RX_API const char *rx_engine_warning(const struct rx_engine *e);

/* Makes the item's own part now (its mask: given, or GrabCut on a photo;
 * its contours; its nearest-pixel table), with the options of the engines
 * that will try it on (o NULL: defaults; an engine with other options must
 * not be given it). Try-ons then skip that work (their report says
 * "garment_part": "prepared"); the results are the same bits. Not while
 * the item is in use: prepare first, then share. */
RX_API enum rx_status rx_item_prepare(struct rx_ctx *ctx, struct rx_item *it,
                                      const struct rx_engine_opts *o);
/* Bytes the item holds (photo, mask, prepared part): for a cache's budget. */
RX_API size_t rx_item_bytes(const struct rx_item *it);

struct rx_result; /* opaque: one garment's retextured frame and report */

/* Tries capture c with items[0 .. n-1] (1 <= n <= 256): out[k] is item k's
 * result (the caller destroys each). The capture's part is made once for all
 * n; the engine schedules the garments (side by side where that pays; the
 * bits never depend on it). On error every out[k] is NULL and the message
 * names the item (its index) whose part failed. */
RX_API enum rx_status rx_engine_tryon(struct rx_engine *e, const struct rx_capture *c,
                                      const struct rx_item *const *items, size_t n,
                                      struct rx_result **out);
RX_API void rx_result_destroy(struct rx_result *r); /* NULL is fine */

/* The retextured frame: RGB, 8 bits a channel, rows top-down, width*3 bytes
 * a row (owned by r). */
RX_API const uint8_t *rx_result_pixels(const struct rx_result *r, int *width, int *height);
/* The frame as PNG bytes (the same bytes `retex run` writes to
 * retextured.png): *data allocated, free with rx_free. Errors on ctx. */
RX_API enum rx_status rx_result_png(struct rx_ctx *ctx, const struct rx_result *r, void **data,
                                    size_t *size);
/* The garment's report as JSON text (stages_ms, correspondences, shading,
 * warnings, as in report.json's garment entries; owned by r). */
RX_API const char *rx_result_report(const struct rx_result *r);

#ifdef __cplusplus
}
#endif

#endif
