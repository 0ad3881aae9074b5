/* Files embedded into the library at build time (cmake/embed.cmake). */
#ifndef RX_CORE_EMBED_H
#define RX_CORE_EMBED_H

struct rx_embedded {
	const char *name;          /* "fim" for kernels/fim.cl, "shade.comp" for shaders */
	const unsigned char *data; /* OpenCL C text (NUL-terminated) or SPIR-V words */
	unsigned long size;        /* bytes, without the NUL of text files */
};

/* NULL-terminated tables, in file-name order. Owned by the library. */
extern const struct rx_embedded *const rx_kernels[];
extern const struct rx_embedded *const rx_shaders[];

/* Looks a file up by name; NULL when there is none. */
const struct rx_embedded *rx_embedded_find(const struct rx_embedded *const *table,
                                           const char *name);

#endif
