/* retex serve against a catalogue of bad requests (issue 17): each answered
 * with its exact 4xx and a JSON {"error","field"} body, the server alive
 * after each (GET /healthz), a slow client dropped at its deadline while a
 * probe beside it is served, bearer tokens refused when missing or wrong,
 * and a good try-on still byte-identical to `retex run` at the end. The real
 * binary on loopback, a hand-written client (rxtest_http.h). */
#include <poll.h>
#include <string.h>
#include <sys/stat.h>

#include "rxtest.h"
#include "rxtest_cli.h"
#include "rxtest_http.h"

#include "core/cvwrap.h"
#include "core/image.h"
#include "serve/form.h"

static int n_bad; /* bad requests sent */

/* The server still answers its probe. */
static void alive(const char *after)
{
	struct reply r;
	RXT_CHECK(get("/healthz", &r) == 0 && r.code == 200, "healthz after %s: %d", after, r.code);
	reply_free(&r);
}

/* Checks a reply: code, a JSON error naming field (NULL: any), a header. */
static void judge(const char *what, int got, struct reply *r, int code, const char *field,
                  const char *header)
{
	char want[64] = "\"field\":\"";

	if (field)
		snprintf(want, sizeof(want), "\"field\":\"%s\"", field);
	/* A message that says something: an empty one would be a library error
	 * return that set none. */
	RXT_CHECK(got == 0 && r->code == code && r->body &&
	                  !strncmp(r->body, "{\"error\":\"", 10) && r->body[10] != '"' &&
	                  strstr(r->body, want) &&
	                  strstr(r->head, "Content-Type: application/json") &&
	                  (!header || strstr(r->head, header)),
	          "%s: want %d %s%s, got %d %s", what, code, want, header ? header : "", r->code,
	          r->body ? r->body : "(no reply)");
	/* The catalogue as docs/serving.md's table has it. */
	fprintf(stderr, "| %s | %d | %s |\n", what, r->code, r->body ? r->body : "");
	reply_free(r);
	n_bad++;
	alive(what);
}

static void bad_post(const char *what, const char *path, const char *extra, const struct part *p,
                     int n, int code, const char *field)
{
	struct reply r;
	judge(what, post(path, extra, p, n, &r), &r, code, field, NULL);
}

static void bad_tryon(const char *what, const struct part *p, int n, int code, const char *field)
{
	bad_post(what, "/v1/tryon", NULL, p, n, code, field);
}

static void bad_raw(const char *what, const char *text, size_t len, int code, const char *field,
                    const char *header)
{
	struct reply r;
	judge(what, raw(text, len, &r), &r, code, field, header);
}

/* The scene's parts with one more field. */
static int plus(struct part *p, const char *name, const char *value)
{
	int n = scene_parts(p, "shirt7");
	p[n++] = (struct part){name, value, 0};
	return n;
}

/* A PNG of w x h one-channel pixels of type t, encoded here. */
static char *png_of(int w, int h, enum rx_pixtype t, size_t *len)
{
	struct rx_image im;
	void *buf = NULL;

	if (rx_image_alloc(NULL, &im, w, h, 1, t) != RX_OK)
		return NULL;
	memset(im.data, 0x11, (size_t)w * (size_t)h * (size_t)t);
	if (rx_png_encode(NULL, &im, &buf, len) != RX_OK)
		buf = NULL;
	rx_image_free(&im);
	return buf;
}

