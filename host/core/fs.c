#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/fs.h"

enum rx_status rx_fs_join(struct rx_ctx *ctx, char *out, size_t outsz, const char *dir,
                          const char *name)
{
	int n = snprintf(out, outsz, "%s/%s", dir, name);

	if (n < 0 || (size_t)n >= outsz)
		return rx_error(ctx, RX_ERR_LIMIT, "path too long: %s/%s", dir, name);
	return RX_OK;
}

enum rx_status rx_fs_read(struct rx_ctx *ctx, const char *path, size_t max_bytes, void **buf,
                          size_t *len)
{
	enum rx_status st = RX_OK;
	FILE *f = NULL;
	char *data = NULL;
	struct stat sb;
	size_t n;

	*buf = NULL;
	*len = 0;
	f = fopen(path, "rb");
	if (!f)
		return rx_error(ctx, RX_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
	if (fstat(fileno(f), &sb) != 0 || !S_ISREG(sb.st_mode)) {
		st = rx_error(ctx, RX_ERR_IO, "%s: not a regular file", path);
		goto out;
	}
	if ((unsigned long long)sb.st_size > (unsigned long long)max_bytes) {
		st = rx_error(ctx, RX_ERR_LIMIT, "%s: %lld bytes, over the limit of %zu", path,
		              (long long)sb.st_size, max_bytes);
		goto out;
	}
	n = (size_t)sb.st_size;
	data = rx_alloc_array(1, n + 1);
	if (!data) {
		st = rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory for %zu bytes", path, n);
		goto out;
	}
	if (n && fread(data, 1, n, f) != n) {
		st = rx_error(ctx, RX_ERR_IO, "%s: short read", path);
		goto out;
	}
	data[n] = '\0';
	*buf = data;
	*len = n;
	data = NULL;
out:
	free(data);
	if (f)
		fclose(f);
	return st;
}

enum rx_status rx_fs_write(struct rx_ctx *ctx, const char *path, const void *buf, size_t len)
{
	enum rx_status st = RX_OK;
	char tmp[4096 + 16];
	int fd = -1;
	size_t done = 0;
	int n = snprintf(tmp, sizeof(tmp), "%s.tmp.XXXXXX", path);

	if (n < 0 || (size_t)n >= sizeof(tmp))
		return rx_error(ctx, RX_ERR_LIMIT, "path too long: %s", path);
	fd = mkstemp(tmp);
	if (fd < 0)
		return rx_error(ctx, RX_ERR_IO, "%s: cannot create: %s", path, strerror(errno));
	while (done < len) {
		/* An injected fault is a full disk (core/fault.h). */
		ssize_t w = RX_FAULT("write") ? (errno = ENOSPC, -1)
		                              : write(fd, (const char *)buf + done, len - done);
		if (w < 0) {
			if (errno == EINTR)
				continue;
			st = rx_error(ctx, RX_ERR_IO, "%s: write failed: %s", path,
			              strerror(errno));
			goto fail;
		}
		done += (size_t)w;
	}
	/* Default permissions as for fopen(): mkstemp makes files 0600. */
	{
		mode_t um = umask(0);
		umask(um);
		fchmod(fd, 0666 & ~um);
	}
	if (close(fd) != 0) {
		fd = -1;
		st = rx_error(ctx, RX_ERR_IO, "%s: close failed: %s", path, strerror(errno));
		goto fail;
	}
	fd = -1;
	if (RX_FAULT("rename") ? (errno = EIO, 1) : rename(tmp, path) != 0) {
		st = rx_error(ctx, RX_ERR_IO, "%s: rename failed: %s", path, strerror(errno));
		goto fail;
	}
	return RX_OK;
fail:
	if (fd >= 0)
		close(fd);
	unlink(tmp);
	return st;
}

enum rx_status rx_fs_mkdir_p(struct rx_ctx *ctx, const char *path)
{
	char buf[4096];
	size_t n = strlen(path);

	if (n == 0 || n >= sizeof(buf))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "bad folder path '%s'", path);
	memcpy(buf, path, n + 1);
	for (char *p = buf + 1; *p; p++) {
		if (*p != '/')
			continue;
		*p = '\0';
		if (mkdir(buf, 0777) != 0 && errno != EEXIST)
			return rx_error(ctx, RX_ERR_IO, "%s: cannot create folder: %s", buf,
			                strerror(errno));
		*p = '/';
	}
	if (RX_FAULT("mkdir") ? (errno = ENOSPC, 1) : mkdir(buf, 0777) != 0 && errno != EEXIST)
		return rx_error(ctx, RX_ERR_IO, "%s: cannot create folder: %s", buf,
		                strerror(errno));
	return RX_OK;
}

