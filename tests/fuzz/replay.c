/* Replays a fuzz target's corpus without libFuzzer: every file in the folders
 * (or the files) named on the command line goes once through
 * LLVMFuzzerTestOneInput. A crash, a sanitizer report or an abort from the
 * target fails the test; an empty corpus fails too (it would test nothing). */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fuzz.h"

static int replay_file(const char *path)
{
	FILE *f = fopen(path, "rb");
	uint8_t *buf = NULL;
	long n;

	if (!f || fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0 ||
	    !(buf = malloc((size_t)n + 1)) || fread(buf, 1, (size_t)n, f) != (size_t)n) {
		fprintf(stderr, "replay: %s: cannot read\n", path);
		if (f)
			fclose(f);
		free(buf);
		return -1;
	}
	fclose(f);
	LLVMFuzzerTestOneInput(buf, (size_t)n);
	free(buf);
	return 0;
}

int main(int argc, char **argv)
{
	long count = 0;

	for (int a = 1; a < argc; a++) {
		struct stat sb;
		DIR *d;
		struct dirent *e;
		if (stat(argv[a], &sb) != 0) {
			fprintf(stderr, "replay: %s: not found\n", argv[a]);
			return 1;
		}
		if (!S_ISDIR(sb.st_mode)) {
			if (replay_file(argv[a]) != 0)
				return 1;
			count++;
			continue;
		}
		if (!(d = opendir(argv[a])))
			return 1;
		while ((e = readdir(d)) != NULL) {
			char path[4096];
			if (e->d_name[0] == '.')
				continue;
			snprintf(path, sizeof(path), "%s/%s", argv[a], e->d_name);
			if (stat(path, &sb) != 0 || !S_ISREG(sb.st_mode))
				continue;
			if (replay_file(path) != 0) {
				closedir(d);
				return 1;
			}
			count++;
		}
		closedir(d);
	}
	printf("replay: %ld inputs, no finding\n", count);
	return count > 0 ? 0 : 1;
}