static void catalogue_tryon(void)
{
	static const unsigned char big[] = {
	        0x89, 'P',  'N',  'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R', 0,
	        0,    0x4e, 0x20, 0,   0,    0x4e, 0x20, 8,    2, 0, 0, 0,  0,   0,   0,   0};
	static const char *const bad_ids[] = {"../x", "/etc/passwd", "a/b", "", "a b", "x%00y"};
	static const char *const bad_k[] = {"nan,365,254,205",   "inf,365,254,205",
	                                    "-365,365,254,205",  "365,365,254",
	                                    "365,365,254,205,1", "a,b,c,d"};
	static const char *const bad_unit[] = {"0", "-0.001", "nan", "mm", "1e400", ""};
	static const char *const bad_joints[] = {"not json", "[1, 2]", "{\"SpineBase\": [NaN, 1]}",
	                                         "{\"SpineBase\": [1e999, 1]}",
	                                         "{\"SpineBase\": \"x\"}"};
	struct part p[64];
	char what[128], *small, *d8;
	size_t nsmall, nd8;
	int n;

	n = scene_parts(p, "shirt7");
	p[0] = (struct part){"color", "this is not an image", 0};
	bad_tryon("a colour that is not an image", p, n, 422, "color");
	n = scene_parts(p, "shirt7");
	p[0] = (struct part){"color", color, ncolor / 2};
	bad_tryon("a truncated colour PNG", p, n, 422, "color");
	n = scene_parts(p, "shirt7");
	p[1] = (struct part){"depth", color, ncolor};
	bad_tryon("an 8-bit RGB depth", p, n, 422, "depth");
	d8 = png_of(512, 424, RX_PIX_U8, &nd8);
	RXT_CHECK(d8 != NULL, "an 8-bit gray PNG");
	if (!d8)
		return;
	n = scene_parts(p, "shirt7");
	p[1] = (struct part){"depth", d8, nd8};
	bad_tryon("an 8-bit gray depth", p, n, 422, "depth");
	free(d8);
	n = scene_parts(p, "shirt7");
	p[0] = (struct part){"color", depth, ndepth};
	bad_tryon("a 16-bit colour", p, n, 422, "color");
	small = png_of(64, 48, RX_PIX_U16, &nsmall);
	RXT_CHECK(small != NULL, "a small 16-bit PNG");
	if (!small)
		return;
	n = scene_parts(p, "shirt7");
	p[1] = (struct part){"depth", small, nsmall};
	bad_tryon("a depth smaller than the colour", p, n, 422, "depth");
	n = scene_parts(p, "shirt7");
	p[2] = (struct part){"ir", small, nsmall};
	bad_tryon("an ir smaller than the colour", p, n, 422, "ir");
	free(small);
	n = scene_parts(p, "shirt7");
	p[0] = (struct part){"color", (const char *)big, sizeof(big)};
	bad_tryon("a colour whose header says 20000x20000", p, n, 413, "color");
	n = scene_parts(p, "shirt7");
	p[1] = (struct part){"depth", (const char *)big, sizeof(big)};
	bad_tryon("a depth whose header says 20000x20000", p, n, 413, "depth");
	n = scene_parts(p, "shirt7");
	p[1] = p[--n];
	bad_tryon("no depth", p, n, 400, "depth");
	for (size_t i = 0; i < sizeof(bad_k) / sizeof(bad_k[0]); i++) {
		snprintf(what, sizeof(what), "intrinsics '%s'", bad_k[i]);
		n = plus(p, "intrinsics", bad_k[i]);
		bad_tryon(what, p, n, 400, "intrinsics");
	}
	for (size_t i = 0; i < sizeof(bad_unit) / sizeof(bad_unit[0]); i++) {
		snprintf(what, sizeof(what), "depth_unit_m '%s'", bad_unit[i]);
		n = plus(p, "depth_unit_m", bad_unit[i]);
		bad_tryon(what, p, n, 400, "depth_unit_m");
	}
	for (size_t i = 0; i < sizeof(bad_joints) / sizeof(bad_joints[0]); i++) {
		snprintf(what, sizeof(what), "joints '%s'", bad_joints[i]);
		n = plus(p, "joints", bad_joints[i]);
		bad_tryon(what, p, n, 422, "joints");
	}
	n = scene_parts(p, "nosuch");
	bad_tryon("an unknown garment", p, n, 404, "garment");
	for (size_t i = 0; i < sizeof(bad_ids) / sizeof(bad_ids[0]); i++) {
		snprintf(what, sizeof(what), "garment id '%s'", bad_ids[i]);
		n = scene_parts(p, bad_ids[i]);
		bad_tryon(what, p, n, 400, "garment");
	}
	n = scene_parts(p, "shirt7");
	p[n - 1] = (struct part){"garment", "shirt7\0x", 8};
	bad_tryon("a garment id with a NUL", p, n, 400, "garment");
	n = scene_parts(p, "shirt7");
	while (n < 4 + RX_FORM_MAX_GARMENTS + 1)
		p[n++] = (struct part){"garment", "shirt7", 0};
	bad_tryon("too many garments", p, n, 413, "garment");
	n = scene_parts(p, "shirt7");
	while (n < 60)
		p[n++] = (struct part){"joints", "{}", 0};
	bad_tryon("too many fields", p, n, 400, "");
	n = plus(p, "method", "bogus");
	bad_tryon("an unknown method", p, n, 400, "method");
	n = plus(p, "color", "x");
	bad_tryon("two colours", p, n, 400, "color");
	n = plus(p, "depth_unit_m", "0.001");
	p[n++] = (struct part){"depth_unit_m", "0.001", 0};
	bad_tryon("two depth units", p, n, 400, "depth_unit_m");
	n = plus(p, "colour", "x");
	bad_tryon("an unknown field", p, n, 400, "");
	n = scene_parts(p, "shirt7");
	p[n++] = (struct part){"a-name-longer-than-the-thirty-two-bytes-of-a-field", "x", 0};
	bad_tryon("a field name too long", p, n, 400, "");
}

