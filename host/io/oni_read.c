/* The capture reader: recordings and devices through OpenNI2's C API.
 *
 * A recording is played in OpenNI2's manual mode: its player thread stops
 * before each frame record until a reader waits for a frame, and each
 * stream keeps only its latest frame, so reading depth frame k leaves the
 * colour and IR frames recorded just before it waiting (play_to). */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

/* OniCTypes.h names these without "struct", which C requires. */
typedef struct _OniDevice _OniDevice;
typedef struct _OniStream _OniStream;
typedef struct _OniRecorder _OniRecorder;
#include <OniCAPI.h>

#include "io/oni.h"
#include "io/oni_format.h"

/* How long a frame may take: a recording's frames are already on disk; a
 * camera may need a moment to start streaming. */
#define FILE_TIMEOUT_MS   5000
#define DEVICE_TIMEOUT_MS 10000

struct rx_oni {
	char name[4096];
	OniDeviceHandle dev;
	OniStreamHandle st[RX_ONI_SENSOR_COUNT];
	struct rx_oni_stream_info info[RX_ONI_SENSOR_COUNT];
	int recording;
	long frames;
	int registered;
	const char *reg_what;
};

static const OniSensorType oni_type[RX_ONI_SENSOR_COUNT] = {ONI_SENSOR_DEPTH, ONI_SENSOR_COLOR,
                                                            ONI_SENSOR_IR};
static const int oni_format[RX_ONI_SENSOR_COUNT] = {
        ONI_PIXEL_FORMAT_DEPTH_1_MM, ONI_PIXEL_FORMAT_RGB888, ONI_PIXEL_FORMAT_GRAY16};

const char *rx_oni_sensor_name(enum rx_oni_sensor s)
{
	static const char *const n[] = {"depth", "color", "ir"};
	return (unsigned)s < RX_ONI_SENSOR_COUNT ? n[s] : "?";
}

void rx_oni_fov_from_intrinsics(int width, int height, const struct rx_intrinsics *k, double *hfov,
                                double *vfov)
{
	*hfov = 2 * atan(width / (2 * k->fx));
	*vfov = 2 * atan(height / (2 * k->fy));
}

void rx_oni_intrinsics_from_fov(int width, int height, double hfov, double vfov,
                                struct rx_intrinsics *k)
{
	/* Pixel centres are at integer coordinates, so the centre is (w-1)/2. */
	k->fx = width / (2 * tan(hfov / 2));
	k->fy = height / (2 * tan(vfov / 2));
	k->cx = (width - 1) / 2.0;
	k->cy = (height - 1) / 2.0;
}

/* OpenNI2's last error on one line: it indents and ends its lines. */
static const char *oni_msg(void)
{
	static _Thread_local char buf[512];
	const char *m = oniGetExtendedError();
	size_t n = 0;

	for (; m && *m && n + 1 < sizeof(buf); m++) {
		int space = *m == ' ' || *m == '\t' || *m == '\n' || *m == '\r';
		if (!space)
			buf[n++] = *m;
		else if (n && buf[n - 1] != ' ')
			buf[n++] = ' ';
	}
	while (n && buf[n - 1] == ' ')
		n--;
	buf[n] = '\0';
	return n ? buf : "no details from OpenNI2";
}

/* OpenNI2 is started once per process and never shut down: oniShutdown
 * unloads the drivers without freeing what their static objects hold, and
 * every start loads all of them again. */
static pthread_once_t oni_once = PTHREAD_ONCE_INIT;
static OniStatus oni_started = ONI_STATUS_ERROR;
static char oni_start_msg[512];

static void oni_start(void)
{
	oni_started = oniInitialize(ONI_API_VERSION);
	if (oni_started != ONI_STATUS_OK)
		snprintf(oni_start_msg, sizeof(oni_start_msg), "%s", oni_msg());
}

static void to_mode(const OniVideoMode *v, struct rx_oni_mode *m)
{
	m->width = v->resolutionX;
	m->height = v->resolutionY;
	m->fps = v->fps;
	m->pixel_format = v->pixelFormat;
}

/* Picks the mode with our pixel format for a device (the largest), and keeps
 * a recording's as recorded. 0 when the stream has none we can read. */
