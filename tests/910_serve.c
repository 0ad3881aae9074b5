/* retex serve as a client meets it, over loopback with a hand-written HTTP
 * client: probes, the garment list and upload, a try-on whose PNG is byte
 * for byte `retex run`'s retextured.png, several garments as
 * multipart/mixed, bad requests answered 4xx with {"error","field"} while
 * the server keeps serving, a full queue answered 503 with Retry-After, a
 * slow client cut off, and SIGTERM finishing the request in flight. */
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "rxtest.h"
#include "rxtest_cli.h"

static int port;
static char *color, *depth, *ir, *mask, *gphoto, *gmask;
static size_t ncolor, ndepth, nir, nmask, ngphoto, ngmask;

struct reply {
	int code;
	char *head, *body; /* NUL-terminated; body may hold NULs (len) */
	size_t len;
};

static void reply_free(struct reply *r)
{
	free(r->head);
	free(r->body);
	memset(r, 0, sizeof(*r));
}

static int connect_local(void)
{
	struct sockaddr_in sa;
	int fd = socket(AF_INET, SOCK_STREAM, 0);
	struct timeval tv = {60, 0};

	memset(&sa, 0, sizeof(sa));
	sa.sin_family = AF_INET;
	sa.sin_port = htons((uint16_t)port);
	sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	if (fd < 0 || connect(fd, (struct sockaddr *)&sa, sizeof(sa)) != 0) {
		if (fd >= 0)
			close(fd);
		return -1;
	}
	setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
	return fd;
}

static int send_all(int fd, const void *p, size_t n)
{
	const char *c = p;
	while (n) {
		ssize_t k = send(fd, c, n, MSG_NOSIGNAL);
		if (k <= 0)
			return -1;
		c += k;
		n -= (size_t)k;
	}
	return 0;
}

/* Reads to the end (the requests say Connection: close). */
static int read_reply(int fd, struct reply *r)
{
	size_t cap = 1 << 16, n = 0;
	char *buf = malloc(cap), *sep;

	memset(r, 0, sizeof(*r));
	for (;;) {
		ssize_t k;
		if (n + 1 >= cap) {
			char *nb = realloc(buf, cap *= 2);
			if (!nb)
				break;
			buf = nb;
		}
		if ((k = recv(fd, buf + n, cap - n - 1, 0)) <= 0)
			break;
		n += (size_t)k;
	}
	close(fd);
	buf[n] = '\0';
	if (!(sep = strstr(buf, "\r\n\r\n")) || sscanf(buf, "HTTP/1.1 %d", &r->code) != 1) {
		free(buf);
		return -1;
	}
	r->head = strndup(buf, (size_t)(sep - buf));
	r->len = n - (size_t)(sep + 4 - buf);
	r->body = malloc(r->len + 1);
	memcpy(r->body, sep + 4, r->len);
	r->body[r->len] = '\0';
	free(buf);
	return 0;
}

struct part {
	const char *name;
	const char *data;
	size_t len; /* 0: strlen(data) */
};

#define BOUNDARY "rxtestBOUNDARY42"

/* A multipart/form-data request; extra headers end with \r\n each. */
static int request_fd(const char *method, const char *path, const char *extra, const struct part *p,
                      int n, size_t *body_len, char **body_out)
{
	size_t cap = 4096, len = 0;
	char *body, head[2048];
	int fd;

	for (int i = 0; i < n; i++)
		cap += (p[i].len ? p[i].len : strlen(p[i].data)) + 256;
	body = malloc(cap);
	for (int i = 0; i < n; i++) {
		size_t l = p[i].len ? p[i].len : strlen(p[i].data);
		len += (size_t)snprintf(body + len, cap - len,
		                        "--" BOUNDARY
		                        "\r\nContent-Disposition: form-data; name=\"%s\"; "
		                        "filename=\"f\"\r\n\r\n",
		                        p[i].name);
		memcpy(body + len, p[i].data, l);
		len += l;
		len += (size_t)snprintf(body + len, cap - len, "\r\n");
	}
	len += (size_t)snprintf(body + len, cap - len, "--" BOUNDARY "--\r\n");
	snprintf(head, sizeof(head),
	         "%s %s HTTP/1.1\r\nHost: t\r\nConnection: close\r\n%sContent-Type: "
	         "multipart/form-data; boundary=" BOUNDARY "\r\nContent-Length: %zu\r\n\r\n",
	         method, path, extra ? extra : "", len);
	if ((fd = connect_local()) < 0 || send_all(fd, head, strlen(head)) ||
	    (!body_out && send_all(fd, body, len))) {
		free(body);
		if (fd >= 0)
			close(fd);
		return -1;
	}
	if (body_out) {
		*body_out = body;
		*body_len = len;
	} else {
		free(body);
	}
	return fd;
}