static void catalogue_garments(void)
{
	struct part g[4] = {
	        {"photo", gphoto, ngphoto}, {"type", "tshirt", 0}, {"mask", gmask, ngmask}};

	g[0] = g[2];
	bad_post("an upload without a photo", "/v1/garments", NULL, g, 2, 400, "photo");
	g[0] = (struct part){"photo", gphoto, ngphoto};
	bad_post("an upload without a type", "/v1/garments", NULL, (struct part[]){g[0], g[2]}, 2,
	         400, "type");
	g[1].data = "hat";
	bad_post("an upload of an unknown type", "/v1/garments", NULL, g, 3, 422, "type");
	g[1].data = "tshirt";
	g[0] = (struct part){"photo", "GIF89a not really", 0};
	bad_post("an upload whose photo is not an image", "/v1/garments", NULL, g, 3, 422, "photo");
	g[0] = (struct part){"photo", gphoto, ngphoto};
	g[2] = (struct part){"mask", color, ncolor};
	bad_post("an upload whose mask is another size", "/v1/garments", NULL, g, 3, 422, "mask");
	g[2] = (struct part){"type", "pants", 0};
	bad_post("an upload with two types", "/v1/garments", NULL, g, 3, 400, "type");
}

#define HEAD "Host: t\r\nConnection: close\r\n"
#define MP   "Content-Type: multipart/form-data; boundary=xyzzy\r\n"