enum rx_status rx_fs_remove_tree(struct rx_ctx *ctx, const char *path)
{
	struct stat sb;
	DIR *d;
	struct dirent *e;
	enum rx_status st = RX_OK;

	if (lstat(path, &sb) != 0)
		return errno == ENOENT ? RX_OK
		                       : rx_error(ctx, RX_ERR_IO, "%s: %s", path, strerror(errno));
	if (!S_ISDIR(sb.st_mode)) {
		if (unlink(path) != 0)
			return rx_error(ctx, RX_ERR_IO, "%s: cannot remove: %s", path,
			                strerror(errno));
		return RX_OK;
	}
	d = opendir(path);
	if (!d)
		return rx_error(ctx, RX_ERR_IO, "%s: cannot open folder: %s", path,
		                strerror(errno));
	while (st == RX_OK && (e = readdir(d)) != NULL) {
		char child[4096];
		if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
			continue;
		st = rx_fs_join(ctx, child, sizeof(child), path, e->d_name);
		if (st == RX_OK)
			st = rx_fs_remove_tree(ctx, child);
	}
	closedir(d);
	if (st == RX_OK && rmdir(path) != 0)
		st = rx_error(ctx, RX_ERR_IO, "%s: cannot remove folder: %s", path,
		              strerror(errno));
	return st;
}

enum rx_status rx_fs_stage_begin(struct rx_ctx *ctx, const char *final_dir, struct rx_fs_stage *st)
{
	char parent[4096];
	const char *slash;
	size_t n = strlen(final_dir);
	enum rx_status s;

	memset(st, 0, sizeof(*st));
	while (n > 1 && final_dir[n - 1] == '/')
		n--;
	if (n == 0 || n >= sizeof(st->final) - 32)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "bad output folder '%s'", final_dir);
	memcpy(st->final, final_dir, n);
	st->final[n] = '\0';
	slash = strrchr(st->final, '/');
	if (slash && slash != st->final) {
		memcpy(parent, st->final, (size_t)(slash - st->final));
		parent[slash - st->final] = '\0';
		s = rx_fs_mkdir_p(ctx, parent);
		if (s != RX_OK)
			return s;
	}
	if (snprintf(st->tmp, sizeof(st->tmp), "%s.tmp.XXXXXX", st->final) >= (int)sizeof(st->tmp))
		return rx_error(ctx, RX_ERR_LIMIT, "output folder path too long: %s", st->final);
	if (RX_FAULT("mkdtemp") ? (errno = ENOSPC, 1) : !mkdtemp(st->tmp)) {
		s = rx_error(ctx, RX_ERR_IO, "%s: cannot create a staging folder: %s", st->final,
		             strerror(errno));
		st->tmp[0] = '\0';
		return s;
	}
	chmod(st->tmp, 0755);
	return RX_OK;
}

enum rx_status rx_fs_stage_commit(struct rx_ctx *ctx, struct rx_fs_stage *st)
{
	char old[4096 + 16];
	struct stat sb;
	enum rx_status s = RX_OK;

	old[0] = '\0';
	if (lstat(st->final, &sb) == 0) {
		if (!S_ISDIR(sb.st_mode)) {
			s = rx_error(ctx, RX_ERR_IO, "%s: exists and is not a folder", st->final);
			goto fail;
		}
		/* Move the old folder aside first so a crash leaves one of the two. */
		if (snprintf(old, sizeof(old), "%s.old.XXXXXX", st->final) >= (int)sizeof(old) ||
		    !mkdtemp(old) || rmdir(old) != 0 || rename(st->final, old) != 0) {
			s = rx_error(ctx, RX_ERR_IO, "%s: cannot replace: %s", st->final,
			             strerror(errno));
			goto fail;
		}
	}
	if (RX_FAULT("rename") ? (errno = EIO, 1) : rename(st->tmp, st->final) != 0) {
		s = rx_error(ctx, RX_ERR_IO, "%s: cannot rename staging folder: %s", st->final,
		             strerror(errno));
		if (old[0])
			rename(old, st->final);
		goto fail;
	}
	st->tmp[0] = '\0';
	if (old[0])
		return rx_fs_remove_tree(ctx, old);
	return RX_OK;
fail:
	rx_fs_stage_abort(st);
	return s;
}

void rx_fs_stage_abort(struct rx_fs_stage *st)
{
	if (st->tmp[0])
		rx_fs_remove_tree(NULL, st->tmp);
	st->tmp[0] = '\0';
}
