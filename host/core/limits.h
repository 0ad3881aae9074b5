/*
 * Every limit retex enforces on its inputs, in one place (docs/hardening.md
 * "Limits" lists them). Readers refuse an input beyond one of these before
 * allocating for it, with RX_ERR_LIMIT and a message naming the limit. Size
 * arithmetic on values read from files goes through rx_mul_size /
 * rx_add_size / rx_alloc_array (core/rx.h), which refuse overflow.
 */
#ifndef RX_CORE_LIMITS_H
#define RX_CORE_LIMITS_H

/* Images: the largest side accepted anywhere (reading, allocating), and the
 * most pixels in one image (a 16384² image of 4 float channels would be
 * 4 GiB; 2^26 pixels is 8192², far past any camera frame or photo retex
 * handles, and bounds what a small compressed PNG can make the decoder
 * allocate). */
#define RX_IMAGE_MAX_SIDE       16384
#define RX_IMAGE_MAX_PIXELS     (1u << 26)
#define RX_IMAGE_FILE_MAX_BYTES (256u << 20) /* one PNG, JPEG or PFM file */

/* Bundles: a scene.json / garment.json / truth.json file, and the landmarks
 * one may list. Joints are the 12 known names, each at most once (bundle.h). */
#define RX_JSON_MAX_BYTES (1u << 20)
#define RX_LANDMARKS_MAX  1024

/* Meshes (PLY and OBJ): counts a header declares or a file adds up to, the
 * file, and the corners of one polygon (split into a fan of triangles). */
#define RX_MESH_MAX_VERTICES   (16u << 20)
#define RX_MESH_MAX_TRIANGLES  (32u << 20)
#define RX_MESH_FILE_MAX_BYTES (1u << 30)
#define RX_MESH_MAX_POLYGON    1024

/* Recordings (.oni): frames in one stream. At 30 fps this is over 9 hours;
 * `retex run --oni` makes one output folder per frame. retex synth --oni
 * writes at most RX_SYNTH_MAX_FRAMES. */
#define RX_ONI_MAX_FRAMES   (1u << 20)
#define RX_SYNTH_MAX_FRAMES 1000

/* retex run: garments in one call (each gets its own output folder). */
#define RX_RUN_MAX_GARMENTS 256

#endif
