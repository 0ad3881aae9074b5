/*
 * RGB-D capture through OpenNI2: .oni recordings and live devices.
 *
 * The reader (rx_oni_open ... rx_oni_close) goes through OpenNI2's C API, so
 * a recording is played by OpenNI2's own file driver and a camera by its
 * OpenNI2 driver. A recording is checked for structure before OpenNI2 sees
 * it (OpenNI2 trusts the sizes in a file), so a truncated or corrupted file
 * is refused with RX_ERR_FORMAT and a message naming the file and the part.
 *
 * The writer (rx_oni_writer_*) writes the recording format that file driver
 * plays: uncompressed depth (16-bit mm), colour (RGB888) and IR (16-bit)
 * streams, one frame of each stream per frame set, with seek tables.
 *
 * Frame indices are 0-based here (OpenNI2 numbers recorded frames from 1).
 */
#ifndef RX_IO_ONI_H
#define RX_IO_ONI_H

#include "io/bundle.h"

enum rx_oni_sensor {
	RX_ONI_DEPTH = 0, /* U16 × 1, millimetres, 0 = no reading */
	RX_ONI_COLOR,     /* U8 × 3, RGB */
	RX_ONI_IR,        /* U16 × 1 */
	RX_ONI_SENSOR_COUNT
};
const char *rx_oni_sensor_name(enum rx_oni_sensor s); /* "depth", "color", "ir" */

/* Field of view (radians) of a pinhole camera of that size, and back. The
 * principal point from a field of view is the image centre. */
void rx_oni_fov_from_intrinsics(int width, int height, const struct rx_intrinsics *k, double *hfov,
                                double *vfov);
void rx_oni_intrinsics_from_fov(int width, int height, double hfov, double vfov,
                                struct rx_intrinsics *k);

/* ---- writer ---- */

struct rx_oni_stream_desc {
	enum rx_oni_sensor sensor; /* each sensor at most once per recording */
	int width, height;         /* 1..16384; width*height*bytes <= 1600*1200*3 */
	int fps;                   /* 1..1000: frame sets are 1/fps apart */
	double hfov, vfov;         /* radians, in (0, pi) */
};

struct rx_oni_writer; /* opaque */

/* Starts a recording at path with n (1..3) streams; nothing appears at path
 * until rx_oni_writer_finish (the file is written under a temporary name
 * next to it and renamed). The copy of streams is kept; *out is owned by the
 * caller and released with rx_oni_writer_destroy. */
enum rx_status rx_oni_writer_create(struct rx_ctx *ctx, const char *path,
                                    const struct rx_oni_stream_desc *streams, int n,
                                    struct rx_oni_writer **out);
/* Adds one frame set: frames[i] for stream i, of that stream's size and the
 * sensor's pixel type. The images stay the caller's. */
enum rx_status rx_oni_writer_add(struct rx_ctx *ctx, struct rx_oni_writer *w,
                                 const struct rx_image *const *frames);
/* Writes the seek tables and the end, and renames the file into place; at
 * least one frame set is needed. After an error nothing is left at path. */
enum rx_status rx_oni_writer_finish(struct rx_ctx *ctx, struct rx_oni_writer *w);
/* Frees the writer; an unfinished recording is removed. NULL is fine. */
void rx_oni_writer_destroy(struct rx_oni_writer *w);

/* ---- reader ---- */

struct rx_oni_mode {
	int width, height, fps;
	int pixel_format; /* OpenNI2's OniPixelFormat value */
};

struct rx_oni_stream_info {
	int present;               /* 0: the device or recording has no such stream */
	struct rx_oni_mode mode;   /* the mode frames are read in */
	int n_modes;               /* supported modes, as the driver lists them */
	struct rx_oni_mode *modes; /* owned by the handle */
	double hfov, vfov;         /* radians; 0 when the driver does not say */
};

struct rx_oni; /* opaque: an open recording or device */

/* Opens uri: a path to a .oni recording, a device URI as OpenNI2 lists it,
 * or NULL for any device. Requires a depth stream (RX_ERR_FORMAT for a
 * recording without one, RX_ERR_NO_DEVICE for a device). Colour is
 * registered to depth when the device supports it (rx_oni_registration).
 * *out is owned by the caller: rx_oni_close. */
enum rx_status rx_oni_open(struct rx_ctx *ctx, const char *uri, struct rx_oni **out);
void rx_oni_close(struct rx_oni *o); /* NULL is fine */

int rx_oni_is_recording(const struct rx_oni *o);
/* Frame sets in a recording (the depth stream's frame count); -1 for a
 * live device. */
long rx_oni_frame_count(const struct rx_oni *o);
/* Owned by the handle, valid until rx_oni_close. */
const struct rx_oni_stream_info *rx_oni_stream(const struct rx_oni *o, enum rx_oni_sensor s);
/* 1 when colour is registered to depth (the device does it), 0 when the
 * device cannot; *what gets a static one-line explanation. */
int rx_oni_registration(const struct rx_oni *o, const char **what);
/* Depth intrinsics from the depth stream's field of view (OpenNI2 gives no
 * other calibration); RX_ERR_UNSUPPORTED when the driver reports none. */
enum rx_status rx_oni_intrinsics(struct rx_ctx *ctx, const struct rx_oni *o,
                                 struct rx_intrinsics *out);

struct rx_oni_frameset {
	struct rx_image img[RX_ONI_SENSOR_COUNT]; /* data NULL for absent streams */
	uint64_t timestamp[RX_ONI_SENSOR_COUNT];  /* microseconds, as recorded */
	long index;                               /* 0-based; -1 for a live device */
};

/* Reads frame set index (0..count-1) of a recording, or, with index -1, the
 * next frame set of a live device: the depth frame, and of colour and IR the
 * latest frame of each recorded before it (in a recording retex wrote, the
 * frames written together). Recordings are played on to the frame (OpenNI2's
 * seek cannot be used, docs/capture.md): reading forward is cheap, going back
 * costs a pass through the file. Images are allocated into *out (the caller
 * frees them with rx_oni_frameset_free); on error *out is empty. An index
 * past the end is RX_ERR_INVALID_ARG. */
enum rx_status rx_oni_read(struct rx_ctx *ctx, struct rx_oni *o, long index,
                           struct rx_oni_frameset *out);
void rx_oni_frameset_free(struct rx_oni_frameset *f);

/* A frame set as a scene (depth unit 1 mm, no mask, no joints): intrinsics
 * from rx_oni_intrinsics unless override is not NULL. Colour must be the
 * depth frame's size (registered). On error *out is empty. */
enum rx_status rx_oni_scene(struct rx_ctx *ctx, struct rx_oni *o, long index,
                            const struct rx_intrinsics *override, struct rx_scene *out);

#endif
