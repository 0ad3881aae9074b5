/* Fault injection walk (docs/hardening.md): a clean `retex run` on a small
 * synthetic scene (OpenCL compute, Vulkan render) counts every guarded call
 * (core/fault.h), then the run is repeated failing one hit k at a time. Every
 * k checked must give a clean refusal: exit code 1-125 (no signal, no
 * sanitizer report: the sanitizers exit 201-202 here), exactly one line on
 * stderr, and no output folder or half-written file; or, where the code has
 * a fallback for that failure (the renderer falls back to the CPU when Vulkan
 * cannot start; the AVX-512 sums fall back to the plain loop), a complete
 * result and a silent stderr.
 *
 * Not every k: a run hits about 1200 guarded calls, which at ~1 s a run under
 * ASan is 20 minutes. The walk takes the first and the last hit of every
 * distinct call site (about 175 runs, 2 at a time). Setting RETEX_FAULT_ALL=1
 * walks every k instead (for a long run outside CI). */
#include <dirent.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "rxtest.h"
#include "rxtest_cli.h"

#define MAX_KS 8192

static char scene_args[8192];

static int exists(const char *path)
{
	struct stat sb;
	return stat(path, &sb) == 0;
}

/* Any name with ".tmp." in tmp/: a staging folder or temporary file left. */
static int leftovers(char *what, size_t n)
{
	DIR *d = opendir(tmp);
	struct dirent *e;
	int found = 0;

	if (!d)
		return 1;
	while ((e = readdir(d)) != NULL)
		if (strstr(e->d_name, ".tmp.") || strstr(e->d_name, ".old.")) {
			snprintf(what, n, "%s", e->d_name);
			found = 1;
		}
	closedir(d);
	return found;
}

static int cmp_ul(const void *a, const void *b)
{
	unsigned long x = *(const unsigned long *)a, y = *(const unsigned long *)b;
	return x < y ? -1 : x > y;
}

/* RETEX_FAULT_SITE for the runs start() makes ("": none). */
static const char *only_site = "";

/* Starts run k (k 0: clean, counting) in slot s: its own output folder,
 * stderr file and count file. */
static pid_t start(unsigned long k, int s)
{
	char cmd[16384];
	pid_t pid;

	/* A run killed by a sanitizer writes no count file: no stale one. */
	snprintf(cmd, sizeof(cmd), "%s/count%d", tmp, s);
	unlink(cmd);
	snprintf(cmd, sizeof(cmd),
	         "RETEX_FAULT=%lu RETEX_FAULT_SITE='%s' RETEX_FAULT_COUNT='%s/count%d' "
	         "ASAN_OPTIONS=\"$ASAN_OPTIONS:detect_leaks=1:exitcode=201\" "
	         "LSAN_OPTIONS=\"$LSAN_OPTIONS:print_suppressions=0:exitcode=201\" "
	         "UBSAN_OPTIONS=\"$UBSAN_OPTIONS:halt_on_error=1:print_stacktrace=1:exitcode=202\" "
	         "'%s' run %s -o '%s/out%d' >'%s/stdout%d' 2>'%s/stderr%d'",
	         k, only_site, tmp, s, bin, scene_args, tmp, s, tmp, s, tmp, s);
	pid = fork();
	if (pid == 0) {
		execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
		_exit(127);
	}
	return pid;
}