static void catalogue_http(void)
{
	char req[512];

	bad_raw("a truncated multipart body",
	        "POST /v1/tryon HTTP/1.1\r\n" HEAD MP "Content-Length: 19\r\n\r\n--xyzzy\r\n"
	        "Content-Di",
	        0, 400, "", NULL);
	bad_raw("a multipart body without its closing boundary",
	        "POST /v1/tryon HTTP/1.1\r\n" HEAD MP "Content-Length: 58\r\n\r\n--xyzzy\r\n"
	        "Content-Disposition: form-data; name=\"color\"\r\n\r\nab",
	        0, 400, "", NULL);
	/* The bytes past Content-Length are not this body's: it ends inside
	 * its first part. */
	bad_raw("a body longer than its Content-Length",
	        "POST /v1/tryon HTTP/1.1\r\n" HEAD MP "Content-Length: 20\r\n\r\n--xyzzy\r\n"
	        "Content-Disposition: form-data; name=\"color\"\r\n\r\naaaaaaaa\r\n--xyzzy--\r\n",
	        0, 400, "", NULL);
	bad_raw("multipart without a boundary",
	        "POST /v1/tryon HTTP/1.1\r\n" HEAD
	        "Content-Type: multipart/form-data\r\nContent-Length: 2\r\n\r\nab",
	        0, 400, "", NULL);
	bad_raw("a JSON body",
	        "POST /v1/tryon HTTP/1.1\r\n" HEAD
	        "Content-Type: application/json\r\nContent-Length: 2\r\n\r\n{}",
	        0, 415, "", NULL);
	bad_raw("a text body",
	        "POST /v1/garments HTTP/1.1\r\n" HEAD
	        "Content-Type: text/plain\r\nContent-Length: 2\r\n\r\nab",
	        0, 415, "", NULL);
	bad_raw("a body without a Content-Type",
	        "POST /v1/tryon HTTP/1.1\r\n" HEAD "Content-Length: 2\r\n\r\nab", 0, 415, "", NULL);
	bad_raw("an urlencoded form",
	        "POST /v1/tryon HTTP/1.1\r\n" HEAD
	        "Content-Type: application/x-www-form-urlencoded\r\nContent-Length: 3\r\n\r\na=b",
	        0, 415, "", NULL);
	bad_raw("a Content-Length beyond the limit",
	        "POST /v1/tryon HTTP/1.1\r\n" HEAD MP "Content-Length: 999999999\r\n\r\n", 0, 413,
	        "", NULL);
	{
		/* Chunked, so no length to judge by: refused as it streams (9 MiB
		 * in 64 KiB chunks against --max-body-mb 8). */
		static const char pre[] = "--xyzzy\r\nContent-Disposition: form-data; "
		                          "name=\"color\"\r\n\r\n";
		size_t cap = (9u << 20) + 65536, len;
		char *b = malloc(cap);
		len = (size_t)snprintf(b, cap,
		                       "POST /v1/tryon HTTP/1.1\r\n" HEAD MP
		                       "Transfer-Encoding: chunked\r\n\r\n%zx\r\n%s\r\n",
		                       sizeof(pre) - 1, pre);
		for (int i = 0; i < 144; i++) {
			len += (size_t)snprintf(b + len, cap - len, "10000\r\n");
			memset(b + len, 'a', 65536);
			len += 65536;
			len += (size_t)snprintf(b + len, cap - len, "\r\n");
		}
		len += (size_t)snprintf(b + len, cap - len, "0\r\n\r\n");
		bad_raw("a chunked body beyond the limit", b, len, 413, "", NULL);
		free(b);
	}
	{
		/* libmicrohttpd's own 400 (HTML): it never reaches the server. */
		struct reply r;
		RXT_CHECK(raw("POST /v1/tryon HTTP/1.1\r\n" HEAD MP
		              "Transfer-Encoding: chunked\r\n\r\nzz\r\n",
		              0, &r) == 0 &&
		                  r.code == 400,
		          "a chunk size that is not hex: %d", r.code);
		reply_free(&r);
		n_bad++;
		alive("a chunk size that is not hex");
	}
	bad_raw("an unknown route", "GET /v1/nothing HTTP/1.1\r\n" HEAD "\r\n", 0, 404, "", NULL);
	bad_raw("a path outside the routes", "GET /../../etc/passwd HTTP/1.1\r\n" HEAD "\r\n", 0,
	        404, "", NULL);
	bad_raw("GET of the try-on", "GET /v1/tryon HTTP/1.1\r\n" HEAD "\r\n", 0, 405, "",
	        "Allow: POST");
	bad_raw("DELETE of the garments", "DELETE /v1/garments HTTP/1.1\r\n" HEAD "\r\n", 0, 405,
	        "", "Allow: GET, HEAD, POST");
	bad_raw("POST of the probe",
	        "POST /healthz HTTP/1.1\r\n" HEAD MP "Content-Length: 0\r\n\r\n", 0, 405, "",
	        "Allow: GET, HEAD");
	snprintf(req, sizeof(req), "PUT /metrics HTTP/1.1\r\n" HEAD "Content-Length: 0\r\n\r\n");
	bad_raw("PUT of the metrics", req, 0, 405, "", "Allow: GET, HEAD");
}

/* One byte a second into a body: dropped at the --timeout 2 deadline, while
 * a probe on another connection is answered meanwhile. */
