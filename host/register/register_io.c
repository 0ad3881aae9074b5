/* Contour files in and correspondence files out for `retex register`
 * (register.h), and arc-length resampling of a closed contour. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/json.h"
#include "register/register.h"

enum rx_status rx_register_load_contour(struct rx_ctx *ctx, const char *path, double (**pts)[2],
                                        size_t *n)
{
	cJSON *root = NULL;
	const cJSON *arr = NULL, *item;
	double(*p)[2] = NULL;
	size_t k = 0, count;
	enum rx_status st;

	*pts = NULL;
	*n = 0;
	if ((st = rx_json_load(ctx, path, &root)) != RX_OK)
		goto done;
	if ((st = rx_json_get(ctx, path, root, NULL, "points", cJSON_Array, 1, &arr)) != RX_OK)
		goto done;
	count = (size_t)cJSON_GetArraySize(arr);
	if (count > RX_REGISTER_MAX_CONTOUR) {
		st = rx_error(ctx, RX_ERR_LIMIT, "%s: points: %zu points, at most %d", path, count,
		              RX_REGISTER_MAX_CONTOUR);
		goto done;
	}
	p = rx_alloc_array(count ? count : 1, sizeof(*p));
	if (!p) {
		st = rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory", path);
		goto done;
	}
	cJSON_ArrayForEach(item, arr)
	{
		char field[48];
		snprintf(field, sizeof(field), "points[%zu]", k);
		if ((st = rx_json_vec(ctx, path, field, item, 2, p[k])) != RX_OK)
			goto done;
		k++;
	}
	*pts = p;
	*n = k;
	p = NULL;
done:
	free(p);
	cJSON_Delete(root);
	return st;
}

/* [[x, y], ...] as a JSON array; NULL on allocation failure. */
static cJSON *points_json(const double (*p)[2], size_t n)
{
	cJSON *arr = cJSON_CreateArray();

	for (size_t i = 0; arr && i < n; i++) {
		cJSON *xy = cJSON_CreateArray();
		if (!rx_json_add_to_array(arr, xy) ||
		    !rx_json_add_to_array(xy, rx_json_double(p[i][0])) ||
		    !rx_json_add_to_array(xy, rx_json_double(p[i][1]))) {
			cJSON_Delete(arr);
			return NULL;
		}
	}
	return arr;
}

enum rx_status rx_register_save_correspondences(struct rx_ctx *ctx, const char *path,
                                                const double (*scene)[2],
                                                const double (*garment)[2], size_t k)
{
	cJSON *root = cJSON_CreateObject();
	enum rx_status st;

	if (!root || !rx_json_add(root, "scene", points_json(scene, k)) ||
	    !rx_json_add(root, "garment", points_json(garment, k))) {
		cJSON_Delete(root);
		return rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory", path);
	}
	st = rx_json_save(ctx, path, root);
	cJSON_Delete(root);
	return st;
}