static int choose_mode(const struct rx_oni *o, enum rx_oni_sensor s, const OniSensorInfo *si,
                       OniVideoMode *cur)
{
	const OniVideoMode *best = NULL;

	if ((int)cur->pixelFormat == oni_format[s])
		return 1;
	if (o->recording)
		return 0;
	for (int i = 0; i < si->numSupportedVideoModes; i++) {
		const OniVideoMode *v = &si->pSupportedVideoModes[i];
		if ((int)v->pixelFormat == oni_format[s] &&
		    (!best ||
		     v->resolutionX * v->resolutionY > best->resolutionX * best->resolutionY))
			best = v;
	}
	if (!best)
		return 0;
	*cur = *best;
	return 1;
}

static enum rx_status open_stream(struct rx_ctx *ctx, struct rx_oni *o, enum rx_oni_sensor s)
{
	const OniSensorInfo *si = oniDeviceGetSensorInfo(o->dev, oni_type[s]);
	struct rx_oni_stream_info *in = &o->info[s];
	OniVideoMode vm;
	float fov;
	int size = sizeof(vm);

	if (!si)
		return RX_OK;
	if (oniDeviceCreateStream(o->dev, oni_type[s], &o->st[s]) != ONI_STATUS_OK)
		return rx_error(ctx, RX_ERR_IO, "%s: %s stream: %s", o->name, rx_oni_sensor_name(s),
		                oni_msg());
	if (oniStreamGetProperty(o->st[s], ONI_STREAM_PROPERTY_VIDEO_MODE, &vm, &size) !=
	    ONI_STATUS_OK)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: %s stream has no video mode: %s", o->name,
		                rx_oni_sensor_name(s), oni_msg());
	if (si->numSupportedVideoModes > 0) {
		in->modes = rx_alloc_array((size_t)si->numSupportedVideoModes, sizeof(*in->modes));
		if (!in->modes)
			return rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory", o->name);
		for (int i = 0; i < si->numSupportedVideoModes; i++)
			to_mode(&si->pSupportedVideoModes[i], &in->modes[i]);
		in->n_modes = si->numSupportedVideoModes;
	}
	if (!choose_mode(o, s, si, &vm)) {
		/* A colour or IR stream in another format is left out; depth is needed. */
		if (s == RX_ONI_DEPTH)
			return rx_error(ctx, RX_ERR_UNSUPPORTED,
			                "%s: depth stream pixel format %d: retex reads 1 mm depth "
			                "(format %d)",
			                o->name, (int)vm.pixelFormat, oni_format[s]);
		oniStreamDestroy(o->st[s]);
		o->st[s] = NULL;
		return RX_OK;
	}
	if (!o->recording && oniStreamSetProperty(o->st[s], ONI_STREAM_PROPERTY_VIDEO_MODE, &vm,
	                                          sizeof(vm)) != ONI_STATUS_OK)
		return rx_error(ctx, RX_ERR_IO, "%s: %s stream: cannot set %dx%d: %s", o->name,
		                rx_oni_sensor_name(s), vm.resolutionX, vm.resolutionY, oni_msg());
	if (vm.resolutionX < 1 || vm.resolutionY < 1 || vm.resolutionX > RX_IMAGE_MAX_SIDE ||
	    vm.resolutionY > RX_IMAGE_MAX_SIDE)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: %s stream size %dx%d: each side 1..%d",
		                o->name, rx_oni_sensor_name(s), vm.resolutionX, vm.resolutionY,
		                RX_IMAGE_MAX_SIDE);
	to_mode(&vm, &in->mode);
	size = sizeof(fov);
	if (oniStreamGetProperty(o->st[s], ONI_STREAM_PROPERTY_HORIZONTAL_FOV, &fov, &size) ==
	    ONI_STATUS_OK)
		in->hfov = fov;
	size = sizeof(fov);
	if (oniStreamGetProperty(o->st[s], ONI_STREAM_PROPERTY_VERTICAL_FOV, &fov, &size) ==
	    ONI_STATUS_OK)
		in->vfov = fov;
	in->present = 1;
	return RX_OK;
}

