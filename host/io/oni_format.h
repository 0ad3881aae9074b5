/*
 * The .oni recording layout that OpenNI2's file driver (libOniFile) plays,
 * as far as retex writes and checks it; shared by the writer (oni_write.c)
 * and the structural check the reader runs before OpenNI2 sees a file
 * (oni_check.c). Everything is little-endian and packed.
 *
 *  file header (24 bytes): "NI10", version 1.0.1.0 (u8 major, u8 minor,
 *    u16 maintenance, u32 build), u64 largest timestamp, u32 largest node id;
 *  records, each a 28-byte header: u32 magic "NIR\0", u32 type, u32 node id,
 *    u32 fields size (header included), u32 payload size, u64 undo position
 *    (the previous record of that kind for the node, 0 for none); then the
 *    fields, then the payload;
 *  strings in fields: u32 length with the NUL, the bytes, the NUL.
 */
#ifndef RX_IO_ONI_FORMAT_H
#define RX_IO_ONI_FORMAT_H

#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "core/rx.h"

#define RX_ONI_FILE_HEADER_SIZE   24
#define RX_ONI_RECORD_HEADER_SIZE 28
#define RX_ONI_RECORD_MAGIC       0x0052494Eu /* "NIR\0" */
/* One seek table entry: u64 timestamp, u32 configuration id, u64 position. */
#define RX_ONI_SEEK_ENTRY_SIZE 20

/* OpenNI2's player reads each record into a buffer sized for a 1600 × 1200
 * RGB frame plus the largest data record header (28 + 8 + 4) and refuses
 * anything larger, so no record (frame or seek table) may exceed this. */
#define RX_ONI_PLAYER_DATA_MAX (1600u * 1200u * 3u)
#define RX_ONI_RECORD_MAX      (RX_ONI_PLAYER_DATA_MAX + 40u)

enum rx_oni_record_type {
	RX_ONI_REC_INT_PROPERTY = 0x03,
	RX_ONI_REC_REAL_PROPERTY = 0x04,
	RX_ONI_REC_STRING_PROPERTY = 0x05,
	RX_ONI_REC_GENERAL_PROPERTY = 0x06,
	RX_ONI_REC_NODE_REMOVED = 0x07,
	RX_ONI_REC_NODE_DATA_BEGIN = 0x08,
	RX_ONI_REC_NODE_STATE_READY = 0x09,
	RX_ONI_REC_NEW_DATA = 0x0A,
	RX_ONI_REC_END = 0x0B,
	RX_ONI_REC_NODE_ADDED = 0x0D,
	RX_ONI_REC_SEEK_TABLE = 0x0E,
};

/* Node types (OpenNI 1 production node types, kept by the format). */
#define RX_ONI_NODE_DEPTH 2
#define RX_ONI_NODE_IMAGE 3
#define RX_ONI_NODE_IR    5

/* Codec id: four characters, first in the low byte. */
#define RX_ONI_CODEC_NONE 0x454E4F4Eu /* "NONE": uncompressed */

static inline void rx_oni_put16(uint8_t *p, uint16_t v)
{
	p[0] = (uint8_t)v;
	p[1] = (uint8_t)(v >> 8);
}
static inline void rx_oni_put32(uint8_t *p, uint32_t v)
{
	for (int i = 0; i < 4; i++)
		p[i] = (uint8_t)(v >> (8 * i));
}
static inline void rx_oni_put64(uint8_t *p, uint64_t v)
{
	for (int i = 0; i < 8; i++)
		p[i] = (uint8_t)(v >> (8 * i));
}
static inline uint32_t rx_oni_get32(const uint8_t *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline uint64_t rx_oni_get64(const uint8_t *p)
{
	return (uint64_t)rx_oni_get32(p) | (uint64_t)rx_oni_get32(p + 4) << 32;
}

/* Walks a recording's records and seek tables before OpenNI2 opens it:
 * every size within the file and the player's limits, every seek table entry
 * on a frame record of its stream. RX_ERR_FORMAT (or RX_ERR_IO) with a
 * message naming path and the offending record otherwise. (oni_check.c) */
struct rx_ctx;
enum rx_status rx_oni_check_file(struct rx_ctx *ctx, const char *path);
/* The same on an open stream of size bytes (a file, or fmemopen for the
 * fuzzer); path names it in messages. The stream stays the caller's. */
enum rx_status rx_oni_check_stream(struct rx_ctx *ctx, const char *path, FILE *f, uint64_t size);

#endif
