/* The whole pipeline on the two compute paths: one `retex synth` scene
 * (seed 7, fixed), `retex run --method geodesic` (geodesic fields and the
 * spline both on the chosen device) with --device cpu and --device opencl,
 * the CPU raster both times, and mapping.pfm compared. Test 013 checks each
 * op alone; this checks that the pipeline wires the device results through
 * the same way. Exit 77 when there is no OpenCL device (exit code 3). */
#include <string.h>

#include "io/imageio.h"
#include "rxtest.h"
#include "rxtest_cli.h"

/* Every pixel the same validity (the mask and mesh are the CPU's on both
 * paths) and the garment-photo coordinates within 0.05 px: the spline's
 * device tolerance is 1e-5 of the largest |W| (~1000 px here: 0.01 px,
 * test 013) and the device's geodesic fields differ from the CPU sweep's
 * by float rounding; measured 7e-5 px with PoCL. */
#define MAX_PX 0.05

int main(void)
{
	char args[8192], path[2][4096];
	struct rx_image m[2] = {{0}, {0}};
	struct rx_ctx *ctx = NULL;
	int rc;

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	snprintf(args, sizeof(args), "synth --garment tshirt --seed 7 -o '%s/s'", tmp);
	RXT_REQUIRE(run(args) == 0, "synth");
	for (int k = 0; k < 2; k++) {
		const char *dev = k ? "opencl" : "cpu";
		snprintf(args, sizeof(args),
		         "run --scene '%s/s/scene' --garment '%s/s/garment' --method geodesic "
		         "--device %s --render cpu -o '%s/%s'",
		         tmp, tmp, dev, tmp, dev);
		rc = run(args);
		if (k && rc == 3) {
			char *err = slurp("err", NULL);
			fprintf(stderr, "SKIP run opencl: %s", err ? err : "(no message)\n");
			free(err);
			rx_image_free(&m[0]);
			rx_fs_remove_tree(NULL, tmp);
			rx_ctx_destroy(ctx);
			if (rxt_failures)
				return rxt_done();
			RXT_SKIP("no OpenCL device: only the cpu path ran");
		}
		if (rc != 0) {
			char *err = slurp("err", NULL);
			RXT_CHECK(rc == 0, "run --device %s: exit %d, %d lines on stderr: %s", dev,
			          rc, lines(err), err ? err : "");
			free(err);
		}
		/* The report names the path that ran: "compute": "cpu", or the
		 * OpenCL device. */
		snprintf(path[k], sizeof(path[k]), "%s/report.json", dev);
		{
			char *rep = slurp(path[k], NULL);
			RXT_CHECK(rep && strstr(rep, k ? "\"opencl\":" : "\"compute\":"),
			          "%s: report.json names the compute path", dev);
			free(rep);
		}
		snprintf(path[k], sizeof(path[k]), "%s/%s/mapping.pfm", tmp, dev);
		RXT_OK(ctx, rx_pfm_read(ctx, path[k], &m[k]));
	}
	if (m[0].data && m[1].data) {
		size_t flags = 0, valid = 0;
		double worst = 0;
		RXT_CHECK(m[0].width == m[1].width && m[0].height == m[1].height &&
		                  m[0].channels == 3 && m[1].channels == 3,
		          "mapping sizes");
		for (int y = 0; y < m[0].height && m[0].width == m[1].width; y++)
			for (int x = 0; x < m[0].width; x++) {
				const float *a = rx_image_f32(&m[0], x, y),
				            *b = rx_image_f32(&m[1], x, y);
				if (a[2] != b[2]) {
					flags++;
					continue;
				}
				if (a[2] != 1.0f)
					continue;
				valid++;
				double d = hypot((double)a[0] - b[0], (double)a[1] - b[1]);
				worst = d <= worst ? worst : (isnan(d) ? INFINITY : d);
			}
		fprintf(stderr,
		        "mapping.pfm cpu vs opencl: %zu valid pixels, max %.3g px, %zu "
		        "validity flags differ\n",
		        valid, worst, flags);
		RXT_CHECK(valid > 1000, "%zu valid pixels", valid);
		RXT_CHECK(flags == 0, "%zu pixels valid on one path only", flags);
		RXT_CHECK(worst <= MAX_PX, "max difference %.3g px > %g", worst, MAX_PX);
	}
	rx_image_free(&m[0]);
	rx_image_free(&m[1]);
	rx_fs_remove_tree(NULL, tmp);
	rx_ctx_destroy(ctx);
	return rxt_done();
}
