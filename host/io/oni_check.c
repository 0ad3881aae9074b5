/* The structural check of a recording before OpenNI2 plays it. OpenNI2's
 * file driver trusts the sizes and positions in a file (a bad one makes it
 * read past its buffers or wait for frames that never come), so retex walks
 * the records first and refuses a file it cannot vouch for, naming where. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core/limits.h"
#include "io/oni_format.h"

/* More nodes than this is not a camera recording (and OpenNI2 allocates a
 * table per node id). */
#define MAX_NODES 64

struct node {
	int added;
	uint32_t frames;
	uint64_t table_pos;
};

struct walk {
	const char *path;
	FILE *f;
	uint64_t size;
	int old32;       /* versions before 1.0.1.0: 32-bit positions */
	size_t hdr_size; /* record header */
	uint64_t max_ts;
	uint32_t max_node;
	struct node node[MAX_NODES + 1];
	uint8_t *fields; /* fields_cap bytes, grown to the largest record's fields */
	size_t fields_cap;
};

struct rec {
	uint64_t pos;
	uint32_t type, node, fields, payload;
};

static enum rx_status read_at(struct rx_ctx *ctx, struct walk *w, uint64_t pos, void *buf, size_t n,
                              const char *what)
{
	if (pos > w->size || n > w->size - pos)
		return rx_error(ctx, RX_ERR_FORMAT,
		                "%s: truncated: %s at byte %llu needs %zu bytes, the file has %llu",
		                w->path, what, (unsigned long long)pos, n,
		                (unsigned long long)w->size);
	if (fseek(w->f, (long)pos, SEEK_SET) != 0 || fread(buf, 1, n, w->f) != n)
		return rx_error(ctx, RX_ERR_IO, "%s: read failed at byte %llu", w->path,
		                (unsigned long long)pos);
	return RX_OK;
}

/* w->fields holds at least n bytes (n <= RX_ONI_RECORD_MAX): grown on demand,
 * so a small recording does not cost the player's whole record buffer. */
static enum rx_status fields_room(struct rx_ctx *ctx, struct walk *w, size_t n)
{
	uint8_t *p;

	if (n <= w->fields_cap)
		return RX_OK;
	p = rx_realloc_array(w->fields, n, 1);
	if (!p)
		return rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory", w->path);
	w->fields = p;
	w->fields_cap = n;
	return RX_OK;
}

/* Reads the record header at pos and its fields into w->fields. */
static enum rx_status read_rec(struct rx_ctx *ctx, struct walk *w, uint64_t pos, struct rec *r)
{
	uint8_t *h;
	enum rx_status st = fields_room(ctx, w, w->hdr_size);

	if (st != RX_OK)
		return st;
	h = w->fields;
	if ((st = read_at(ctx, w, pos, h, w->hdr_size, "a record header")) != RX_OK)
		return st;
	r->pos = pos;
	r->type = rx_oni_get32(h + 4);
	r->node = rx_oni_get32(h + 8);
	r->fields = rx_oni_get32(h + 12);
	r->payload = rx_oni_get32(h + 16);
	if (rx_oni_get32(h) != RX_ONI_RECORD_MAGIC)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: corrupted: no record at byte %llu",
		                w->path, (unsigned long long)pos);
	if (r->fields < w->hdr_size || (uint64_t)r->fields + r->payload > RX_ONI_RECORD_MAX)
		return rx_error(ctx, RX_ERR_FORMAT,
		                "%s: corrupted: record at byte %llu has %u + %u bytes (the player "
		                "takes %zu..%u)",
		                w->path, (unsigned long long)pos, r->fields, r->payload,
		                w->hdr_size, RX_ONI_RECORD_MAX);
	if (r->type != RX_ONI_REC_END && (r->node == 0 || r->node > w->max_node))
		return rx_error(ctx, RX_ERR_FORMAT,
		                "%s: corrupted: record at byte %llu names node %u, the header "
		                "says at most %u",
		                w->path, (unsigned long long)pos, r->node, w->max_node);
	if ((st = fields_room(ctx, w, r->fields)) != RX_OK)
		return st;
	h = w->fields;
	st = read_at(ctx, w, pos + w->hdr_size, h + w->hdr_size, r->fields - w->hdr_size,
	             "record fields");
	if (st == RX_OK && pos + r->fields + r->payload > w->size)
		st = rx_error(ctx, RX_ERR_FORMAT,
		              "%s: truncated: record at byte %llu needs %u payload bytes, the file "
		              "ends %llu bytes after its fields",
		              w->path, (unsigned long long)pos, r->payload,
		              (unsigned long long)(w->size - pos - r->fields));
	return st;
}

