/* retex geodesic: a PLY and an OBJ grid with a separate triangle, the table
 * it prints (zero at the source, the plane's distances, inf off the
 * component), OpenCL agreeing with the CPU, and bad input exit codes. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "core/fs.h"
#include "mesh/mesh.h"
#include "rxtest.h"

#define G  12 /* grid side, 1 cm apart */
#define NV (G * G + 3)

static char tmp[] = "/tmp/rx053.XXXXXX";
static const char *bin;

static int run(const char *args)
{
	char cmd[8192];
	int rc;

	snprintf(cmd, sizeof(cmd), "'%s' geodesic %s >'%s/out' 2>'%s/err'", bin, args, tmp, tmp);
	rc = system(cmd);
	return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* Reads n × cols numbers from the last output; 0 on success. */
static int read_table(double *v, size_t n)
{
	char path[4200];
	FILE *f;
	size_t k = 0;
	char word[64];

	snprintf(path, sizeof(path), "%s/out", tmp);
	if (!(f = fopen(path, "r")))
		return -1;
	while (k < n && fscanf(f, "%63s", word) == 1)
		v[k++] = strtod(word, NULL);
	if (fscanf(f, "%63s", word) == 1)
		k = 0; /* more than expected */
	fclose(f);
	return k == n ? 0 : -1;
}

static enum rx_status write_mesh(struct rx_ctx *ctx, const char *name)
{
	struct rx_mesh m;
	char path[4200];
	uint32_t t = 0;
	enum rx_status st;

	if ((st = rx_mesh_alloc(ctx, &m, NV, 2 * (G - 1) * (G - 1) + 1)) != RX_OK)
		return st;
	for (int y = 0; y < G; y++)
		for (int x = 0; x < G; x++) {
			m.xyz[3 * (y * G + x)] = 0.01f * x;
			m.xyz[3 * (y * G + x) + 1] = 0.01f * y;
		}
	for (uint32_t y = 0; y + 1 < G; y++)
		for (uint32_t x = 0; x + 1 < G; x++) {
			uint32_t a = y * G + x, q[6] = {a, a + G, a + G + 1, a, a + G + 1, a + 1};
			memcpy(m.tri + 3 * t, q, sizeof(q));
			t += 2;
		}
	for (int k = 0; k < 3; k++) {
		m.xyz[3 * (G * G + k)] = 3.0f + 0.01f * (k == 1);
		m.xyz[3 * (G * G + k) + 1] = 0.01f * (k == 2);
		m.tri[3 * t + k] = G * G + k;
	}
	snprintf(path, sizeof(path), "%s/%s", tmp, name);
	st = rx_mesh_write(ctx, path, &m, 0);
	rx_mesh_free(&m);
	return st;
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	static double cpu[NV * 2], dev[NV * 2];
	char args[8192];
	int rc, ok = 1;

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN is not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "mkdtemp");
	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	RXT_OK(ctx, write_mesh(ctx, "grid.ply"));
	RXT_OK(ctx, write_mesh(ctx, "grid.obj"));
	for (int form = 0; form < 2; form++) {
		snprintf(args, sizeof(args), "--mesh '%s/grid.%s' --source 0 --source %d", tmp,
		         form ? "obj" : "ply", G * G + 1);
		rc = run(args);
		RXT_CHECK(rc == 0, "exit %d", rc);
		RXT_CHECK(read_table(cpu, NV * 2) == 0, "%d × 2 numbers", NV);
		ok = cpu[0] == 0 && cpu[2 * (G * G + 1) + 1] == 0;
		for (int v = 0; v < G * G; v++) {
			double ex = 0.01 * hypot(v % G, v / G);
			ok &= fabs(cpu[2 * v] - ex) <= 0.01 * ex + 1e-7 && isinf(cpu[2 * v + 1]);
		}
		for (int v = G * G; v < NV; v++)
			ok &= isinf(cpu[2 * v]) && cpu[2 * v + 1] <= 0.0142;
		RXT_CHECK(ok, "grid.%s: the plane's distances, inf off the component",
		          form ? "obj" : "ply");
	}
	snprintf(args, sizeof(args), "--mesh '%s/grid.ply' --source 0 --source %d --impl opencl",
	         tmp, G * G + 1);
	rc = run(args);
	if (rc == 3) {
		fprintf(stderr, "SKIP opencl: no device\n");
	} else {
		RXT_CHECK(rc == 0 && read_table(dev, NV * 2) == 0, "opencl: exit %d", rc);
		ok = 1;
		for (int i = 0; i < NV * 2; i++)
			ok &= isinf(cpu[i]) ? isinf(dev[i])
			                    : fabs(dev[i] - cpu[i]) <= 1e-4 * cpu[i];
		RXT_CHECK(ok, "opencl agrees with the cpu");
	}
	snprintf(args, sizeof(args), "--mesh '%s/grid.ply' --source %d", tmp, NV);
	RXT_CHECK(run(args) == 2, "source out of range: exit 2");
	snprintf(args, sizeof(args), "--mesh '%s/missing.ply' --source 0", tmp);
	RXT_CHECK(run(args) == 2, "missing file: exit 2");
	RXT_CHECK(run("--source 0") == 2, "no mesh: exit 2");
	snprintf(args, sizeof(args), "--mesh '%s/grid.ply' --source 0 --source 1 --dijkstra", tmp);
	RXT_CHECK(run(args) == 2, "dijkstra with two sources: exit 2");
	rx_fs_remove_tree(ctx, tmp);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
