/* retex geodesic: distance fields on any triangle mesh file. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "core/registry.h"
#include "geodesic/geodesic.h"

void rx_usage_geodesic(void)
{
	printf("usage: retex geodesic --mesh FILE.ply|FILE.obj --source I [--source J ...] "
	       "[options]\n"
	       "\n"
	       "Prints the geodesic distance from each source vertex to every vertex: one line\n"
	       "per vertex, one column per source, 'inf' where a vertex is not reachable (another\n"
	       "component). A summary goes to stderr.\n"
	       "\n"
	       "options:\n"
	       "  --impl NAME         cpu: fast marching (default); cpu-sweep, opencl,\n"
	       "                      opencl-tiles: the batched solvers (retex devices lists "
	       "them)\n"
	       "  --dijkstra          shortest paths along edges instead (one source)\n"
	       "  -o FILE             write the table to FILE instead of stdout\n");
}

static int print_table(FILE *f, const float *d, uint32_t nv, size_t n)
{
	for (uint32_t v = 0; v < nv; v++)
		for (size_t j = 0; j < n; j++)
			if (fprintf(f, j + 1 < n ? "%.9g " : "%.9g\n",
			            (double)d[(size_t)v * n + j]) < 0)
				return -1;
	return 0;
}

int rx_cmd_geodesic(struct rx_ctx *ctx, int argc, char **argv)
{
	static uint32_t src[RX_GEODESIC_MAX_SOURCES];
	const char *path = NULL, *out = NULL;
	const char *impl = "cpu";
	struct rx_geodesic *g = NULL;
	struct rx_mesh m = {0};
	float *d = NULL;
	size_t n = 0, unreachable = 0;
	int dijkstra = 0, rc = 0;
	enum rx_status st;
	uint32_t nc = 0;
	double t0, ms;
	long v;

	for (int i = 1; i < argc; i++) {
		const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
		if (!strcmp(a, "--mesh") && val) {
			path = val;
			i++;
		} else if (!strcmp(a, "--source")) {
			if (n == RX_GEODESIC_MAX_SOURCES ||
			    rx_cli_parse_long(val, 0, UINT32_MAX, &v))
				return rx_cli_usage_error(
				        "geodesic", "--source takes a vertex index (at most %d)",
				        RX_GEODESIC_MAX_SOURCES);
			src[n++] = (uint32_t)v;
			i++;
		} else if (!strcmp(a, "--impl") && val) {
			const struct rx_impl_entry *e;
			if (rx_cli_impl("geodesic", a, &rx_geodesic_registry, val, &e))
				return 2;
			impl = e->name;
			i++;
		} else if (!strcmp(a, "--dijkstra")) {
			dijkstra = 1;
		} else if (!strcmp(a, "-o") && val) {
			out = val;
			i++;
		} else {
			return rx_cli_usage_error("geodesic", "unknown or incomplete option '%s'",
			                          a);
		}
	}
	if (!path || !n)
		return rx_cli_usage_error("geodesic", "--mesh and --source are required");
	if (dijkstra && n != 1)
		return rx_cli_usage_error("geodesic", "--dijkstra takes one source");
	if (rx_cli_parse_only)
		return 0;
	if ((st = rx_mesh_read(ctx, path, &m)) != RX_OK ||
	    (st = rx_mesh_components(ctx, &m, NULL, &nc)) != RX_OK)
		goto fail;
	if (!(d = rx_alloc_array((size_t)m.n_vertices * n + 1, sizeof(*d)))) {
		st = rx_error(ctx, RX_ERR_NOMEM, "geodesic: out of memory");
		goto fail;
	}
	t0 = rx_now_ms();
	if (dijkstra)
		st = rx_geodesic_dijkstra(ctx, &m, src[0], d);
	else if ((st = rx_geodesic_create_named(ctx, impl, &g)) == RX_OK)
		st = rx_geodesic_fields(g, &m, src, n, d);
	ms = rx_now_ms() - t0;
	if (st != RX_OK)
		goto fail;
	for (size_t i = 0; i < (size_t)m.n_vertices * n; i++)
		unreachable += isinf(d[i]);
	fprintf(stderr,
	        "%s: %u vertices, %u triangles, %u components; %zu sources, %s: %.1f ms; %zu "
	        "unreachable values\n",
	        path, m.n_vertices, m.n_triangles, nc, n,
	        dijkstra ? "dijkstra" : rx_geodesic_name(g), ms, unreachable);
	{
		FILE *f = out ? fopen(out, "w") : stdout;
		if (!f || print_table(f, d, m.n_vertices, n) || (out && fclose(f))) {
			fprintf(stderr, "retex: error: %s: cannot write the table\n",
			        out ? out : "stdout");
			rc = 1;
		}
	}
	goto done;
fail:
	rc = rx_cli_fail(ctx, st);
done:
	rx_geodesic_destroy(g);
	rx_mesh_free(&m);
	free(d);
	return rc;
}
