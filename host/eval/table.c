/* Pooling per-scene measurements into rows; the table and its JSON. */
#include <math.h>
#include <string.h>

#include "eval/table.h"

void rx_eval_row_init(struct rx_eval_row *r, const char *garment_type, const char *method)
{
	memset(r, 0, sizeof(*r));
	snprintf(r->garment_type, sizeof(r->garment_type), "%s", garment_type);
	snprintf(r->method, sizeof(r->method), "%s", method);
}

void rx_eval_row_add(struct rx_eval_row *r, const struct rx_eval_landmarks *lm, size_t n_landmarks,
                     size_t visible, double dense_mean, size_t dense_n, double inside,
                     double inside_raw)
{
	if (n_landmarks > RX_EVAL_CHART_LANDMARKS)
		n_landmarks = RX_EVAL_CHART_LANDMARKS;
	if (n_landmarks > r->n_landmarks)
		r->n_landmarks = n_landmarks;
	r->scenes++;
	r->lm_visible += visible;
	r->dense_sum += dense_mean * (double)dense_n;
	r->dense_n += dense_n;
	r->inside_sum += inside;
	r->inside_raw_sum += inside_raw;
	for (size_t i = 0; i < RX_LANDMARKS_MAX; i++) {
		double e = lm->err[i];
		if (isnan(e))
			continue;
		r->lm_n++;
		r->lm_sum += e;
		r->lm_sq_sum += e * e;
		if (i < RX_EVAL_CHART_LANDMARKS) {
			r->lm_err_sum[i] += e;
			r->lm_err_n[i]++;
		}
	}
}

double rx_eval_row_landmark_mean(const struct rx_eval_row *r)
{
	return r->lm_n ? r->lm_sum / (double)r->lm_n : NAN;
}

double rx_eval_row_landmark_mse(const struct rx_eval_row *r)
{
	return r->lm_n ? r->lm_sq_sum / (double)r->lm_n : NAN;
}

double rx_eval_row_dense(const struct rx_eval_row *r)
{
	return r->dense_n ? r->dense_sum / (double)r->dense_n : NAN;
}

double rx_eval_row_inside(const struct rx_eval_row *r)
{
	return r->scenes ? r->inside_sum / (double)r->scenes : NAN;
}

double rx_eval_row_inside_raw(const struct rx_eval_row *r)
{
	return r->scenes ? r->inside_raw_sum / (double)r->scenes : NAN;
}

double rx_eval_row_landmark(const struct rx_eval_row *r, size_t i)
{
	return i < RX_EVAL_CHART_LANDMARKS && r->lm_err_n[i]
	               ? r->lm_err_sum[i] / (double)r->lm_err_n[i]
	               : NAN;
}

size_t rx_eval_visible(const struct rx_garment *g, const struct rx_truth *t)
{
	size_t n = g->n_landmarks < t->n_landmarks ? g->n_landmarks : t->n_landmarks, v = 0;

	for (size_t i = 0; i < n; i++)
		v += t->landmarks[i][2] != 0;
	return v;
}

void rx_eval_table_print(FILE *f, const struct rx_eval_row *rows, size_t n)
{
	fprintf(f, "%-11s %-10s %6s %6s %11s %9s %10s %9s %7s %7s\n", "garment", "method", "scenes",
	        "failed", "landmarks", "mean px", "mse px^2", "dense px", "inside", "raw");
	for (size_t i = 0; i < n; i++) {
		const struct rx_eval_row *r = &rows[i];
		char lm[32];
		if (r->unavailable[0]) {
			fprintf(f, "%-11s %-10s not available: %s\n", r->garment_type, r->method,
			        r->unavailable);
			continue;
		}
		snprintf(lm, sizeof(lm), "%zu/%zu", r->lm_n, r->lm_visible);
		fprintf(f, "%-11s %-10s %6zu %6zu %11s %9.2f %10.1f %9.2f %7.4f %7.4f\n",
		        r->garment_type, r->method, r->scenes, r->failed, lm,
		        rx_eval_row_landmark_mean(r), rx_eval_row_landmark_mse(r),
		        rx_eval_row_dense(r), rx_eval_row_inside(r), rx_eval_row_inside_raw(r));
	}
}

/* A number, or null where it is not one (cJSON would print NaN as null
 * anyway; this says so on purpose). */
static void add_num(cJSON *o, const char *key, double v)
{
	if (isfinite(v))
		cJSON_AddNumberToObject(o, key, v);
	else
		cJSON_AddNullToObject(o, key);
}

cJSON *rx_eval_table_json(const struct rx_eval_row *rows, size_t n)
{
	cJSON *root = cJSON_CreateObject(), *res, *skip;

	if (!root || !(res = cJSON_AddArrayToObject(root, "results")) ||
	    !(skip = cJSON_AddArrayToObject(root, "skipped")))
		goto fail;
	for (size_t i = 0; i < n; i++) {
		const struct rx_eval_row *r = &rows[i];
		cJSON *o = cJSON_CreateObject(), *pl;
		int seen = 0;
		if (!o)
			goto fail;
		if (r->unavailable[0]) {
			for (size_t k = 0; k < i; k++)
				seen |= !strcmp(rows[k].method, r->method) &&
				        rows[k].unavailable[0];
			if (seen) {
				cJSON_Delete(o);
				continue;
			}
			cJSON_AddItemToArray(skip, o);
			cJSON_AddStringToObject(o, "method", r->method);
			cJSON_AddStringToObject(o, "reason", r->unavailable);
			continue;
		}
		cJSON_AddItemToArray(res, o);
		cJSON_AddStringToObject(o, "garment_type", r->garment_type);
		cJSON_AddStringToObject(o, "method", r->method);
		cJSON_AddNumberToObject(o, "scenes", (double)r->scenes);
		add_num(o, "landmark_mean_px", rx_eval_row_landmark_mean(r));
		add_num(o, "landmark_mse_px2", rx_eval_row_landmark_mse(r));
		add_num(o, "dense_err_px", rx_eval_row_dense(r));
		cJSON_AddNumberToObject(o, "failed", (double)r->failed);
		cJSON_AddNumberToObject(o, "landmarks", (double)r->lm_n);
		cJSON_AddNumberToObject(o, "landmarks_visible", (double)r->lm_visible);
		add_num(o, "inside_fraction", rx_eval_row_inside(r));
		add_num(o, "inside_raw", rx_eval_row_inside_raw(r));
		if (!(pl = cJSON_AddArrayToObject(o, "per_landmark_px")))
			goto fail;
		for (size_t k = 0; k < r->n_landmarks; k++) {
			double v = rx_eval_row_landmark(r, k);
			cJSON_AddItemToArray(pl, isfinite(v) ? cJSON_CreateNumber(v)
			                                     : cJSON_CreateNull());
		}
	}
	return root;
fail:
	cJSON_Delete(root);
	return NULL;
}
