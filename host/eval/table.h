/*
 * The evaluation over many scenes, as the paper's Table 2 and Figure 9 c/d
 * report it: per garment type and method, errors pooled over the scenes
 * (retex eval; docs/eval.md says what each number means).
 */
#ifndef RX_EVAL_TABLE_H
#define RX_EVAL_TABLE_H

#include <stdio.h>

#include <cjson/cJSON.h>

#include "eval/eval.h"

#define RX_EVAL_CHART_LANDMARKS 64 /* per-landmark means kept (the chart's limit) */
#define RX_EVAL_CHART_WIDTH     960
#define RX_EVAL_CHART_PANEL_H   400 /* one panel per garment type, stacked */

/* One row: a garment type and a method. Plain data: zero-initialise, name
 * it with rx_eval_row_init, then add scenes. */
struct rx_eval_row {
	char garment_type[32], method[32];
	size_t scenes;     /* scenes measured */
	size_t failed;     /* scenes where the method (or the scene's part) failed */
	size_t lm_n;       /* landmarks measured: visible and reached by the mapping */
	size_t lm_visible; /* landmarks visible in the truth */
	double lm_sum, lm_sq_sum;
	double dense_sum;      /* per-pixel errors summed (photo px) */
	size_t dense_n;        /* pixels both the mapping and the truth cover */
	double inside_sum;     /* per-scene shares of mapped pixels inside the flat mask */
	double inside_raw_sum; /* the same before the splines' projection (map.h) */
	size_t n_landmarks;    /* the most landmarks a garment had (capped) */
	double lm_err_sum[RX_EVAL_CHART_LANDMARKS];
	size_t lm_err_n[RX_EVAL_CHART_LANDMARKS];
	char unavailable[256]; /* non-empty: the method could not run at all, and why */
};

void rx_eval_row_init(struct rx_eval_row *r, const char *garment_type, const char *method);
/* Adds one scene's measurement: landmarks (lm) of a garment with
 * n_landmarks of them, visible of them in the truth, the dense mean over
 * dense_n pixels, the inside share delivered and before any projection. */
void rx_eval_row_add(struct rx_eval_row *r, const struct rx_eval_landmarks *lm, size_t n_landmarks,
                     size_t visible, double dense_mean, size_t dense_n, double inside,
                     double inside_raw);

/* Pooled means; NAN where nothing was measured. */
double rx_eval_row_landmark_mean(const struct rx_eval_row *r);      /* px, over all landmarks */
double rx_eval_row_landmark_mse(const struct rx_eval_row *r);       /* px², over all landmarks */
double rx_eval_row_dense(const struct rx_eval_row *r);              /* photo px, over all pixels */
double rx_eval_row_inside(const struct rx_eval_row *r);             /* mean over scenes */
double rx_eval_row_inside_raw(const struct rx_eval_row *r);         /* mean over scenes */
double rx_eval_row_landmark(const struct rx_eval_row *r, size_t i); /* landmark i over scenes */

/* Landmarks of the truth that are visible (and exist on the garment). */
size_t rx_eval_visible(const struct rx_garment *g, const struct rx_truth *t);

/* Prints the table, one line per row. */
void rx_eval_table_print(FILE *f, const struct rx_eval_row *rows, size_t n);
/* {"results": [{"garment_type", "method", "scenes", "landmark_mean_px",
 * "landmark_mse_px2", "dense_err_px", "failed", "landmarks",
 * "landmarks_visible", "inside_fraction", "inside_raw", "per_landmark_px": [...]}],
 * "skipped": [{"method", "reason"}]}: rows that ran are results (values
 * null where nothing was measured), unavailable methods are skipped (once
 * each). NULL when out of memory; caller cJSON_Deletes. */
cJSON *rx_eval_table_json(const struct rx_eval_row *rows, size_t n);

/* Figure 9 c/d: per-landmark mean error, one bar per method, one panel per
 * garment type (in the order rows name them); unavailable rows left out.
 * *out: RGB U8, RX_EVAL_CHART_WIDTH × RX_EVAL_CHART_PANEL_H × types,
 * allocated (rx_image_free). */
enum rx_status rx_eval_chart(struct rx_ctx *ctx, const struct rx_eval_row *rows, size_t n,
                             struct rx_image *out);
/* The chart as a PNG at path, written atomically (rx_fs_write); the folder
 * it is in is made if missing. */
enum rx_status rx_eval_chart_write(struct rx_ctx *ctx, const char *path,
                                   const struct rx_eval_row *rows, size_t n);

#endif