static void slow_client(void)
{
	const char *h = "POST /v1/tryon HTTP/1.1\r\n" HEAD MP "Content-Length: 1000\r\n\r\n"
	                "--xyzzy\r\nContent-Disposition: form-data; name=\"color\"\r\n\r\n";
	struct reply r = {0};
	int fd = connect_local(), sent, probes = 0, cut = 0;
	double t0 = rx_now_ms();

	sent = fd >= 0 && !send_all(fd, h, strlen(h));
	for (int i = 0; sent && i < 10 && !cut; i++) {
		struct reply pr;
		double t = rx_now_ms();
		if (send(fd, "a", 1, MSG_NOSIGNAL) != 1)
			cut = 1;
		if (get("/healthz", &pr) == 0 && pr.code == 200 && rx_now_ms() - t < 900)
			probes++;
		reply_free(&pr);
		while (!cut && rx_now_ms() - t < 1000) {
			char c;
			struct timeval tv = {0, 50000};
			setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
			/* A reply (the 408) or the close ends the dribble. */
			if (recv(fd, &c, 1, MSG_PEEK) >= 0)
				cut = 1;
		}
	}
	RXT_CHECK(sent && cut && rx_now_ms() - t0 < 5000 && probes >= 1,
	          "a slow client: cut %d after %.0f ms, %d probes served beside it", cut,
	          rx_now_ms() - t0, probes);
	if (fd >= 0) {
		struct timeval tv = {5, 0};
		setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
		/* Cut off: a 408, or the connection closed before it could be sent. */
		RXT_CHECK(read_reply(fd, &r) != 0 || r.code == 408, "the slow client's answer: %d",
		          r.code);
		reply_free(&r);
	}
	alive("the slow client");
}

/* Bodies being read hold at most (workers + queue) x --max-body-mb between
 * them (3 x 8 MiB here): three 7 MiB bodies held open, a fourth is 503. */
static void body_budget(void)
{
	const size_t big = 7u << 20;
	static const char pre[] =
	        "--xyzzy\r\nContent-Disposition: form-data; name=\"color\"\r\n\r\n";
	char head[512], *b = malloc(big);
	int fd[3];
	double t0 = rx_now_ms();
	struct reply r = {0};

	memset(b, 'a', big);
	snprintf(head, sizeof(head),
	         "POST /v1/tryon HTTP/1.1\r\n" HEAD MP "Content-Length: %zu\r\n\r\n%s",
	         big + 2 * (sizeof(pre) - 1) + 64, pre);
	for (int i = 0; i < 3; i++)
		fd[i] = connect_local(), send_all(fd[i], head, strlen(head)),
		send_all(fd[i], b, big);
	while (metric("retex_request_body_bytes") < 3.0 * big && rx_now_ms() - t0 < 1500)
		usleep(10000);
	{
		size_t len;
		struct part p = {"color", b, big};
		char *body = form_body(&p, 1, &len), h[512];
		int f4 = connect_local();
		snprintf(h, sizeof(h),
		         "POST /v1/tryon HTTP/1.1\r\n" HEAD "Content-Type: multipart/form-data; "
		         "boundary=" BOUNDARY "\r\nContent-Length: %zu\r\n\r\n",
		         len);
		RXT_CHECK(f4 >= 0 && !send_all(f4, h, strlen(h)) && !send_all(f4, body, len) &&
		                  read_reply(f4, &r) == 0 && r.code == 503 &&
		                  strstr(r.head, "Retry-After: ") && strstr(r.body, "busy"),
		          "a body beyond the bodies' budget: %d %s", r.code, r.body ? r.body : "");
		reply_free(&r);
		free(body);
	}
	for (int i = 0; i < 3; i++)
		if (fd[i] >= 0)
			close(fd[i]);
	free(b);
	n_bad++;
	alive("the bodies' budget");
}

/* A body that arrives in two pieces, the second the last d bytes: d 21-24
 * split the closing delimiter's "\r\n--" (24 bytes with its "--\r\n"),
 * where libmicrohttpd's post processor gave those bytes to the last field
 * (server.c, feed). The answers must be those of the whole body. */