/* The property names OpenNI2's recorder writes (and the older ones its player
 * still reads). The player hashes a name with signed characters, so a name
 * with a byte over 127 makes it index outside its table: anything else is
 * refused, which also catches most damage to a name. */
static const char *const known_props[] = {"oniRequiredFrameSize",
                                          "xnIsGenerating",
                                          "xnDeviceMaxDepth",
                                          "xnSupportedMapOutputModesCount",
                                          "xnSupportedMapOutputModes",
                                          "xnMapOutputMode",
                                          "xnSupportedPixelFormats",
                                          "xnPixelFormat",
                                          "oniPixelFormat",
                                          "xnFOV",
                                          "Cropping",
                                          "xnCropping",
                                          "Mirror",
                                          "xnMirror",
                                          "InputFormat",
                                          "CroppingMode",
                                          "WhiteBalancedEnabled",
                                          "Gain",
                                          "HoleFilter",
                                          "RegistrationType",
                                          "AGCBin",
                                          "ConstShift",
                                          "PixelSizeFactor",
                                          "MaxShift",
                                          "ParamCoeff",
                                          "ShiftScale",
                                          "S2D",
                                          "D2S",
                                          "ZPD",
                                          "ZPPS",
                                          "LDDIS",
                                          "DCRCDIS",
                                          "CloseRange",
                                          "PixelRegistration",
                                          "xnRealWorldTranslationData",
                                          "RequiredDataSize",
                                          "xnBytesPerPixel",
                                          "xnStateReady",
                                          "xnFrameSyncedWith"};

static int known_prop(const char *name)
{
	for (size_t i = 0; i < sizeof(known_props) / sizeof(known_props[0]); i++)
		if (!strcmp(name, known_props[i]))
			return 1;
	return 0;
}

/* Node types and the codecs the player has for them (it fails to open a
 * recording with any other pair): device 1; depth 2 uncompressed, "16zP" or
 * "16zT"; IR 5 uncompressed or "16zP"; colour 3 uncompressed, "JPEG" or
 * "Im8z". */
static int node_ok(uint32_t type, uint32_t codec)
{
	const uint32_t z16 = 0x507A3631u, z16t = 0x547A3631u, jpeg = 0x4745504Au, z8 = 0x7A386D49u;

	switch (type) {
	case 1: return 1;
	case RX_ONI_NODE_DEPTH: return codec == RX_ONI_CODEC_NONE || codec == z16 || codec == z16t;
	case RX_ONI_NODE_IR: /* "16zT" needs a maximum depth, which IR has not */
		return codec == RX_ONI_CODEC_NONE || codec == z16;
	case RX_ONI_NODE_IMAGE: return codec == RX_ONI_CODEC_NONE || codec == jpeg || codec == z8;
	default: return 0;
	}
}

/* A string field at *off inside the record's fields. */
static enum rx_status get_str(struct rx_ctx *ctx, struct walk *w, const struct rec *r, size_t *off)
{
	uint32_t n;

	if (*off + 4 > r->fields)
		goto bad;
	n = rx_oni_get32(w->fields + *off);
	if (n == 0 || n > r->fields - *off - 4 || w->fields[*off + 4 + n - 1] != '\0')
		goto bad;
	*off += 4 + n;
	return RX_OK;
bad:
	return rx_error(ctx, RX_ERR_FORMAT, "%s: corrupted: bad name in record at byte %llu",
	                w->path, (unsigned long long)r->pos);
}

