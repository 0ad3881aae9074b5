/* One garment's report (report.h). */
#include "eval/eval.h"
#include "pipeline/report.h"

double rx_report_garment(cJSON *gj, cJSON *warn, const struct rx_tryon *t)
{
	double inside = rx_eval_inside(&t->map.mapping, rx_map_garment_mask(t->mg));
	int ir = t->info.shading == RX_RENDER_SHADE_IR;
	cJSON *times = cJSON_AddObjectToObject(gj, "stages_ms");

	for (int i = 0; i < RX_TRYON_N_STAGES; i++)
		cJSON_AddNumberToObject(times, rx_tryon_stage_names[i], t->stages_ms[i]);
	cJSON_AddNumberToObject(gj, "correspondences", (double)t->map.n_corr);
	if (t->map.n_corr) { /* the spline's; a baseline has neither */
		cJSON_AddNumberToObject(gj, "tps_condition", t->map.tps.cond);
		cJSON_AddNumberToObject(gj, "register_cost", t->map.reg.final_cost);
	}
	cJSON_AddNumberToObject(gj, "mapped_inside_garment", inside);
	cJSON_AddStringToObject(gj, "shading", ir ? "ir" : "lambert");
	/* "prepared": the garment's part came made (segment_garment skipped). */
	cJSON_AddStringToObject(gj, "garment_part", t->mg_borrowed ? "prepared" : "made");
	if (!ir)
		cJSON_AddItemToArray(warn,
		                     cJSON_CreateString("no usable IR: shaded from depth normals"));
	if (inside < 0.95)
		cJSON_AddItemToArray(warn, cJSON_CreateString("more than 5% of the garment maps "
		                                              "outside the flat garment"));
	return inside;
}