static int finish(pid_t pid)
{
	int status;
	if (pid < 0 || waitpid(pid, &status, 0) != pid)
		return -1;
	return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/* Checks run k of slot s after it ended with rc; returns 1 when it refused,
 * 0 when it recovered. */
static int check(unsigned long k, int s, int rc)
{
	char name[64], path[4096], what[256] = "";
	char *err, *cnt;
	int nl, refused = rc != 0;

	snprintf(name, sizeof(name), "stderr%d", s);
	err = slurp(name, NULL);
	snprintf(name, sizeof(name), "count%d", s);
	cnt = slurp(name, NULL);
	nl = lines(err);
	snprintf(path, sizeof(path), "%s/out%d", tmp, s);
	if (refused) {
		RXT_CHECK(rc >= 1 && rc <= 125, "k=%lu (%s): exit code %d: %s", k,
		          cnt ? cnt : "no count file", rc, err ? err : "");
		RXT_CHECK(nl == 1 && err && !strstr(err, "Sanitizer") &&
		                  !strstr(err, "runtime error"),
		          "k=%lu: %d lines on stderr, want one: %s", k, nl, err ? err : "");
		RXT_CHECK(!exists(path), "k=%lu: output folder left after a failure", k);
	} else {
		char p2[4200];
		snprintf(p2, sizeof(p2), "%s/report.json", path);
		RXT_CHECK(exists(p2), "k=%lu: exit 0 without report.json", k);
		snprintf(p2, sizeof(p2), "%s/retextured.png", path);
		RXT_CHECK(exists(p2), "k=%lu: exit 0 without retextured.png", k);
		snprintf(p2, sizeof(p2), "%s/mapping.pfm", path);
		RXT_CHECK(exists(p2), "k=%lu: exit 0 without mapping.pfm", k);
		RXT_CHECK(nl == 0, "k=%lu: exit 0 but stderr says: %s", k, err ? err : "");
		printf("fault walk: k=%lu recovered: %s", k,
		       cnt && !strncmp(cnt, "injected", 8) ? cnt : "?\n");
	}
	RXT_CHECK(!leftovers(what, sizeof(what)), "k=%lu: %s left in the output's folder", k, what);
	rx_fs_remove_tree(NULL, path);
	free(err);
	free(cnt);
	return refused;
}

int main(void)
{
	static unsigned long ks[MAX_KS];
	char args[8192], *cnt, *line, *save = NULL;
	size_t nk = 0, n_sites = 0;
	unsigned long total = 0, json_hits = 0;
	int refused = 0, all = getenv("RETEX_FAULT_ALL") && atoi(getenv("RETEX_FAULT_ALL"));

#ifndef RETEX_FAULT_INJECTION
	RXT_SKIP("not a fault-injection build (cmake -DRETEX_FAULT_INJECTION=ON)");
#endif
	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	/* The smallest scene the pipeline takes (its segmentation and contour
	 * need a garment of some hundred pixels). */
	snprintf(args, sizeof(args),
	         "synth --garment tshirt --seed 3 --size 128x106 --garment-size 160 "
	         "--supersample 1 -o '%s/b'",
	         tmp);
	RXT_REQUIRE(run(args) == 0, "synth");
	snprintf(scene_args, sizeof(scene_args),
	         "--scene '%s/b/scene' --garment '%s/b/garment' --device opencl --render vulkan",
	         tmp, tmp);

	{
		int rc = finish(start(0, 0));
		char *err = slurp("stderr0", NULL);
		RXT_CHECK(rc == 0, "clean run: exit %d: %s", rc, err ? err : "");
		/* Silent: this also holds the Vulkan renderer's run to no
		 * validation message (RETEX_VK_VALIDATION=1 under ctest). */
		if (rc == 0)
			RXT_CHECK(lines(err) == 0, "clean run: stderr says: %s", err ? err : "");
		free(err);
		/* Stop here, but with nothing of ours left allocated: a failing
		 * test adds no leak report of its own to the one it shows. */
		if (rc != 0) {
			rx_fs_remove_tree(NULL, tmp);
			return rxt_done();
		}
	}
	cnt = slurp("count0", NULL);
	if (!cnt)
		rx_fs_remove_tree(NULL, tmp);
	RXT_REQUIRE(cnt != NULL, "clean run wrote no RETEX_FAULT_COUNT file");
	for (line = strtok_r(cnt, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
		unsigned long first, last, count;
		if (sscanf(line, "%lu %lu %lu", &first, &last, &count) != 3)
			continue;
		n_sites++;
		total = last > total ? last : total;
		if (strstr(line, " cJSON"))
			json_hits = count;
		if (!all && nk + 2 <= MAX_KS) {
			ks[nk++] = first;
			if (last != first)
				ks[nk++] = last;
		}
	}
	free(cnt);
	RXT_REQUIRE(n_sites > 0 && total > 0, "no guarded calls counted");
	if (all)
		for (unsigned long k = 1; k <= total && nk < MAX_KS; k++)
			ks[nk++] = k;
	qsort(ks, nk, sizeof(*ks), cmp_ul);
	printf("fault walk: %zu call sites, %lu hits in a clean run, %zu runs (%s)\n", n_sites,
	       total, nk, all ? "every k" : "first and last hit of each site");
	{
		char p[4200];
		snprintf(p, sizeof(p), "%s/out0", tmp);
		rx_fs_remove_tree(NULL, p);
	}

	/* Two at a time (the machine has two cores). */
	for (size_t i = 0; i < nk; i += 2) {
		pid_t a = start(ks[i], 1), b = i + 1 < nk ? start(ks[i + 1], 2) : -1;
		int ra = finish(a), rb = b > 0 ? finish(b) : 0;
		refused += check(ks[i], 1, ra);
		if (b > 0)
			refused += check(ks[i + 1], 2, rb);
	}
	printf("fault walk: %d runs refused cleanly, %zu recovered with a full result\n", refused,
	       nk - (size_t)refused);

	/* cJSON's allocations are one site, so the walk above fails only the
	 * first and the last; most of the report's nodes are added without a
	 * check of their own (the allocation count is checked before writing),
	 * so 16 of them spread over the run are failed one at a time too. */
	RXT_CHECK(json_hits > 0, "no cJSON allocation counted");
	only_site = "cJSON";
	{
		unsigned long step = json_hits / 16 > 0 ? json_hits / 16 : 1, n = 0;
		int jr = 0;
		for (unsigned long j = 1; j <= json_hits; j += 2 * step) {
			unsigned long j2 = j + step;
			pid_t a = start(j, 1), b = j2 <= json_hits ? start(j2, 2) : -1;
			int ra = finish(a), rb = b > 0 ? finish(b) : 0;
			jr += check(j, 1, ra);
			n++;
			if (b > 0) {
				jr += check(j2, 2, rb);
				n++;
			}
		}
		printf("fault walk: cJSON: %lu of its %lu allocations failed, %d refused "
		       "cleanly\n",
		       n, json_hits, jr);
	}
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
