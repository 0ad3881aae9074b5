/* retex serve as a client meets it, over loopback with a hand-written HTTP
 * client: probes, the garment list and upload, a try-on whose PNG is byte
 * for byte `retex run`'s retextured.png, several garments as
 * multipart/mixed, bad requests answered 4xx with {"error","field"} while
 * the server keeps serving, a full queue answered 503 with Retry-After, a
 * slow client cut off, and SIGTERM finishing the request in flight. */
#include <string.h>
#include <sys/stat.h>

#include "rxtest.h"
#include "rxtest_cli.h"
#include "rxtest_http.h"

/* A bad try-on: the code and the field it names. */
static void bad(const char *what, struct part *p, int n, int code, const char *field)
{
	struct reply r;
	char want[64];

	snprintf(want, sizeof(want), "\"field\":\"%s\"", field);
	RXT_CHECK(post("/v1/tryon", NULL, p, n, &r) == 0 && r.code == code &&
	                  strstr(r.body, "\"error\":") && strstr(r.body, want),
	          "%s: %d %s", what, r.code, r.body ? r.body : "");
	reply_free(&r);
}

static pid_t start_server(const char *cat)
{
	const char *args[] = {"--catalogue", cat, "--render",  "cpu", "--workers",     "1",
	                      "--queue",     "0", "--timeout", "2",   "--max-body-mb", "8",
	                      NULL};
	return start_server_argv(args);
}