static int post(const char *path, const char *extra, const struct part *p, int n, struct reply *r)
{
	int fd = request_fd("POST", path, extra, p, n, NULL, NULL);
	return fd < 0 ? -1 : read_reply(fd, r);
}

static int raw(const char *text, size_t len, struct reply *r)
{
	int fd = connect_local();
	if (fd < 0 || send_all(fd, text, len ? len : strlen(text))) {
		if (fd >= 0)
			close(fd);
		return -1;
	}
	return read_reply(fd, r);
}

static int get(const char *path, struct reply *r)
{
	char req[512];
	snprintf(req, sizeof(req), "GET %s HTTP/1.1\r\nHost: t\r\nConnection: close\r\n\r\n", path);
	return raw(req, 0, r);
}

/* The scene's parts, optionally one replaced or dropped (NULL data). */
static int scene_parts(struct part *p, const char *garment)
{
	int n = 0;
	p[n++] = (struct part){"color", color, ncolor};
	p[n++] = (struct part){"depth", depth, ndepth};
	p[n++] = (struct part){"ir", ir, nir};
	p[n++] = (struct part){"mask", mask, nmask};
	p[n++] = (struct part){"garment", garment, 0};
	return n;
}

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

/* The server as a child of this test (so waitpid sees its exit status),
 * stdout and stderr to tmp/srv.out and tmp/srv.err; its port from stdout. */
static pid_t start_server(const char *cat)
{
	char out[4200], err[4200];
	double t0 = rx_now_ms();
	pid_t pid;

	snprintf(out, sizeof(out), "%s/srv.out", tmp);
	snprintf(err, sizeof(err), "%s/srv.err", tmp);
	if ((pid = fork()) == 0) {
		if (!freopen(out, "w", stdout) || !freopen(err, "w", stderr))
			_exit(127);
		execl(bin, bin, "serve", "--listen", "127.0.0.1:0", "--catalogue", cat, "--render",
		      "cpu", "--workers", "1", "--queue", "0", "--timeout", "2", "--max-body-mb",
		      "8", (char *)NULL);
		_exit(127);
	}
	port = 0;
	while (pid > 0 && !port && rx_now_ms() - t0 < 60000) {
		char *o = slurp("srv.out", NULL), *c = o ? strstr(o, "127.0.0.1:") : NULL;
		if (c)
			port = atoi(c + 10);
		free(o);
		if (!port)
			usleep(50000);
	}
	return port ? pid : -1;
}

/* Waits for pid to exit; its status, or -1 after timeout_s. */
static int wait_exit(pid_t pid, int timeout_s)
{
	for (int i = 0; i < timeout_s * 20; i++) {
		int status;
		if (waitpid(pid, &status, WNOHANG) == pid)
			return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
		usleep(50000);
	}
	return -1;
}

