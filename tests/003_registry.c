/* The implementation registry (core/registry.h): every stage's table finds
 * its names and rx_impl aliases, and an unknown name or value is the same
 * status and message everywhere, in the library and on the command line. */
#include <string.h>

#include "core/registry.h"
#include "geodesic/geodesic.h"
#include "mesh/smooth.h"
#include "register/register.h"
#include "render/render.h"
#include "rxtest.h"
#include "rxtest_cli.h"
#include "tps/tps.h"

static const struct rx_registry *const stages[] = {&rx_smooth_registry, &rx_register_registry,
                                                   &rx_geodesic_registry, &rx_tps_registry,
                                                   &rx_render_registry};

static void check_table(struct rx_ctx *ctx, const struct rx_registry *r)
{
	const struct rx_impl_entry *e = NULL;
	char want[384];

	for (size_t i = 0; i < r->n; i++) {
		RXT_CHECK(rx_registry_find(ctx, r, r->entries[i].name, &e) == RX_OK &&
		                  e == &r->entries[i] && e->ops,
		          "%s: %s by name", r->stage, r->entries[i].name);
		if (r->entries[i].impl != RX_REGISTRY_NAMED)
			RXT_CHECK(rx_registry_find_impl(ctx, r, (enum rx_impl)r->entries[i].impl,
			                                &e) == RX_OK &&
			                  e == &r->entries[i],
			          "%s: %s by value", r->stage, r->entries[i].name);
	}
	e = NULL;
	rx_registry_unknown(r, "nosuch", want, sizeof(want));
	RXT_CHECK(rx_registry_find(ctx, r, "nosuch", &e) == RX_ERR_INVALID_ARG && !e &&
	                  !strcmp(rx_ctx_errmsg(ctx), want),
	          "%s: unknown name: %s", r->stage, rx_ctx_errmsg(ctx));
	RXT_CHECK(!strncmp(want, "unknown ", 8) && strstr(want, r->stage) &&
	                  strstr(want, "'nosuch' (have: ") &&
	                  strstr(want, r->entries[r->n - 1].name),
	          "message: %s", want);
}

int main(void)
{
	struct rx_ctx *ctx = NULL;
	struct rx_smooth *sm = NULL;
	struct rx_register *rg = NULL;
	struct rx_geodesic *g = NULL;
	struct rx_tps *t = NULL;
	struct rx_render *rd = NULL;
	const enum rx_impl bad = (enum rx_impl)42;
	char want[384];

	RXT_REQUIRE(rx_ctx_create(&ctx) == RX_OK, "context");
	for (size_t k = 0; k < sizeof(stages) / sizeof(stages[0]); k++)
		check_table(ctx, stages[k]);
	/* Each stage's create: a value it has no entry for, one status, one
	 * message (the value's name, or its number outside the enum). */
	rx_registry_unknown(&rx_smooth_registry, "42", want, sizeof(want));
	RXT_CHECK(rx_smooth_create(ctx, bad, &sm) == RX_ERR_INVALID_ARG &&
	                  !strcmp(rx_ctx_errmsg(ctx), want),
	          "smooth 42: %s", rx_ctx_errmsg(ctx));
	rx_registry_unknown(&rx_register_registry, "vulkan", want, sizeof(want));
	RXT_CHECK(rx_register_create(ctx, RX_IMPL_VULKAN, &rg) == RX_ERR_INVALID_ARG &&
	                  !strcmp(rx_ctx_errmsg(ctx), want),
	          "register vulkan: %s", rx_ctx_errmsg(ctx));
	rx_registry_unknown(&rx_geodesic_registry, "vulkan", want, sizeof(want));
	RXT_CHECK(rx_geodesic_create(ctx, RX_IMPL_VULKAN, &g) == RX_ERR_INVALID_ARG &&
	                  !strcmp(rx_ctx_errmsg(ctx), want),
	          "geodesic vulkan: %s", rx_ctx_errmsg(ctx));
	RXT_CHECK(rx_geodesic_create_named(ctx, "vulkan", &g) == RX_ERR_INVALID_ARG &&
	                  !strcmp(rx_ctx_errmsg(ctx), want),
	          "geodesic named vulkan: %s", rx_ctx_errmsg(ctx));
	rx_registry_unknown(&rx_tps_registry, "vulkan", want, sizeof(want));
	RXT_CHECK(rx_tps_create(ctx, RX_IMPL_VULKAN, &t) == RX_ERR_INVALID_ARG &&
	                  !strcmp(rx_ctx_errmsg(ctx), want),
	          "tps vulkan: %s", rx_ctx_errmsg(ctx));
	rx_registry_unknown(&rx_render_registry, "opencl", want, sizeof(want));
	RXT_CHECK(rx_render_create(ctx, RX_IMPL_OPENCL, &rd) == RX_ERR_INVALID_ARG &&
	                  !strcmp(rx_ctx_errmsg(ctx), want),
	          "render opencl: %s", rx_ctx_errmsg(ctx));
	RXT_CHECK(!sm && !rg && !g && !t && !rd, "nothing created");
	/* The CPU entries create what they name. */
	RXT_OK(ctx, rx_geodesic_create_named(ctx, "cpu-sweep", &g));
	RXT_CHECK(g && !strcmp(rx_geodesic_name(g), "cpu-sweep"), "cpu-sweep");
	rx_geodesic_destroy(g);
	rx_ctx_destroy(ctx);

	/* The command line: the same message, exit 2, for every option that
	 * takes an implementation's name. */
	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	{
		const struct {
			const char *args, *stage;
		} cli[] = {
		        {"geodesic --mesh x.ply --source 0 --impl nosuch", "geodesic"},
		        {"register --impl nosuch", "register"},
		        {"render --render nosuch", "render"},
		        {"run --device nosuch", "tps"},
		        {"run --render nosuch", "render"},
		        {"map --device nosuch", "tps"},
		        {"eval --device nosuch", "tps"},
		        {"serve --device nosuch", "tps"},
		        {"worker --render nosuch", "render"},
		        {"demo --render nosuch", "render"},
		};
		for (size_t k = 0; k < sizeof(cli) / sizeof(cli[0]); k++) {
			int rc = run(cli[k].args);
			char *err = slurp("err", NULL), msg[96];
			snprintf(msg, sizeof(msg),
			         "unknown %s implementation 'nosuch' (have: ", cli[k].stage);
			RXT_CHECK(rc == 2 && err && strstr(err, msg) && lines(err) == 1,
			          "retex %s: exit %d: %s", cli[k].args, rc, err ? err : "");
			free(err);
		}
	}
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
