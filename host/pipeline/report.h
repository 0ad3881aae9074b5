/*
 * The report of one garment's try-on, as `retex run` writes it in
 * report.json's garment entries and the public API returns it
 * (rx_result_report): one builder for both.
 */
#ifndef RX_PIPELINE_REPORT_H
#define RX_PIPELINE_REPORT_H

#include <cjson/cJSON.h>

#include "pipeline/tryon.h"

/* Adds stages_ms, correspondences (and the spline's tps_condition and
 * register_cost), mapped_inside_garment and shading to gj, and appends the
 * garment's warnings to warn. Nodes are added unchecked: the caller checks
 * rx_json_alloc_failures (core/rx.h). Returns the share mapped inside. */
double rx_report_garment(cJSON *gj, cJSON *warn, const struct rx_tryon *t);

#endif