static void split_at(const struct part *p, int n, size_t d, int code, const char *want,
                     size_t nwant)
{
	char *body = NULL;
	size_t len = 0;
	int fd = request_fd("POST", "/v1/tryon", NULL, p, n, &len, &body);
	struct reply r = {0};
	int ok = fd >= 0 && len > d && !send_all(fd, body, len - d);

	usleep(20000); /* the server reads the first piece alone */
	ok = ok && !send_all(fd, body + len - d, d) && read_reply(fd, &r) == 0;
	RXT_CHECK(ok && r.code == code &&
	                  (!want ? r.body && strstr(r.body, "\"field\":\"color\"")
	                         : r.len == nwant && !memcmp(r.body, want, nwant)),
	          "a body split %zu bytes before its end: %d %s", d, r.code,
	          r.body && !want ? r.body : "");
	if (fd >= 0)
		close(fd);
	reply_free(&r);
	free(body);
}

static void split_bodies(const char *want, size_t nwant)
{
	struct part p[8];
	int n = scene_parts(p, "shirt7");

	p[0].len = ncolor / 2; /* a truncated colour: a quick 422 */
	for (size_t d = 20; d <= 26; d++)
		split_at(p, n, d, 422, NULL, 0);
	n = scene_parts(p, "shirt7");
	split_at(p, n, 22, 200, want, nwant);
	alive("bodies split in the closing delimiter");
}

/* Sends a whole try-on of shirt7 on a new connection; its fd (-1: failed). */
static int send_tryon(void)
{
	struct part p[8];
	char *body = NULL;
	size_t len = 0;
	int n = scene_parts(p, "shirt7");
	int fd = request_fd("POST", "/v1/tryon", NULL, p, n, &len, &body);

	if (fd >= 0 && send_all(fd, body, len)) {
		close(fd);
		fd = -1;
	}
	free(body);
	return fd;
}

/* Waits until a gauge of /metrics reads want (15 s at most). */
static int reaches(const char *gauge, int want)
{
	double t0 = rx_now_ms();

	while (metric(gauge) != want && rx_now_ms() - t0 < 15000)
		usleep(5000);
	return metric(gauge) == want;
}

/* One worker, queue 2: A runs, B waits, then C: B is served before C.
 * (Admission is by ticket. The bug it replaced was a newcomer taking a
 * freed worker before the woken waiter ran, on a loaded machine; this
 * order check passed on that code too, the loadtest's p99 at concurrency
 * 8 is what showed it: docs/serving.md.) */
static void first_come_first_served(void)
{
	int a = send_tryon(), b, c;
	struct reply r;
	struct pollfd pc;

	RXT_CHECK(a >= 0 && reaches("retex_in_flight", 1), "A running");
	b = send_tryon();
	RXT_CHECK(b >= 0 && reaches("retex_queue_depth", 1), "B waiting");
	c = send_tryon();
	RXT_CHECK(c >= 0 && reaches("retex_queue_depth", 2), "C waiting");
	RXT_CHECK(read_reply(a, &r) == 0 && r.code == 200, "A: %d", r.code);
	reply_free(&r);
	RXT_CHECK(read_reply(b, &r) == 0 && r.code == 200, "B: %d", r.code);
	reply_free(&r);
	/* C's try-on starts after B's: no reply yet the moment B has its own. */
	pc = (struct pollfd){c, POLLIN, 0};
	RXT_CHECK(poll(&pc, 1, 0) == 0, "C was served before B");
	RXT_CHECK(read_reply(c, &r) == 0 && r.code == 200, "C: %d", r.code);
	reply_free(&r);
}