static enum rx_status need(struct rx_ctx *ctx, struct walk *w, const struct rec *r, size_t n)
{
	if (r->fields < n)
		return rx_error(
		        ctx, RX_ERR_FORMAT,
		        "%s: corrupted: record at byte %llu (type %u) is %u bytes, needs %zu",
		        w->path, (unsigned long long)r->pos, r->type, r->fields, n);
	return RX_OK;
}

static enum rx_status check_rec(struct rx_ctx *ctx, struct walk *w, const struct rec *r)
{
	struct node *nd = &w->node[r->type == RX_ONI_REC_END ? 0 : r->node];
	size_t off = w->hdr_size;
	enum rx_status st;

	switch (r->type) {
	case RX_ONI_REC_NODE_ADDED:
		if ((st = get_str(ctx, w, r, &off)) != RX_OK ||
		    (st = need(ctx, w, r, off + 4 + 4 + 4 + 8 + 8 + 8)) != RX_OK)
			return st;
		if (!node_ok(rx_oni_get32(w->fields + off), rx_oni_get32(w->fields + off + 4)))
			return rx_error(
			        ctx, RX_ERR_FORMAT,
			        "%s: corrupted or unsupported: node type %u with codec 0x%08x "
			        "at byte %llu",
			        w->path, rx_oni_get32(w->fields + off),
			        rx_oni_get32(w->fields + off + 4), (unsigned long long)r->pos);
		nd->added = 1;
		nd->frames = rx_oni_get32(w->fields + off + 8);
		nd->table_pos = rx_oni_get64(w->fields + off + 28);
		/* Every frame is a record of its own: more than fit in the file is
		 * damage; a file that could hold them is refused by the limit. */
		if (nd->frames > w->size / w->hdr_size)
			return rx_error(
			        ctx, RX_ERR_FORMAT,
			        "%s: corrupted: node %u at byte %llu claims %u frames, more "
			        "than the file can hold",
			        w->path, r->node, (unsigned long long)r->pos, nd->frames);
		if (nd->frames > RX_ONI_MAX_FRAMES)
			return rx_error(ctx, RX_ERR_LIMIT,
			                "%s: node %u at byte %llu has %u frames, at most %u "
			                "(RX_ONI_MAX_FRAMES)",
			                w->path, r->node, (unsigned long long)r->pos, nd->frames,
			                RX_ONI_MAX_FRAMES);
		return RX_OK;
	case RX_ONI_REC_INT_PROPERTY:
	case RX_ONI_REC_REAL_PROPERTY:
	case RX_ONI_REC_STRING_PROPERTY:
	case RX_ONI_REC_GENERAL_PROPERTY:
		if ((st = get_str(ctx, w, r, &off)) != RX_OK ||
		    (st = need(ctx, w, r, off + 4)) != RX_OK)
			return st;
		if (!known_prop((const char *)w->fields + w->hdr_size + 4))
			return rx_error(ctx, RX_ERR_FORMAT,
			                "%s: corrupted: unknown property in record at byte %llu",
			                w->path, (unsigned long long)r->pos);
		/* The player refuses to open a colour or IR stream in an OpenNI 1 pixel
		 * format it does not know (1..5). */
		if (!strcmp((const char *)w->fields + w->hdr_size + 4, "xnPixelFormat") &&
		    r->type == RX_ONI_REC_INT_PROPERTY && rx_oni_get32(w->fields + off) == 8 &&
		    r->fields >= off + 12 &&
		    (rx_oni_get64(w->fields + off + 4) < 1 ||
		     rx_oni_get64(w->fields + off + 4) > 5))
			return rx_error(ctx, RX_ERR_FORMAT,
			                "%s: corrupted: pixel format %llu in record at byte %llu",
			                w->path,
			                (unsigned long long)rx_oni_get64(w->fields + off + 4),
			                (unsigned long long)r->pos);
		if (rx_oni_get32(w->fields + off) > r->fields - off - 4)
			return rx_error(ctx, RX_ERR_FORMAT,
			                "%s: corrupted: property at byte %llu overruns its record",
			                w->path, (unsigned long long)r->pos);
		break;
	case RX_ONI_REC_NEW_DATA:
		if ((st = need(ctx, w, r, off + 12)) != RX_OK)
			return st;
		if (rx_oni_get32(w->fields + off + 8) > nd->frames ||
		    rx_oni_get64(w->fields + off) > w->max_ts)
			return rx_error(
			        ctx, RX_ERR_FORMAT,
			        "%s: corrupted: frame at byte %llu is numbered %u (of %u) at "
			        "time %llu (the end is %llu)",
			        w->path, (unsigned long long)r->pos,
			        rx_oni_get32(w->fields + off + 8), nd->frames,
			        (unsigned long long)rx_oni_get64(w->fields + off),
			        (unsigned long long)w->max_ts);
		break;
	case 0x02: /* node added, 1.0.0.4 and 1.0.0.5 (old recordings): no seek table */
	case 0x0C:
		nd->added = 1;
		nd->frames = UINT32_MAX;
		nd->table_pos = 0;
		return RX_OK;
	case RX_ONI_REC_NODE_DATA_BEGIN:
	case RX_ONI_REC_NODE_STATE_READY:
	case RX_ONI_REC_NODE_REMOVED:
	case RX_ONI_REC_SEEK_TABLE:
	case RX_ONI_REC_END: break;
	default:
		return rx_error(ctx, RX_ERR_FORMAT, "%s: corrupted: record type %u at byte %llu",
		                w->path, r->type, (unsigned long long)r->pos);
	}
	if (r->type != RX_ONI_REC_END && !nd->added)
		return rx_error(ctx, RX_ERR_FORMAT,
		                "%s: corrupted: record at byte %llu for node %u before the node",
		                w->path, (unsigned long long)r->pos, r->node);
	return RX_OK;
}