static void registration(struct rx_oni *o)
{
	OniImageRegistrationMode m = ONI_IMAGE_REGISTRATION_DEPTH_TO_COLOR;

	/* OpenNI2 registers by mapping depth onto the colour camera, after which
	 * the two share one pixel grid: what a scene needs. */
	if (o->st[RX_ONI_COLOR] && oniDeviceIsImageRegistrationModeSupported(o->dev, m) &&
	    oniDeviceSetProperty(o->dev, ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION, &m, sizeof(m)) ==
	            ONI_STATUS_OK) {
		o->registered = 1;
		o->reg_what = "colour registered to depth by the device";
	} else if (!o->st[RX_ONI_COLOR]) {
		o->reg_what = "no colour stream";
	} else if (o->recording) {
		o->reg_what = "a recording: colour is as recorded (registered only if it was "
		              "when recorded)";
	} else {
		o->reg_what = "the device cannot register colour to depth";
	}
}

/* Manual playback (see the top of the file) and rewind at the end, so every
 * frame set stays reachable by playing on (play_to). */
static enum rx_status setup_playback(struct rx_ctx *ctx, struct rx_oni *o)
{
	float speed = -1.0f;
	OniBool repeat = 1;
	int n = 0, size = sizeof(n);

	if (oniDeviceSetProperty(o->dev, ONI_DEVICE_PROPERTY_PLAYBACK_SPEED, &speed,
	                         sizeof(speed)) != ONI_STATUS_OK ||
	    oniDeviceSetProperty(o->dev, ONI_DEVICE_PROPERTY_PLAYBACK_REPEAT_ENABLED, &repeat,
	                         sizeof(repeat)) != ONI_STATUS_OK)
		return rx_error(ctx, RX_ERR_IO, "%s: cannot control playback: %s", o->name,
		                oni_msg());
	if (oniStreamGetProperty(o->st[RX_ONI_DEPTH], ONI_STREAM_PROPERTY_NUMBER_OF_FRAMES, &n,
	                         &size) != ONI_STATUS_OK ||
	    n < 1)
		return rx_error(ctx, RX_ERR_FORMAT, "%s: the depth stream has no frames", o->name);
	o->frames = n;
	return RX_OK;
}

enum rx_status rx_oni_open(struct rx_ctx *ctx, const char *uri, struct rx_oni **out)
{
	enum rx_status st = RX_OK;
	struct rx_oni *o;
	struct stat sb;

	*out = NULL;
	o = rx_alloc_array(1, sizeof(*o));
	if (!o)
		return rx_error(ctx, RX_ERR_NOMEM, "out of memory");
	o->frames = -1;
	snprintf(o->name, sizeof(o->name), "%s", uri ? uri : "any device");
	if (uri && (stat(uri, &sb) == 0 || strstr(uri, ".oni"))) {
		/* A path: check the file before OpenNI2 reads it. */
		o->recording = 1;
		if ((st = rx_oni_check_file(ctx, uri)) != RX_OK)
			goto fail;
	}
	pthread_once(&oni_once, oni_start);
	if (oni_started != ONI_STATUS_OK) {
		st = rx_error(ctx, RX_ERR_IO, "OpenNI2 does not start: %s", oni_start_msg);
		goto fail;
	}
	if (oniDeviceOpen(uri, &o->dev) != ONI_STATUS_OK) {
		o->dev = NULL;
		st = rx_error(ctx, o->recording ? RX_ERR_FORMAT : RX_ERR_NO_DEVICE,
		              "%s: OpenNI2 cannot open it: %s", o->name, oni_msg());
		goto fail;
	}
	for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++)
		if ((st = open_stream(ctx, o, (enum rx_oni_sensor)s)) != RX_OK)
			goto fail;
	if (!o->info[RX_ONI_DEPTH].present) {
		st = rx_error(ctx, o->recording ? RX_ERR_FORMAT : RX_ERR_NO_DEVICE,
		              "%s: no depth stream", o->name);
		goto fail;
	}
	if (o->recording && (st = setup_playback(ctx, o)) != RX_OK)
		goto fail;
	registration(o);
	if (!o->recording && o->st[RX_ONI_COLOR])
		oniDeviceEnableDepthColorSync(o->dev); /* best effort: not every device can */
	for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++) {
		if (o->st[s] && oniStreamStart(o->st[s]) != ONI_STATUS_OK) {
			st = rx_error(ctx, RX_ERR_IO, "%s: %s stream does not start: %s", o->name,
			              rx_oni_sensor_name((enum rx_oni_sensor)s), oni_msg());
			goto fail;
		}
	}
	*out = o;
	return RX_OK;
