/* Helpers for tests that run the retex command as a user would: run it with
 * stdout and stderr captured in files of a temporary folder, read them back,
 * count lines. The test sets bin (from RETEX_BIN) and creates tmp. */
#ifndef RX_TESTS_RXTEST_CLI_H
#define RX_TESTS_RXTEST_CLI_H

#include <stdio.h>
#include <stdlib.h>
#include <sys/wait.h>

#include "core/fs.h"

static char tmp[] = "/tmp/rxcli.XXXXXX";
static const char *bin;

/* Runs "retex ARGS" with stdout and stderr to tmp/out and tmp/err; returns
 * the exit code. In a sanitizer build, the list of suppressions LSan used
 * (third-party drivers, tests/lsan.supp) would add lines to stderr. */
static int run(const char *args)
{
	char cmd[8192];
	int rc;

	snprintf(cmd, sizeof(cmd),
	         "LSAN_OPTIONS=\"$LSAN_OPTIONS:print_suppressions=0\" '%s' %s >'%s/out' "
	         "2>'%s/err'",
	         bin, args, tmp, tmp);
	rc = system(cmd);
	return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* tmp/name's bytes, NUL-terminated (caller frees); NULL if unreadable. */
static char *slurp(const char *name, size_t *len)
{
	char path[4096];
	void *buf = NULL;
	size_t n = 0;

	snprintf(path, sizeof(path), "%s/%s", tmp, name);
	if (rx_fs_read(NULL, path, 64u << 20, &buf, &n) != RX_OK)
		return NULL;
	if (len)
		*len = n;
	return buf;
}

static int lines(const char *s)
{
	int n = 0;
	for (; s && *s; s++)
		n += *s == '\n';
	return n;
}

#endif