/* A node's seek table: (frames + 1) entries, each frame's on a frame record
 * of that node. */
static enum rx_status check_table(struct rx_ctx *ctx, struct walk *w, uint32_t id)
{
	const struct node *nd = &w->node[id];
	size_t esz = w->old32 ? 16 : RX_ONI_SEEK_ENTRY_SIZE;
	enum rx_status st;
	struct rec r;
	uint8_t *tab = NULL;

	if (!nd->added || nd->table_pos == 0 || nd->frames == 0)
		return RX_OK;
	if ((st = read_rec(ctx, w, nd->table_pos, &r)) != RX_OK)
		goto out;
	if (r.type != RX_ONI_REC_SEEK_TABLE || r.node != id ||
	    (uint64_t)r.payload != ((uint64_t)nd->frames + 1) * esz) {
		st = rx_error(ctx, RX_ERR_FORMAT,
		              "%s: corrupted: node %u's seek table (byte %llu) is not one for %u "
		              "frames",
		              w->path, id, (unsigned long long)nd->table_pos, nd->frames);
		goto out;
	}
	tab = rx_alloc_array(1, r.payload);
	if (!tab) {
		st = rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory", w->path);
		goto out;
	}
	if ((st = read_at(ctx, w, r.pos + r.fields, tab, r.payload, "a seek table")) != RX_OK)
		goto out;
	for (uint32_t i = 1; i <= nd->frames; i++) {
		const uint8_t *e = tab + i * esz;
		uint64_t pos = w->old32 ? rx_oni_get32(e + 12) : rx_oni_get64(e + 12);
		if ((st = read_rec(ctx, w, pos, &r)) == RX_ERR_IO)
			goto out;
		if (st != RX_OK || r.type != RX_ONI_REC_NEW_DATA || r.node != id ||
		    r.fields < w->hdr_size + 12 || rx_oni_get32(w->fields + w->hdr_size + 8) != i) {
			st = rx_error(ctx, RX_ERR_FORMAT,
			              "%s: corrupted: seek table of node %u: frame %u is not at "
			              "byte %llu",
			              w->path, id, i, (unsigned long long)pos);
			goto out;
		}
	}
out:
	free(tab);
	return st;
}