fail:
	rx_oni_close(o);
	return st;
}

void rx_oni_close(struct rx_oni *o)
{
	if (!o)
		return;
	/* Every stream stops before any is destroyed: the file driver's player
	 * thread walks its stream list without a lock, so it should find no
	 * started stream to deliver to while the list shrinks. */
	for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++)
		if (o->st[s])
			oniStreamStop(o->st[s]);
	for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++) {
		if (o->st[s])
			oniStreamDestroy(o->st[s]);
		free(o->info[s].modes);
	}
	if (o->dev)
		oniDeviceClose(o->dev);
	free(o);
}

int rx_oni_is_recording(const struct rx_oni *o)
{
	return o->recording;
}

long rx_oni_frame_count(const struct rx_oni *o)
{
	return o->frames;
}

const struct rx_oni_stream_info *rx_oni_stream(const struct rx_oni *o, enum rx_oni_sensor s)
{
	return (unsigned)s < RX_ONI_SENSOR_COUNT ? &o->info[s] : NULL;
}

int rx_oni_registration(const struct rx_oni *o, const char **what)
{
	if (what)
		*what = o->reg_what;
	return o->registered;
}

enum rx_status rx_oni_intrinsics(struct rx_ctx *ctx, const struct rx_oni *o,
                                 struct rx_intrinsics *out)
{
	const struct rx_oni_stream_info *d = &o->info[RX_ONI_DEPTH];

	if (!(d->hfov > 0 && d->hfov < M_PI && d->vfov > 0 && d->vfov < M_PI))
		return rx_error(ctx, RX_ERR_UNSUPPORTED,
		                "%s: the depth stream gives no field of view; pass the intrinsics",
		                o->name);
	rx_oni_intrinsics_from_fov(d->mode.width, d->mode.height, d->hfov, d->vfov, out);
	return RX_OK;
}

/* Waits for stream s's next frame (a recording's player delivers one record
 * per request in manual mode) and takes it; the caller releases it. */
static enum rx_status next_frame(struct rx_ctx *ctx, struct rx_oni *o, enum rx_oni_sensor s,
                                 OniFrame **f)
{
	int which;

	*f = NULL;
	if (oniWaitForAnyStream(&o->st[s], 1, &which,
	                        o->recording ? FILE_TIMEOUT_MS : DEVICE_TIMEOUT_MS) !=
	            ONI_STATUS_OK ||
	    oniStreamReadFrame(o->st[s], f) != ONI_STATUS_OK || !*f) {
		*f = NULL;
		return rx_error(ctx, RX_ERR_IO, "%s: no %s frame: %s", o->name,
		                rx_oni_sensor_name(s), oni_msg());
	}
	return RX_OK;
}

/* Checks frame f against the stream's mode, copies it into out and
 * releases it. */