int main(void)
{
	char args[8192], cat[4200], cwd[4096];
	struct part p[12];
	struct reply r;
	char *want;
	size_t nwant;
	pid_t pid;
	int n;

	if ((n = serve_fixture(cat, sizeof(cat), &want, &nwant)))
		return n;
	/* Bare photos: one with its sidecar type and mask, two skipped. */
	RXT_REQUIRE(getcwd(cwd, sizeof(cwd)) && chdir(tmp) == 0, "into tmp");
	RXT_REQUIRE(
	        system("cp a/garment/image.png cat/photo7.png && cp a/garment/mask.png "
	               "cat/photo7.mask.png && echo '{\"type\": \"tshirt\"}' >cat/photo7.json && "
	               "cp a/garment/image.png cat/notype.png && cp a/garment/image.png "
	               "cat/badside.JPG && echo '{\"kind\": 1}' >cat/badside.json") == 0,
	        "catalogue photos");
	RXT_REQUIRE(chdir(cwd) == 0, "back from tmp");

	pid = start_server(cat);
	RXT_REQUIRE(pid > 0, "server started");
	RXT_CHECK(get("/healthz", &r) == 0 && r.code == 200 && !strcmp(r.body, "ok\n"), "healthz");
	reply_free(&r);
	RXT_CHECK(get("/readyz", &r) == 0 && r.code == 200, "readyz");
	reply_free(&r);
	RXT_CHECK(get("/v1/garments", &r) == 0 && r.code == 200 &&
	                  strstr(r.body, "{\"id\":\"shirt7\",\"type\":\"tshirt\"}"),
	          "garments: %s", r.body ? r.body : "");
	RXT_CHECK(r.body && strstr(r.body, "{\"id\":\"photo7\",\"type\":\"tshirt\"}") &&
	                  !strstr(r.body, "notype") && !strstr(r.body, "badside") &&
	                  !strstr(r.body, "mask"),
	          "a catalogue photo listed, the ones without a type not: %s",
	          r.body ? r.body : "");
	reply_free(&r);
	{
		char *err = slurp("srv.err", NULL),
		     *a = err ? strstr(err, "notype.png: skipped") : NULL;
		RXT_CHECK(a && !strstr(a + 1, "notype.png") &&
		                  strstr(err, "badside.JPG: skipped") && lines(err) == 2,
		          "one warning for each photo without a type: %s", err ? err : "");
		free(err);
	}

	/* The try-on: retex run's bytes, the report on request. */
	n = scene_parts(p, "shirt7");
	RXT_CHECK(post("/v1/tryon", "X-Retex-Report: 1\r\n", p, n, &r) == 0 && r.code == 200 &&
	                  strstr(r.head, "Content-Type: image/png") && r.len == nwant &&
	                  !memcmp(r.body, want, nwant),
	          "try-on: %d, %zu bytes (retex run: %zu)", r.code, r.len, nwant);
	RXT_CHECK(r.head && strstr(r.head, "X-Retex-Report: [{\"garment\":\"shirt7\",\"cached\":1"),
	          "the report header");
	/* The garment's part was made when the store took it: skipped here. */
	RXT_CHECK(r.head && strstr(r.head, "\"garment_part\":\"prepared\""),
	          "a stored garment skips its part");
	reply_free(&r);
	/* The catalogue photo: the bundle's photo and mask, the same bytes. */
	n = scene_parts(p, "photo7");
	RXT_CHECK(post("/v1/tryon", NULL, p, n, &r) == 0 && r.code == 200 && r.len == nwant &&
	                  !memcmp(r.body, want, nwant),
	          "try-on with a catalogue photo: %d", r.code);
	reply_free(&r);
	n = scene_parts(p, "shirt7");
	/* Two garments: multipart/mixed, each part the same PNG. */
	p[n++] = (struct part){"garment", "shirt7", 0};
	RXT_CHECK(post("/v1/tryon", NULL, p, n, &r) == 0 && r.code == 200 &&
	                  strstr(r.head, "multipart/mixed; boundary=") && r.len > 2 * nwant,
	          "two garments: %d", r.code);
	reply_free(&r);
	/* An upload: 201 with its id, then listed, then 200 with the same id. */
	{
		struct part g[3] = {
		        {"photo", gphoto, ngphoto}, {"type", "tshirt", 0}, {"mask", gmask, ngmask}};
		char id[64] = "";
		RXT_CHECK(post("/v1/garments", NULL, g, 3, &r) == 0 && r.code == 201 &&
		                  sscanf(r.body, "{\"id\":\"%40[^\"]\"}", id) == 1,
		          "upload: %d %s", r.code, r.body ? r.body : "");
		reply_free(&r);
		RXT_CHECK(post("/v1/garments", NULL, g, 3, &r) == 0 && r.code == 200 &&
		                  strstr(r.body, id),
		          "the same upload again: %d", r.code);
		reply_free(&r);
		n = scene_parts(p, id);
		RXT_CHECK(post("/v1/tryon", NULL, p, n, &r) == 0 && r.code == 200 &&
		                  r.len == nwant && !memcmp(r.body, want, nwant),
		          "try-on with the upload: %d", r.code);
		reply_free(&r);
		g[1].data = "hat";
		RXT_CHECK(post("/v1/garments", NULL, g, 3, &r) == 0 && r.code == 422 &&
		                  strstr(r.body, "\"field\":\"type\""),
		          "upload of an unknown type: %d %s", r.code, r.body ? r.body : "");
		reply_free(&r);
	}

	/* Bad requests, each its 4xx and field. */
	n = scene_parts(p, "shirt7");
	p[1].data = color, p[1].len = ncolor;
	bad("an 8-bit depth", p, n, 422, "depth");
	n = scene_parts(p, "shirt7");
	p[1].len = ndepth / 2;
	bad("a truncated depth PNG", p, n, 422, "depth");
	n = scene_parts(p, "../../etc/passwd");
	bad("a path-like garment id", p, n, 400, "garment");
	n = scene_parts(p, "nosuch");
	bad("an unknown garment", p, n, 404, "garment");
	n = scene_parts(p, "shirt7");
	p[n++] = (struct part){"intrinsics", "nan,365,254,205", 0};
	bad("NaN intrinsics", p, n, 400, "intrinsics");
	n = scene_parts(p, "shirt7");
	p[n++] = (struct part){"depth_unit_m", "-1", 0};
	bad("a negative depth unit", p, n, 400, "depth_unit_m");
	n = scene_parts(p, "shirt7");
	p[n++] = (struct part){"joints", "{\"Nose\": [1, 2]}", 0};
	bad("an unknown joint", p, n, 422, "joints");
	n = scene_parts(p, "shirt7");
	p[0] = p[--n]; /* no colour */
	bad("no colour", p, n, 400, "color");
	n = scene_parts(p, "shirt7");
	p[n++] = (struct part){"colour", "x", 0};
	bad("an unknown field", p, n, 400, "");
	n = scene_parts(p, "shirt7");
	p[n++] = (struct part){"method", "nricp", 0};
	bad("another method", p, n, 400, "method");
	{
		/* A PNG header claiming 20000 x 20000: refused before decoding. */
		static const unsigned char big[] = {0x89, 'P',  'N', 'G', '\r', '\n', 0x1a, '\n', 0,
		                                    0,    0,    13,  'I', 'H',  'D',  'R',  0,    0,
		                                    0x4e, 0x20, 0,   0,   0x4e, 0x20, 8,    2,    0,
		                                    0,    0,    0,   0,   0,    0};
		n = scene_parts(p, "shirt7");
		p[0] = (struct part){"color", (const char *)big, sizeof(big)};
		bad("a 20000x20000 PNG header", p, n, 413, "color");
	}
	RXT_CHECK(raw("POST /v1/tryon HTTP/1.1\r\nHost: t\r\nConnection: close\r\nContent-Type: "
	              "application/json\r\nContent-Length: 2\r\n\r\n{}",
	              0, &r) == 0 &&
	                  r.code == 415,
	          "a JSON body: %d", r.code);
	reply_free(&r);
	RXT_CHECK(raw("POST /v1/tryon HTTP/1.1\r\nHost: t\r\nConnection: close\r\nContent-Type: "
	              "multipart/form-data; boundary=xyzzy\r\nContent-Length: 999999999\r\n\r\n",
	              0, &r) == 0 &&
	                  r.code == 413,
	          "an oversized body: %d", r.code);
	reply_free(&r);
	RXT_CHECK(raw("POST /v1/tryon HTTP/1.1\r\nHost: t\r\nConnection: close\r\nContent-Type: "
	              "multipart/form-data; boundary=xyzzy\r\nContent-Length: "
	              "19\r\n\r\n--xyzzy\r\nContent-Di",
	              0, &r) == 0 &&
	                  r.code >= 400 && r.code < 500,
	          "a truncated multipart body: %d", r.code);
	reply_free(&r);
	RXT_CHECK(get("/healthz", &r) == 0 && r.code == 200, "still serving after the bad ones");
	reply_free(&r);
	RXT_CHECK(get("/v1/nothing", &r) == 0 && r.code == 404, "an unknown route: %d", r.code);
	reply_free(&r);
	{
		/* One byte every 0.3 s: cut off at the 2 s deadline, not served forever. */
		const char *h =
		        "POST /v1/tryon HTTP/1.1\r\nHost: t\r\nConnection: close\r\nContent-Type: "
		        "multipart/form-data; boundary=xyzzy\r\nContent-Length: "
		        "1000\r\n\r\n--xyzzy\r\n"
		        "Content-Disposition: form-data; name=\"color\"\r\n\r\n";
		int fd = connect_local();
		double t0 = rx_now_ms();
		int sent = fd >= 0 && !send_all(fd, h, strlen(h));
		for (int i = 0; sent && i < 15; i++) {
			usleep(300000);
			if (send(fd, "a", 1, MSG_NOSIGNAL) != 1)
				break;
		}
		/* Cut off: a 408, or the connection closed before it could be sent. */
		RXT_CHECK(sent && (read_reply(fd, &r) != 0 || r.code == 408 || r.code == 0) &&
		                  rx_now_ms() - t0 < 8000,
		          "a slow client: %d after %.0f ms", r.code, rx_now_ms() - t0);
		reply_free(&r);
	}
	{
		/* A full queue (one worker, no queue): 503 with Retry-After. The
		 * requests go out together and are read after, so whether one is
		 * refused does not hang on how long a try-on takes: at most one is
		 * admitted at a time, the others arrive while it runs. */
		enum { NQ = 6 };
		int fq[NQ], n200 = 0, n503 = 0, nbad = 0;
		char codes[64] = "";
		n = scene_parts(p, "shirt7");
		for (int i = 0; i < NQ; i++) {
			char *body = NULL;
			size_t len = 0;
			fq[i] = request_fd("POST", "/v1/tryon", NULL, p, n, &len, &body);
			RXT_REQUIRE(fq[i] >= 0 && !send_all(fq[i], body, len), "request %d sent",
			            i);
			free(body);
		}
		for (int i = 0; i < NQ; i++) {
			int got = read_reply(fq[i], &r) == 0;
			snprintf(codes + strlen(codes), sizeof(codes) - strlen(codes), " %d",
			         got ? r.code : -1);
			if (got && r.code == 503 && strstr(r.head, "Retry-After: "))
				n503++;
			else if (r.code == 200 && r.len == nwant)
				n200++;
			else
				nbad++;
			reply_free(&r);
		}
		RXT_CHECK(n503 >= 1 && n200 >= 1 && nbad == 0,
		          "a full queue: %d refused with Retry-After, %d served, %d else (%s)",
		          n503, n200, nbad, codes);
	}
	RXT_CHECK(get("/metrics", &r) == 0 && r.code == 200 &&
	                  strstr(r.body, "retex_requests_total{route=\"tryon\",code=\"200\"}") &&
	                  strstr(r.body, "retex_tryon_seconds_bucket") &&
	                  strstr(r.body, "retex_garment_cache_hits_total") &&
	                  strstr(r.body, "retex_resident_bytes"),
	          "metrics");
	reply_free(&r);
	/* Each try-on above found its garments in the store. */
	RXT_CHECK(metric("retex_garment_cache_hits_total") >= 5 &&
	                  metric("retex_garment_cache_misses_total") == 0,
	          "store hits %g, misses %g", metric("retex_garment_cache_hits_total"),
	          metric("retex_garment_cache_misses_total"));
	{
		/* SIGTERM with a try-on in flight: it is answered, then exit 0. */
		char *body = NULL;
		size_t len = 0;
		int fa;
		n = scene_parts(p, "shirt7");
		const char *ok200 = "retex_requests_total{route=\"tryon\",code=\"200\"}";
		double served = metric(ok200), t0 = rx_now_ms();
		fa = request_fd("POST", "/v1/tryon", NULL, p, n, &len, &body);
		RXT_REQUIRE(fa >= 0 && !send_all(fa, body, len), "last request");
		free(body);
		/* SIGTERM once it is admitted (a fixed wait was too short on a
		 * loaded machine), or answered already on a fast one */
		while (metric("retex_in_flight") < 1 && metric(ok200) == served &&
		       rx_now_ms() - t0 < 20000)
			usleep(2000);
		kill(pid, SIGTERM);
		RXT_CHECK(read_reply(fa, &r) == 0 && r.code == 200 && r.len == nwant,
		          "in flight at SIGTERM: answered %d", r.code);
		reply_free(&r);
		RXT_CHECK(wait_exit(pid, 30) == 0, "exit 0 after SIGTERM");
	}
	/* No token, no listening beyond loopback. */
	snprintf(args, sizeof(args), "serve --listen 0.0.0.0:0 --catalogue '%s'", cat);
	{
		int rc = run(args);
		char *err = slurp("err", NULL);
		RXT_CHECK(rc == 2 && err && strstr(err, "--token-file"),
		          "a non-loopback address needs a token: %d %s", rc, err ? err : "");
		free(err);
	}
	free(color), free(depth), free(ir), free(mask), free(gphoto), free(gmask), free(want);
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