enum rx_status rx_oni_check_file(struct rx_ctx *ctx, const char *path)
{
	enum rx_status st;
	struct stat sb;
	FILE *f = fopen(path, "rb");

	if (!f)
		return rx_error(ctx, RX_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
	if (fstat(fileno(f), &sb) != 0 || !S_ISREG(sb.st_mode))
		st = rx_error(ctx, RX_ERR_IO, "%s: not a regular file", path);
	else
		st = rx_oni_check_stream(ctx, path, f, (uint64_t)sb.st_size);
	fclose(f);
	return st;
}

enum rx_status rx_oni_check_stream(struct rx_ctx *ctx, const char *path, FILE *f, uint64_t size)
{
	enum rx_status st = RX_OK;
	struct walk *w = NULL;
	uint8_t h[RX_ONI_FILE_HEADER_SIZE];
	uint64_t pos;
	struct rec r;
	int begun = 0;

	w = rx_alloc_array(1, sizeof(*w));
	if (!w) {
		st = rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory", path);
		goto out;
	}
	w->path = path;
	w->f = f;
	w->size = size;
	if ((st = read_at(ctx, w, 0, h, sizeof(h), "the file header")) != RX_OK)
		goto out;
	if (memcmp(h, "NI10", 4) != 0) {
		st = rx_error(ctx, RX_ERR_FORMAT, "%s: not an OpenNI recording (no NI10 header)",
		              path);
		goto out;
	}
	/* 1.0.0.4 .. 1.0.1.0 are what OpenNI2 plays; before 1.0.1.0 positions are
	 * 32-bit and record headers 24 bytes. */
	if (h[4] != 1 || h[5] != 0 || (h[6] | h[7] << 8) > 1 ||
	    ((h[6] | h[7] << 8) == 0 && rx_oni_get32(h + 8) < 4) ||
	    ((h[6] | h[7] << 8) == 1 && rx_oni_get32(h + 8) != 0)) {
		st = rx_error(ctx, RX_ERR_UNSUPPORTED,
		              "%s: recording version %u.%u.%u.%u unsupported", path, h[4], h[5],
		              (unsigned)(h[6] | h[7] << 8), rx_oni_get32(h + 8));
		goto out;
	}
	w->old32 = (h[6] | h[7] << 8) == 0;
	w->hdr_size = w->old32 ? 24 : RX_ONI_RECORD_HEADER_SIZE;
	w->max_ts = rx_oni_get64(h + 12);
	w->max_node = rx_oni_get32(h + 20);
	if (w->max_node == 0 || w->max_node > MAX_NODES) {
		st = rx_error(ctx, RX_ERR_FORMAT, "%s: corrupted: %u nodes (1..%d)", path,
		              w->max_node, MAX_NODES);
		goto out;
	}
	for (pos = RX_ONI_FILE_HEADER_SIZE;;) {
		if (pos >= w->size) {
			st = rx_error(ctx, RX_ERR_FORMAT,
			              "%s: truncated: no end record after byte %llu", path,
			              (unsigned long long)pos);
			goto out;
		}
		if ((st = read_rec(ctx, w, pos, &r)) != RX_OK ||
		    (st = check_rec(ctx, w, &r)) != RX_OK)
			goto out;
		begun |= r.type == RX_ONI_REC_NODE_DATA_BEGIN;
		if (r.type == RX_ONI_REC_END)
			break;
		pos += (uint64_t)r.fields + r.payload;
	}
	if (!begun) {
		st = rx_error(ctx, RX_ERR_FORMAT, "%s: the recording has no data", path);
		goto out;
	}
	for (uint32_t id = 1; id <= w->max_node; id++)
		if ((st = check_table(ctx, w, id)) != RX_OK)
			goto out;
out:
	if (w)
		free(w->fields);
	free(w);
	return st;
}