/* With --token-file: /v1/ needs the bearer token, the probes do not. */
static void tokens(const char *cat)
{
	static const char token[] = "0123456789abcdef-token";
	char tf[4200];
	const char *args[] = {"--catalogue", cat, "--render", "cpu", "--token-file", tf, NULL};
	struct reply r;
	FILE *f;
	pid_t pid;

	snprintf(tf, sizeof(tf), "%s/token", tmp);
	f = fopen(tf, "w");
	RXT_CHECK(f && fprintf(f, "%s\n", token) > 0 && !fclose(f), "token file");
	pid = start_server_argv(args);
	RXT_CHECK(pid > 0, "server with a token started");
	if (pid <= 0)
		return;
	bad_raw("no bearer token", "GET /v1/garments HTTP/1.1\r\n" HEAD "\r\n", 0, 401, "",
	        "WWW-Authenticate: Bearer");
	bad_raw("a wrong bearer token",
	        "GET /v1/garments HTTP/1.1\r\n" HEAD
	        "Authorization: Bearer 0123456789abcdef-tokeN\r\n\r\n",
	        0, 401, "", "WWW-Authenticate: Bearer");
	bad_raw("a token prefix",
	        "GET /v1/garments HTTP/1.1\r\n" HEAD "Authorization: Bearer 0123456789\r\n\r\n", 0,
	        401, "", NULL);
	{
		struct part p[8];
		int n = scene_parts(p, "shirt7");
		bad_tryon("a try-on without a token", p, n, 401, "");
	}
	RXT_CHECK(raw("GET /v1/garments HTTP/1.1\r\n" HEAD
	              "Authorization: Bearer 0123456789abcdef-token\r\n\r\n",
	              0, &r) == 0 &&
	                  r.code == 200 && strstr(r.body, "shirt7"),
	          "the right token: %d", r.code);
	reply_free(&r);
	kill(pid, SIGTERM);
	RXT_CHECK(wait_exit(pid, 30) == 0, "the token server exits 0");
}

int main(void)
{
	char cat[4200];
	const char *sargs[] = {"--catalogue", cat, "--render",  "cpu", "--workers",     "1",
	                       "--queue",     "2", "--timeout", "2",   "--max-body-mb", "8",
	                       NULL};
	struct part p[8];
	struct reply r;
	char *want;
	size_t nwant;
	pid_t pid;
	int n;

	if ((n = serve_fixture(cat, sizeof(cat), &want, &nwant)))
		return n;
	pid = start_server_argv(sargs);
	RXT_REQUIRE(pid > 0, "server started");
	catalogue_tryon();
	catalogue_garments();
	catalogue_http();
	slow_client();
	body_budget();
	split_bodies(want, nwant);
	fprintf(stderr, "%d bad requests\n", n_bad);
	RXT_CHECK(n_bad >= 30, "the catalogue has %d bad requests", n_bad);
	first_come_first_served();
	/* Still serving the good ones, bit for bit. */
	n = scene_parts(p, "shirt7");
	RXT_CHECK(post("/v1/tryon", NULL, p, n, &r) == 0 && r.code == 200 && r.len == nwant &&
	                  !memcmp(r.body, want, nwant),
	          "a good try-on after the catalogue: %d, %zu bytes", r.code, r.len);
	reply_free(&r);
	/* Every bad request was counted as a 4xx, none as a 5xx but the one
	 * 503 of the bodies' budget. */
	RXT_CHECK(get("/metrics", &r) == 0 && r.code == 200, "metrics: %d", r.code);
	{
		int n5 = 0;
		for (const char *c = r.body; c && (c = strstr(c, "code=\"5")); c++)
			n5 += strncmp(c, "code=\"503\"", 10) != 0;
		RXT_CHECK(n5 == 0 &&
		                  strstr(r.body ? r.body : "",
		                         "retex_requests_total{route=\"tryon\",code=\"503\"} 1\n"),
		          "no 5xx in the metrics but one 503:\n%s", r.body ? r.body : "");
	}
	reply_free(&r);
	kill(pid, SIGTERM);
	RXT_CHECK(wait_exit(pid, 30) == 0, "exit 0 after SIGTERM");
	tokens(cat);
	(void)lines;
	free(color), free(depth), free(ir), free(mask), free(gphoto), free(gmask), free(want);
	rx_fs_remove_tree(NULL, tmp);
	return rxt_done();
}