static enum rx_status take(struct rx_ctx *ctx, struct rx_oni *o, enum rx_oni_sensor s, OniFrame *f,
                           long index, struct rx_oni_frameset *out)
{
	const struct rx_oni_mode *m = &o->info[s].mode;
	int ch = s == RX_ONI_COLOR ? 3 : 1;
	enum rx_pixtype t = s == RX_ONI_COLOR ? RX_PIX_U8 : RX_PIX_U16;
	size_t row = 0, bytes = 0;
	enum rx_status st = RX_OK;
	/* The mode comes from the file: sizes go through the checked helpers. */
	int bad_size = m->width < 1 || m->height < 1 ||
	               rx_mul_size((size_t)m->width, (size_t)ch * (size_t)t, &row) ||
	               rx_mul_size(row, (size_t)m->height, &bytes);

	if (bad_size || f->videoMode.resolutionX != m->width ||
	    f->videoMode.resolutionY != m->height ||
	    (int)f->videoMode.pixelFormat != oni_format[s] || f->stride < 0 ||
	    (size_t)f->stride != row || f->dataSize < 0 || (size_t)f->dataSize != bytes) {
		st = rx_error(ctx, RX_ERR_FORMAT,
		              "%s: %s frame %ld: %dx%d format %d, %d bytes; the stream is %dx%d "
		              "format %d",
		              o->name, rx_oni_sensor_name(s), index, f->videoMode.resolutionX,
		              f->videoMode.resolutionY, (int)f->videoMode.pixelFormat, f->dataSize,
		              m->width, m->height, oni_format[s]);
		goto out;
	}
	if ((st = rx_image_alloc(ctx, &out->img[s], m->width, m->height, ch, t)) != RX_OK)
		goto out;
	memcpy(out->img[s].data, f->data, (size_t)f->dataSize);
	out->timestamp[s] = f->timestamp;
out:
	oniFrameRelease(f);
	return st;
}

/* Plays a recording on to depth frame index. OpenNI2's seek command cannot
 * be used: in Debian's libOpenNI2 2.2.0.33 the stream it passes to the file
 * driver is never stored (the upstream code keeps it in a variable whose
 * scope has ended, and the optimiser drops the store), and the driver
 * crashes on it. So frames are taken in file order, wrapping at the end:
 * forward is cheap, backward costs one pass through the file. */
static enum rx_status play_to(struct rx_ctx *ctx, struct rx_oni *o, long index,
                              struct rx_oni_frameset *out)
{
	enum rx_status st;
	OniFrame *f;

	/* Each pass through the file delivers every depth frame once. */
	for (long n = 0; n <= o->frames; n++) {
		if ((st = next_frame(ctx, o, RX_ONI_DEPTH, &f)) != RX_OK)
			return st;
		if (f->frameIndex < 1 || f->frameIndex > o->frames) {
			st = rx_error(ctx, RX_ERR_FORMAT, "%s: depth frame numbered %d (of %ld)",
			              o->name, f->frameIndex, o->frames);
			oniFrameRelease(f);
			return st;
		}
		if (f->frameIndex == index + 1)
			return take(ctx, o, RX_ONI_DEPTH, f, index, out);
		oniFrameRelease(f);
	}
	return rx_error(ctx, RX_ERR_FORMAT, "%s: depth frame %ld never came in a pass", o->name,
	                index);
}

enum rx_status rx_oni_read(struct rx_ctx *ctx, struct rx_oni *o, long index,
                           struct rx_oni_frameset *out)
{
	enum rx_status st = RX_OK;
	OniFrame *f;

	memset(out, 0, sizeof(*out));
	out->index = -1;
	if (o->recording) {
		if (index < 0 || index >= o->frames)
			return rx_error(ctx, RX_ERR_INVALID_ARG,
			                "%s: frame %ld: the recording has frames 0..%ld", o->name,
			                index, o->frames - 1);
		st = play_to(ctx, o, index, out);
		out->index = index;
	} else if (index != -1) {
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "%s: a live device has no frame %ld; read the next one (-1)",
		                o->name, index);
	} else if ((st = next_frame(ctx, o, RX_ONI_DEPTH, &f)) == RX_OK) {
		st = take(ctx, o, RX_ONI_DEPTH, f, index, out);
	}
	/* Colour and IR: the latest frame of each delivered before that depth
	 * frame (in a recording retex wrote, the same frame set). */
	for (int s = 1; s < RX_ONI_SENSOR_COUNT && st == RX_OK; s++) {
		if (!o->st[s])
			continue;
		if ((st = next_frame(ctx, o, (enum rx_oni_sensor)s, &f)) == RX_OK)
			st = take(ctx, o, (enum rx_oni_sensor)s, f, index, out);
	}
	if (st != RX_OK)
		rx_oni_frameset_free(out);
	return st;
}

void rx_oni_frameset_free(struct rx_oni_frameset *f)
{
	for (int s = 0; s < RX_ONI_SENSOR_COUNT; s++)
		rx_image_free(&f->img[s]);
	memset(f, 0, sizeof(*f));
	f->index = -1;
}