int main(void)
{
	char args[8192], cat[4200], dst[4300];
	struct part p[12];
	struct reply r;
	char *want;
	size_t nwant;
	pid_t pid;
	int n;

	bin = getenv("RETEX_BIN");
	if (!bin)
		RXT_SKIP("RETEX_BIN not set (run through ctest)");
	RXT_REQUIRE(mkdtemp(tmp) != NULL, "tmpdir");
	snprintf(args, sizeof(args), "synth --garment tshirt --seed 7 -o '%s/a'", tmp);
	RXT_REQUIRE(run(args) == 0, "synth");
	snprintf(args, sizeof(args),
	         "run --scene '%s/a/scene' --garment '%s/a/garment' -o '%s/r' --render cpu", tmp,
	         tmp, tmp);
	RXT_REQUIRE(run(args) == 0, "retex run");
	snprintf(cat, sizeof(cat), "%s/cat", tmp);
	snprintf(dst, sizeof(dst), "%s/shirt7", cat);
	RXT_REQUIRE(mkdir(cat, 0755) == 0, "catalogue");
	snprintf(args, sizeof(args), "cp -r '%s/a/garment' '%s'", tmp, dst);
	RXT_REQUIRE(system(args) == 0, "catalogue garment");
	color = slurp("a/scene/color.png", &ncolor);
	depth = slurp("a/scene/depth.png", &ndepth);
	ir = slurp("a/scene/ir.png", &nir);
	mask = slurp("a/scene/mask.png", &nmask);
	gphoto = slurp("a/garment/image.png", &ngphoto);
	gmask = slurp("a/garment/mask.png", &ngmask);
	want = slurp("r/retextured.png", &nwant);
	RXT_REQUIRE(color && depth && ir && mask && gphoto && gmask && want, "inputs");

	pid = start_server(cat);
	RXT_REQUIRE(pid > 0, "server started");
	RXT_CHECK(get("/healthz", &r) == 0 && r.code == 200 && !strcmp(r.body, "ok\n"), "healthz");
	reply_free(&r);
	RXT_CHECK(get("/readyz", &r) == 0 && r.code == 200, "readyz");
	reply_free(&r);
	RXT_CHECK(get("/v1/garments", &r) == 0 && r.code == 200 &&
	                  strstr(r.body, "{\"id\":\"shirt7\",\"type\":\"tshirt\"}"),
	          "garments: %s", r.body ? r.body : "");
	reply_free(&r);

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
		/* A full queue (one worker, no queue): 503 with Retry-After. */
		char *body = NULL;
		size_t len = 0;
		int fa;
		n = scene_parts(p, "shirt7");
		fa = request_fd("POST", "/v1/tryon", NULL, p, n, &len, &body);
		RXT_REQUIRE(fa >= 0 && !send_all(fa, body, len), "first request");
		free(body);
		usleep(150000); /* admitted: its try-on takes longer than this */
		RXT_CHECK(post("/v1/tryon", NULL, p, n, &r) == 0 && r.code == 503 &&
		                  strstr(r.head, "Retry-After: "),
		          "a full queue: %d", r.code);
		reply_free(&r);
		RXT_CHECK(read_reply(fa, &r) == 0 && r.code == 200 && r.len == nwant,
		          "the first one is served: %d", r.code);
		reply_free(&r);
	}
	RXT_CHECK(get("/metrics", &r) == 0 && r.code == 200 &&
	                  strstr(r.body, "retex_requests_total{route=\"tryon\",code=\"200\"}") &&
	                  strstr(r.body, "retex_tryon_seconds_bucket") &&
	                  strstr(r.body, "retex_garment_cache_hits_total") &&
	                  strstr(r.body, "retex_resident_bytes"),
	          "metrics");
	reply_free(&r);
	{
		/* SIGTERM with a try-on in flight: it is answered, then exit 0. */
		char *body = NULL;
		size_t len = 0;
		int fa;
		n = scene_parts(p, "shirt7");
		fa = request_fd("POST", "/v1/tryon", NULL, p, n, &len, &body);
		RXT_REQUIRE(fa >= 0 && !send_all(fa, body, len), "last request");
		free(body);
		usleep(150000);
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
	(void)lines;
	free(color), free(depth), free(ir), free(mask), free(gphoto), free(gmask), free(want);
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
