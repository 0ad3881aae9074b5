/* A hand-written HTTP/1.1 client on loopback for the tests of retex serve
 * (910, 911, 912): one request a connection (Connection: close), multipart
 * bodies built from parts, raw bytes for requests no client library would
 * send, the server as a child process, and the fixture the tests share.
 * Needs rxtest.h and rxtest_cli.h first (bin, tmp, run, slurp). */
#ifndef RX_TESTS_RXTEST_HTTP_H
#define RX_TESTS_RXTEST_HTTP_H

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static int port;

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

/* Reads to the end (the requests say Connection: close), then closes fd. */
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

/* The multipart/form-data body of parts p (malloc'ed, *len bytes). */
static char *form_body(const struct part *p, int n, size_t *len_out)
{
	size_t cap = 4096, len = 0;
	char *body;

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
	*len_out = len;
	return body;
}

/* A multipart/form-data request; extra headers end with \r\n each. With
 * body_out the body is handed back unsent (the caller sends it). */
static int request_fd(const char *method, const char *path, const char *extra, const struct part *p,
                      int n, size_t *body_len, char **body_out)
{
	size_t len;
	char *body = form_body(p, n, &len), head[2048];
	int fd;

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

	memset(r, 0, sizeof(*r));
	return fd < 0 ? -1 : read_reply(fd, r);
}

/* Raw request bytes (len 0: strlen(text)). */
static int raw(const char *text, size_t len, struct reply *r)
{
	int fd = connect_local();

	memset(r, 0, sizeof(*r));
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

/* The synthetic scene's files and its garment's photo and mask (the test
 * reads them). */
static char *color, *depth, *ir, *mask, *gphoto, *gmask;
static size_t ncolor, ndepth, nir, nmask, ngphoto, ngmask;

/* The serve tests' fixture: bin from RETEX_BIN (else the test is skipped), a
 * fresh tmp holding the synthetic scene and garment (seed 7) as a/, `retex
 * run`'s result of them as r/, and the catalogue folder cat (tmp/cat, into
 * cat) with the garment as shirt7; the scene's and garment's files read into
 * color ... gmask and r/retextured.png into *want (*nwant bytes: what a
 * try-on of shirt7 must answer byte for byte). 0, or rxt_done()'s status
 * after a failed step (the test returns it). */
static int serve_fixture(char *cat, size_t ncat, char **want, size_t *nwant)
{
	char args[8192], dst[4300];

	*want = NULL;
	*nwant = 0;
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
	snprintf(cat, ncat, "%s/cat", tmp);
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
	*want = slurp("r/retextured.png", nwant);
	RXT_REQUIRE(color && depth && ir && mask && gphoto && gmask && *want, "inputs");
	return 0;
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

/* A metric's value in /metrics (-1: not there). */
static double metric(const char *name)
{
	struct reply r;
	char key[128];
	double v = -1;
	const char *p;

	snprintf(key, sizeof(key), "\n%s ", name);
	if (get("/metrics", &r) == 0 && r.code == 200 && (p = strstr(r.body, key)))
		v = atof(p + strlen(key));
	reply_free(&r);
	return v;
}

/* `retex serve --listen 127.0.0.1:0 ARGS...` (NULL-terminated) as a child of
 * this test (so waitpid sees its exit status), stdout and stderr to
 * tmp/srv.out and tmp/srv.err; its port (into port) from stdout. */
static pid_t start_server_argv(const char *const *args)
{
	const char *argv[40] = {bin, "serve", "--listen", "127.0.0.1:0"};
	char out[4200], err[4200];
	double t0 = rx_now_ms();
	int n = 4;
	pid_t pid;

	for (; *args && n < 39; args++)
		argv[n++] = *args;
	argv[n] = NULL;
	snprintf(out, sizeof(out), "%s/srv.out", tmp);
	snprintf(err, sizeof(err), "%s/srv.err", tmp);
	unlink(out); /* an earlier server's address is not this one's */
	if ((pid = fork()) == 0) {
		/* A test that dies leaves no server behind. */
		prctl(PR_SET_PDEATHSIG, SIGTERM);
		if (!freopen(out, "w", stdout) || !freopen(err, "w", stderr))
			_exit(127);
		execv(bin, (char *const *)argv);
		_exit(127);
	}
	port = 0;
	while (pid > 0 && !port && rx_now_ms() - t0 < 60000) {
		int status;
		char *o = slurp("srv.out", NULL), *c = o ? strstr(o, "127.0.0.1:") : NULL;
		if (c)
			port = atoi(c + 10);
		free(o);
		if (!port && waitpid(pid, &status, WNOHANG) == pid)
			return -1; /* it exited: srv.err says why */
		if (!port)
			usleep(20000);
	}
	return port ? pid : -1;
}

/* Waits for pid to exit; its status, or -1 after timeout_s. */
static int wait_exit(pid_t pid, int timeout_s)
{
	for (int i = 0; i < timeout_s * 50; i++) {
		int status;
		if (waitpid(pid, &status, WNOHANG) == pid)
			return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
		usleep(20000);
	}
	return -1;
}

#endif
