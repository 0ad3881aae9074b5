// The one C++ file: OpenCV behind extern "C". Everything here catches
// exceptions so none crosses into C.
#include <cstdlib>
#include <cstring>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

// The core headers have no extern "C" guards of their own (they are C
// headers); without this their functions would be looked up as C++ names.
extern "C" {
#include "core/image.h"
}
#include "core/cvwrap.h"

namespace {

int cv_depth_of(enum rx_pixtype t)
{
	switch (t) {
	case RX_PIX_U8: return CV_8U;
	case RX_PIX_U16: return CV_16U;
	case RX_PIX_F32: return CV_32F;
	}
	return -1;
}

// Wraps an rx_image without copying.
cv::Mat as_mat(const struct rx_image *img)
{
	return cv::Mat(img->height, img->width, CV_MAKETYPE(cv_depth_of(img->type), img->channels),
		       img->data);
}

} // namespace

extern "C" enum rx_status rx_cv_decode(struct rx_ctx *ctx, const void *buf, size_t len,
				       const char *what, struct rx_image *out)
{
	std::memset(out, 0, sizeof(*out));
	try {
		if (len > (size_t)INT32_MAX)
			return rx_error(ctx, RX_ERR_LIMIT, "%s: file too large (%zu bytes)", what, len);
		cv::Mat raw(1, (int)len, CV_8U, const_cast<void *>(buf));
		cv::Mat m = cv::imdecode(raw, cv::IMREAD_UNCHANGED);
		if (m.empty())
			return rx_error(ctx, RX_ERR_FORMAT, "%s: not a readable image", what);
		enum rx_pixtype t;
		switch (m.depth()) {
		case CV_8U: t = RX_PIX_U8; break;
		case CV_16U: t = RX_PIX_U16; break;
		case CV_32F: t = RX_PIX_F32; break;
		default:
			return rx_error(ctx, RX_ERR_UNSUPPORTED,
					"%s: sample type %d not supported (8/16-bit or float)", what,
					m.depth());
		}
		enum rx_status st = rx_image_alloc(ctx, out, m.cols, m.rows, m.channels(), t);
		if (st != RX_OK) {
			rx_ctx_prefix_error(ctx, "%s: ", what);
			return st;
		}
		cv::Mat dst = as_mat(out);
		if (m.channels() == 3)
			cv::cvtColor(m, dst, cv::COLOR_BGR2RGB);
		else if (m.channels() == 4)
			cv::cvtColor(m, dst, cv::COLOR_BGRA2RGBA);
		else
			m.copyTo(dst);
		return RX_OK;
	} catch (const cv::Exception &e) {
		rx_image_free(out);
		return rx_error(ctx, RX_ERR_FORMAT, "%s: OpenCV: %s", what, e.what());
	} catch (...) {
		rx_image_free(out);
		return rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory while decoding", what);
	}
}

extern "C" enum rx_status rx_cv_encode_png(struct rx_ctx *ctx, const struct rx_image *img,
					   void **buf, size_t *len)
{
	*buf = nullptr;
	*len = 0;
	if (!img->data || (img->type != RX_PIX_U8 && img->type != RX_PIX_U16) ||
	    img->channels == 2)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
				"PNG encode: need 8/16-bit samples and 1, 3 or 4 channels");
	try {
		cv::Mat src = as_mat(img), bgr;
		if (img->channels == 3)
			cv::cvtColor(src, bgr, cv::COLOR_RGB2BGR);
		else if (img->channels == 4)
			cv::cvtColor(src, bgr, cv::COLOR_RGBA2BGRA);
		else
			bgr = src;
		std::vector<unsigned char> v;
		std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, 3};
		if (!cv::imencode(".png", bgr, v, params))
			return rx_error(ctx, RX_ERR_INTERNAL, "PNG encode failed");
		*buf = std::malloc(v.size() ? v.size() : 1);
		if (!*buf)
			return rx_error(ctx, RX_ERR_NOMEM, "PNG encode: out of memory");
		std::memcpy(*buf, v.data(), v.size());
		*len = v.size();
		return RX_OK;
	} catch (const cv::Exception &e) {
		return rx_error(ctx, RX_ERR_INTERNAL, "PNG encode: OpenCV: %s", e.what());
	} catch (...) {
		return rx_error(ctx, RX_ERR_NOMEM, "PNG encode: out of memory");
	}
}
