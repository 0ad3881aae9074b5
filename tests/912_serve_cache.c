/* retex serve --cache-dir: a garment's prepared part and an upload kept as
 * files, so that a restarted server is warm. Run 1 makes the parts (misses)
 * and writes them; run 2, on the same folder, reads them back (the report
 * says "part_file":1, /metrics counts the hits) and answers the same bytes,
 * the upload's id included; run 3, after a part file is truncated and an
 * upload file damaged, warns, makes the part again and still answers the same
 * bytes. The real binary on loopback (rxtest_http.h). */
#include <dirent.h>
#include <string.h>
#include <sys/stat.h>

#include "rxtest.h"
#include "rxtest_cli.h"
#include "rxtest_http.h"

static char cat[4200], cache[4200];

static pid_t start(void)
{
	const char *args[] = {"--catalogue", cat, "--cache-dir", cache, "--render", "cpu", NULL};
	return start_server_argv(args);
}

static void stop(pid_t pid, const char *what)
{
	kill(pid, SIGTERM);
	RXT_CHECK(wait_exit(pid, 30) == 0, "%s: exit 0 after SIGTERM", what);
}

/* A try-on of garment id: 1 when it is 200 with want's bytes; *from_file 1
 * when its report says the part came from the cache folder. */
static int tryon(const char *id, const char *want, size_t nwant, int *from_file)
{
	struct part p[8];
	struct reply r;
	int n = scene_parts(p, id), ok;

	ok = post("/v1/tryon", "X-Retex-Report: 1\r\n", p, n, &r) == 0 && r.code == 200 &&
	     r.len == nwant && !memcmp(r.body, want, nwant);
	*from_file = r.head && strstr(r.head, "\"cached\":1,\"part_file\":1,") != NULL;
	if (!ok)
		fprintf(stderr, "try-on %s: %d, %zu bytes (want %zu)\n", id, r.code, r.len, nwant);
	reply_free(&r);
	return ok;
}

/* The folder's first file ending in ext into path; its size, or -1. */
static long find_file(const char *ext, char *path, size_t n)
{
	DIR *d = opendir(cache);
	struct dirent *de;
	struct stat sb;
	long size = -1;

	while (d && (de = readdir(d)) && size < 0) {
		size_t k = strlen(de->d_name);
		if (k > strlen(ext) && !strcmp(de->d_name + k - strlen(ext), ext)) {
			snprintf(path, n, "%s/%s", cache, de->d_name);
			if (stat(path, &sb) == 0)
				size = (long)sb.st_size;
		}
	}
	if (d)
		closedir(d);
	return size;
}

int main(void)
{
	char id[64] = "", part[4400], upload[4400];
	struct part g[3];
	struct reply r;
	char *want, *err;
	size_t nwant;
	long psize;
	int ff = 0;
	pid_t pid;

	if ((ff = serve_fixture(cat, sizeof(cat), &want, &nwant)))
		return ff;
	snprintf(cache, sizeof(cache), "%s/cache", tmp);

	/* Run 1: an empty folder (made by the server), the parts made. */
	RXT_REQUIRE((pid = start()) > 0, "run 1 started");
	RXT_CHECK(tryon("shirt7", want, nwant, &ff) && !ff, "run 1: made, not read (%d)", ff);
	psize = find_file(".part", part, sizeof(part)); /* shirt7's, the only one yet */
	g[0] = (struct part){"photo", gphoto, ngphoto};
	g[1] = (struct part){"type", "longsleeve", 0}; /* another key than shirt7's */
	g[2] = (struct part){"mask", gmask, ngmask};
	RXT_CHECK(post("/v1/garments", NULL, g, 3, &r) == 0 && r.code == 201 &&
	                  sscanf(r.body, "{\"id\":\"%40[^\"]\"}", id) == 1,
	          "run 1: upload: %d", r.code);
	reply_free(&r);
	RXT_CHECK(metric("retex_garment_part_file_misses_total") == 2 &&
	                  metric("retex_garment_part_file_hits_total") == 0,
	          "run 1: two misses, no hit");
	stop(pid, "run 1");
	RXT_CHECK(psize > 0 && find_file(".upload", upload, sizeof(upload)) > 0,
	          "part and upload files in the folder");
	{
		char *w = slurp("srv.err", NULL);
		RXT_CHECK(w && !strstr(w, "warning"), "run 1: no warning: %s", w ? w : "");
		free(w);
	}

	/* Run 2: warm. */
	RXT_REQUIRE((pid = start()) > 0, "run 2 started");
	RXT_CHECK(tryon("shirt7", want, nwant, &ff) && ff,
	          "run 2: the first try-on's part read from the folder (%d)", ff);
	RXT_CHECK(metric("retex_garment_part_file_hits_total") == 2 &&
	                  metric("retex_garment_part_file_misses_total") == 0,
	          "run 2: two hits (the catalogue's and the upload's), no miss");
	RXT_CHECK(get("/v1/garments", &r) == 0 && r.code == 200 && strstr(r.body, id) &&
	                  strstr(r.body, "longsleeve"),
	          "run 2: the upload is back: %s", r.body ? r.body : "");
	reply_free(&r);
	stop(pid, "run 2");

	/* Run 3: a truncated part file, a damaged upload file. */
	RXT_REQUIRE(truncate(part, psize / 2) == 0, "truncate the part file");
	{
		FILE *f = fopen(upload, "r+b");
		RXT_REQUIRE(f && fseek(f, 100, SEEK_SET) == 0 && fputc('#', f) != EOF && !fclose(f),
		            "damage the upload file");
	}
	RXT_REQUIRE((pid = start()) > 0, "run 3 started");
	RXT_CHECK(tryon("shirt7", want, nwant, &ff) && !ff, "run 3: made again, same bytes");
	RXT_CHECK(metric("retex_garment_part_file_rejected_total") == 2,
	          "run 3: the two files refused");
	RXT_CHECK(get("/v1/garments", &r) == 0 && r.code == 200 && !strstr(r.body, id),
	          "run 3: the damaged upload is not taken back");
	reply_free(&r);
	stop(pid, "run 3");
	err = slurp("srv.err", NULL);
	RXT_CHECK(err && strstr(err, "warning: cache folder: a part file refused") &&
	                  strstr(err, "upload"),
	          "run 3 warns: %s", err ? err : "");
	free(err);
	{
		struct stat sb;
		RXT_CHECK(stat(part, &sb) == 0 && sb.st_size == psize,
		          "the part file written again");
	}

	(void)lines;
	free(color), free(depth), free(ir), free(mask), free(gphoto), free(gmask), free(want);
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
