#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "io/bundle.h"
#include "io/json.h"
#include "io/landmarks.h"

enum rx_status rx_landmarks_read(struct rx_ctx *ctx, const char *file, const cJSON *root,
                                 int required, int dim, double **out, size_t *n)
{
	const cJSON *arr, *it;
	enum rx_status st;
	double *pts = NULL;
	size_t i = 0;
	int count;

	*out = NULL;
	*n = 0;
	st = rx_json_get(ctx, file, root, NULL, "landmarks", cJSON_Array, required, &arr);
	if (st != RX_OK || !arr)
		return st;
	count = cJSON_GetArraySize(arr);
	if (count > RX_LANDMARKS_MAX)
		return rx_error(ctx, RX_ERR_LIMIT, "%s: landmarks: %d points, at most %d", file,
		                count, RX_LANDMARKS_MAX);
	if (count == 0)
		return RX_OK;
	pts = rx_alloc_array((size_t)count * (size_t)dim, sizeof(double));
	if (!pts)
		return rx_error(ctx, RX_ERR_NOMEM, "%s: landmarks: out of memory", file);
	cJSON_ArrayForEach(it, arr)
	{
		char field[32];
		double *p = pts + i * (size_t)dim;
		snprintf(field, sizeof(field), "landmarks[%zu]", i);
		st = rx_json_vec(ctx, file, field, it, dim, p);
		if (st != RX_OK)
			goto fail;
		if (dim == 3 && p[2] != 0 && p[2] != 1) {
			st = rx_error(ctx, RX_ERR_FORMAT, "%s: %s: visible %g: must be 0 or 1",
			              file, field, p[2]);
			goto fail;
		}
		i++;
	}
	*out = pts;
	*n = i;
	return RX_OK;
fail:
	free(pts);
	return st;
}

enum rx_status rx_landmarks_check(struct rx_ctx *ctx, const char *what, const double *pts, size_t n,
                                  int dim)
{
	if (n > RX_LANDMARKS_MAX)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: %zu landmarks, at most %d", what, n,
		                RX_LANDMARKS_MAX);
	if (n && !pts)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "%s: %zu landmarks but no array", what, n);
	for (size_t i = 0; i < n; i++) {
		const double *p = pts + i * (size_t)dim;
		for (int k = 0; k < dim; k++)
			if (!isfinite(p[k]))
				return rx_error(ctx, RX_ERR_INVALID_ARG,
				                "%s: landmark %zu is not finite", what, i);
		if (dim == 3 && p[2] != 0 && p[2] != 1)
			return rx_error(ctx, RX_ERR_INVALID_ARG,
			                "%s: landmark %zu: visible %g, must be 0 or 1", what, i,
			                p[2]);
	}
	return RX_OK;
}

int rx_landmarks_add(cJSON *obj, const double *pts, size_t n, int dim)
{
	cJSON *arr = cJSON_AddArrayToObject(obj, "landmarks");

	if (!arr)
		return 0;
	for (size_t i = 0; i < n; i++) {
		cJSON *pt = cJSON_CreateArray();
		if (!rx_json_add_to_array(arr, pt))
			return 0;
		for (int k = 0; k < dim; k++)
			if (!rx_json_add_to_array(pt, rx_json_double(pts[i * (size_t)dim + k])))
				return 0;
	}
	return 1;
}
