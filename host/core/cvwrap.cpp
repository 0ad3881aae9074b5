// The one C++ file: OpenCV behind extern "C". Everything here catches
// exceptions so none crosses into C.
#include <algorithm>
#include <climits>
#include <cmath>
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

namespace
{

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
			return rx_error(ctx, RX_ERR_LIMIT, "%s: file too large (%zu bytes)", what,
			                len);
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
			                "%s: sample type %d not supported (8/16-bit or float)",
			                what, m.depth());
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

// ---- segmentation helpers. Each one runs its body through guarded(), which
// turns any exception into a status so none crosses into C.
namespace
{

template <class F> enum rx_status guarded(struct rx_ctx *ctx, const char *what, F body)
{
	try {
		return body();
	} catch (const cv::Exception &e) {
		return rx_error(ctx, RX_ERR_INTERNAL, "%s: OpenCV: %s", what, e.what());
	} catch (const std::bad_alloc &) {
		return rx_error(ctx, RX_ERR_NOMEM, "%s: out of memory", what);
	} catch (...) {
		return rx_error(ctx, RX_ERR_INTERNAL, "%s: unexpected exception", what);
	}
}

bool is_u8(const struct rx_image *img, int channels)
{
	return img && img->data && img->type == RX_PIX_U8 &&
	       (channels == 0 || img->channels == channels);
}

cv::Scalar scalar_of(const struct rx_image *img, const uint8_t *v)
{
	cv::Scalar s;
	for (int c = 0; c < img->channels && c < 4; c++)
		s[c] = v[c];
	return s;
}

// Drawing works in 1/16 pixel fixed point so sub-pixel joints are not rounded.
const int kShift = 4;
cv::Point fixed_point(const double p[2])
{
	double x = std::min(std::max(p[0], -1e6), 1e6), y = std::min(std::max(p[1], -1e6), 1e6);
	return cv::Point((int)std::lround(x * (1 << kShift)), (int)std::lround(y * (1 << kShift)));
}

} // namespace

extern "C" enum rx_status rx_cv_grabcut(struct rx_ctx *ctx, const struct rx_image *rgb,
                                        struct rx_image *labels, int iterations, int margin)
{
	if (!is_u8(rgb, 3) || !is_u8(labels, 1) || rgb->width != labels->width ||
	    rgb->height != labels->height || iterations < 1)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "GrabCut: need RGB and a label mask of one size");
	return guarded(ctx, "GrabCut", [&]() {
		cv::Mat lab = as_mat(labels);
		cv::Mat unsure = lab != (int)RX_CV_GC_BGD;
		cv::Rect box = cv::boundingRect(unsure);
		if (box.area() == 0 ||
		    cv::countNonZero(lab == (int)RX_CV_GC_FGD) +
		                    cv::countNonZero(lab == (int)RX_CV_GC_PR_FGD) ==
		            0)
			return rx_error(ctx, RX_ERR_INVALID_ARG, "GrabCut: no foreground seed");
		box.x -= margin;
		box.y -= margin;
		box.width += 2 * margin;
		box.height += 2 * margin;
		box &= cv::Rect(0, 0, lab.cols, lab.rows);
		cv::Mat roi_lab = lab(box);
		if (cv::countNonZero(roi_lab == (int)RX_CV_GC_BGD) +
		            cv::countNonZero(roi_lab == (int)RX_CV_GC_PR_BGD) ==
		    0)
			return rx_error(ctx, RX_ERR_INVALID_ARG, "GrabCut: no background seed");
		cv::Mat img = as_mat(rgb)(box).clone(), m = roi_lab.clone(), bgd, fgd;
		// A flat colour gives GrabCut no colour models and no contrast: its
		// max-flow then crawls (a minute on a grey 512 x 424) to no answer.
		cv::Scalar mean, dev;
		cv::meanStdDev(img, mean, dev);
		if (dev[0] < 0.5 && dev[1] < 0.5 && dev[2] < 0.5)
			return rx_error(
			        ctx, RX_ERR_FORMAT,
			        "GrabCut: the image is one flat colour, nothing to segment by");
		// GrabCut's k-means starts from OpenCV's (thread-local) random
		// generator: a fixed state makes the result depend on the input only.
		cv::theRNG() = cv::RNG(0x5eed);
		cv::grabCut(img, m, cv::Rect(), bgd, fgd, iterations, cv::GC_INIT_WITH_MASK);
		m.copyTo(roi_lab);
		return RX_OK;
	});
}

extern "C" enum rx_status rx_cv_mask_largest(struct rx_ctx *ctx, struct rx_image *mask, int fill,
                                             size_t *area)
{
	*area = 0;
	if (!is_u8(mask, 1))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "largest component: need a U8 mask");
	return guarded(ctx, "largest component", [&]() {
		cv::Mat m = as_mat(mask), lab, stats, cent;
		int n = cv::connectedComponentsWithStats(m != 0, lab, stats, cent, 8, CV_32S);
		int best = 0;
		for (int i = 1; i < n; i++)
			if (best == 0 || stats.at<int>(i, cv::CC_STAT_AREA) >
			                         stats.at<int>(best, cv::CC_STAT_AREA))
				best = i;
		if (best == 0) {
			m.setTo(0);
			return RX_OK;
		}
		// Holes: background pixels of the component's box that the outside
		// of the box cannot reach without crossing the component.
		cv::Mat comp = lab == best;
		if (!fill) {
			m.setTo(0);
			m.setTo(255, comp);
			*area = (size_t)cv::countNonZero(comp);
			return RX_OK;
		}
		cv::Mat outside;
		cv::copyMakeBorder(comp, outside, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
		cv::floodFill(outside, cv::Point(0, 0), 128, nullptr, 0, 0, 4);
		cv::Mat filled = outside(cv::Rect(1, 1, m.cols, m.rows)) != 128;
		m.setTo(0);
		m.setTo(255, filled);
		*area = (size_t)cv::countNonZero(filled);
		return RX_OK;
	});
}

extern "C" enum rx_status rx_cv_mask_morph(struct rx_ctx *ctx, struct rx_image *mask, int open,
                                           int diameter)
{
	if (!is_u8(mask, 1) || diameter < 1)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "opening: need a U8 mask and a diameter >= 1");
	return guarded(ctx, "opening", [&]() {
		cv::Mat m = as_mat(mask);
		cv::Mat k =
		        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(diameter, diameter));
		cv::morphologyEx(m, m, open ? cv::MORPH_OPEN : cv::MORPH_ERODE, k,
		                 cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 0);
		return RX_OK;
	});
}

extern "C" enum rx_status rx_cv_mask_keep_border_connected(struct rx_ctx *ctx,
                                                           struct rx_image *mask)
{
	if (!is_u8(mask, 1))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "border flood: need a U8 mask");
	return guarded(ctx, "border flood", [&]() {
		cv::Mat m = as_mat(mask), lab;
		int n = cv::connectedComponents(m != 0, lab, 8, CV_32S);
		std::vector<unsigned char> keep((size_t)n, 0);
		for (int x = 0; x < m.cols; x++) {
			keep[(size_t)lab.at<int>(0, x)] = 1;
			keep[(size_t)lab.at<int>(m.rows - 1, x)] = 1;
		}
		for (int y = 0; y < m.rows; y++) {
			keep[(size_t)lab.at<int>(y, 0)] = 1;
			keep[(size_t)lab.at<int>(y, m.cols - 1)] = 1;
		}
		keep[0] = 0;
		for (int y = 0; y < m.rows; y++)
			for (int x = 0; x < m.cols; x++)
				m.at<unsigned char>(y, x) =
				        keep[(size_t)lab.at<int>(y, x)] ? 255 : 0;
		return RX_OK;
	});
}

extern "C" enum rx_status rx_cv_resize(struct rx_ctx *ctx, const struct rx_image *src, int width,
                                       int height, int nearest, struct rx_image *dst)
{
	std::memset(dst, 0, sizeof(*dst));
	if (!is_u8(src, 0) || (src->channels != 1 && src->channels != 3))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "resize: need U8 with 1 or 3 channels");
	enum rx_status st = rx_image_alloc(ctx, dst, width, height, src->channels, RX_PIX_U8);
	if (st != RX_OK)
		return st;
	st = guarded(ctx, "resize", [&]() {
		bool shrink = width < src->width || height < src->height;
		cv::resize(as_mat(src), as_mat(dst), cv::Size(width, height), 0, 0,
		           nearest  ? cv::INTER_NEAREST
		           : shrink ? cv::INTER_AREA
		                    : cv::INTER_LINEAR);
		return RX_OK;
	});
	if (st != RX_OK)
		rx_image_free(dst);
	return st;
}

extern "C" enum rx_status rx_cv_blur(struct rx_ctx *ctx, const struct rx_image *src, int ksize,
                                     struct rx_image *dst)
{
	std::memset(dst, 0, sizeof(*dst));
	if (!is_u8(src, 0) || (src->channels != 1 && src->channels != 3) || ksize < 1 ||
	    ksize % 2 == 0)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "blur: need U8 with 1 or 3 channels, odd size");
	enum rx_status st =
	        rx_image_alloc(ctx, dst, src->width, src->height, src->channels, RX_PIX_U8);
	if (st != RX_OK)
		return st;
	st = guarded(ctx, "blur", [&]() {
		cv::Mat out = as_mat(dst);
		cv::GaussianBlur(as_mat(src), out, cv::Size(ksize, ksize), 0, 0,
		                 cv::BORDER_REPLICATE);
		return RX_OK;
	});
	if (st != RX_OK)
		rx_image_free(dst);
	return st;
}

extern "C" enum rx_status rx_cv_gradient(struct rx_ctx *ctx, const struct rx_image *rgb,
                                         struct rx_image *dst)
{
	std::memset(dst, 0, sizeof(*dst));
	if (!is_u8(rgb, 3))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "gradient: need RGB");
	enum rx_status st = rx_image_alloc(ctx, dst, rgb->width, rgb->height, 1, RX_PIX_F32);
	if (st != RX_OK)
		return st;
	st = guarded(ctx, "gradient", [&]() {
		cv::Mat gx, gy, mag, out = as_mat(dst);
		cv::Sobel(as_mat(rgb), gx, CV_32F, 1, 0, 3, 0.125);
		cv::Sobel(as_mat(rgb), gy, CV_32F, 0, 1, 3, 0.125);
		cv::magnitude(gx.reshape(1), gy.reshape(1), mag);
		mag = mag.reshape(3);
		std::vector<cv::Mat> ch;
		cv::split(mag, ch);
		cv::max(ch[0], ch[1], out);
		cv::max(out, ch[2], out);
		return RX_OK;
	});
	if (st != RX_OK)
		rx_image_free(dst);
	return st;
}

extern "C" enum rx_status rx_cv_outer_contour(struct rx_ctx *ctx, const struct rx_image *mask,
                                              double (**pts)[2], size_t *n)
{
	*pts = nullptr;
	*n = 0;
	if (!is_u8(mask, 1))
		return rx_error(ctx, RX_ERR_INVALID_ARG, "contour: need a U8 mask");
	return guarded(ctx, "contour", [&]() {
		std::vector<std::vector<cv::Point>> cs;
		cv::findContours(as_mat(mask) != 0, cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
		size_t best = cs.size();
		double best_area = -1;
		for (size_t i = 0; i < cs.size(); i++) {
			double a = cv::contourArea(cs[i]) + (double)cs[i].size();
			if (a > best_area) {
				best_area = a;
				best = i;
			}
		}
		if (best == cs.size())
			return RX_OK;
		const std::vector<cv::Point> &c = cs[best];
		*pts = static_cast<double(*)[2]>(rx_alloc_array(c.size(), sizeof(**pts)));
		if (!*pts)
			return rx_error(ctx, RX_ERR_NOMEM, "contour: out of memory");
		for (size_t i = 0; i < c.size(); i++) {
			(*pts)[i][0] = c[i].x;
			(*pts)[i][1] = c[i].y;
		}
		*n = c.size();
		return RX_OK;
	});
}

extern "C" enum rx_status rx_cv_convexity_defects(struct rx_ctx *ctx, const double (*pts)[2],
                                                  size_t n, struct rx_cv_defect *out, size_t max,
                                                  size_t *n_out)
{
	*n_out = 0;
	if (n < 4 || n > (size_t)INT_MAX)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "convexity defects: %zu points", n);
	return guarded(ctx, "convexity defects", [&]() {
		std::vector<cv::Point> c(n);
		std::vector<int> hull;
		std::vector<cv::Vec4i> d;
		for (size_t i = 0; i < n; i++)
			c[i] = cv::Point((int)std::lround(pts[i][0]), (int)std::lround(pts[i][1]));
		cv::convexHull(c, hull, false, false);
		if (hull.size() < 3)
			return RX_OK;
		cv::convexityDefects(c, hull, d);
		std::sort(d.begin(), d.end(),
		          [](const cv::Vec4i &a, const cv::Vec4i &b) { return a[3] > b[3]; });
		for (size_t i = 0; i < d.size() && i < max; i++) {
			out[i].start = (size_t)d[i][0];
			out[i].end = (size_t)d[i][1];
			out[i].far = (size_t)d[i][2];
			out[i].depth = d[i][3] / 256.0;
		}
		*n_out = d.size() < max ? d.size() : max;
		return RX_OK;
	});
}

extern "C" enum rx_status rx_cv_fill_poly(struct rx_ctx *ctx, struct rx_image *img,
                                          const double (*pts)[2], size_t n, const uint8_t *value)
{
	if (!is_u8(img, 0) || n < 3 || n > 4096)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "fill polygon: need U8 and 3..4096 points");
	return guarded(ctx, "fill polygon", [&]() {
		std::vector<cv::Point> p(n);
		for (size_t i = 0; i < n; i++)
			p[i] = fixed_point(pts[i]);
		std::vector<std::vector<cv::Point>> ps{p};
		cv::Mat m = as_mat(img);
		cv::fillPoly(m, ps, scalar_of(img, value), cv::LINE_8, kShift);
		return RX_OK;
	});
}

extern "C" enum rx_status rx_cv_line(struct rx_ctx *ctx, struct rx_image *img, const double a[2],
                                     const double b[2], int thickness, const uint8_t *value)
{
	if (!is_u8(img, 0) || thickness < 1)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "line: need U8 and thickness >= 1");
	return guarded(ctx, "line", [&]() {
		cv::Mat m = as_mat(img);
		cv::line(m, fixed_point(a), fixed_point(b), scalar_of(img, value),
		         std::min(thickness, 32767), cv::LINE_8, kShift);
		return RX_OK;
	});
}

extern "C" enum rx_status rx_cv_circle(struct rx_ctx *ctx, struct rx_image *img, const double c[2],
                                       double r, int filled, const uint8_t *value)
{
	if (!is_u8(img, 0) || !(r >= 0) || r > 1e5)
		return rx_error(ctx, RX_ERR_INVALID_ARG, "circle: need U8 and a radius 0..1e5");
	return guarded(ctx, "circle", [&]() {
		cv::Mat m = as_mat(img);
		cv::circle(m, fixed_point(c), (int)std::lround(r * (1 << kShift)),
		           scalar_of(img, value), filled ? cv::FILLED : 1, cv::LINE_8, kShift);
		return RX_OK;
	});
}

extern "C" enum rx_status rx_cv_draw_mask_edge(struct rx_ctx *ctx, struct rx_image *img,
                                               const struct rx_image *mask, int thickness,
                                               const uint8_t *value)
{
	if (!is_u8(img, 0) || !is_u8(mask, 1) || img->width != mask->width ||
	    img->height != mask->height || thickness < 1)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "mask edge: need U8 image and mask of one size");
	return guarded(ctx, "mask edge", [&]() {
		std::vector<std::vector<cv::Point>> cs;
		cv::findContours(as_mat(mask) != 0, cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
		cv::Mat m = as_mat(img);
		cv::drawContours(m, cs, -1, scalar_of(img, value), thickness, cv::LINE_8);
		return RX_OK;
	});
}

extern "C" enum rx_status rx_cv_text(struct rx_ctx *ctx, struct rx_image *img, const char *text,
                                     const double org[2], double scale, int thickness,
                                     const uint8_t *value)
{
	if (!is_u8(img, 0) || !text || !(scale > 0 && scale <= 100) || thickness < 1)
		return rx_error(ctx, RX_ERR_INVALID_ARG,
		                "text: need U8, a text, scale 0..100 and thickness >= 1");
	return guarded(ctx, "text", [&]() {
		cv::Mat m = as_mat(img);
		cv::Point at((int)std::lround(std::min(std::max(org[0], -1e6), 1e6)),
		             (int)std::lround(std::min(std::max(org[1], -1e6), 1e6)));
		cv::putText(m, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, scalar_of(img, value),
		            std::min(thickness, 255), cv::LINE_AA);
		return RX_OK;
	});
}

extern "C" void rx_cv_text_size(const char *text, double scale, int thickness, int *w, int *h)
{
	*w = *h = 0;
	try {
		int base = 0;
		cv::Size sz = cv::getTextSize(text ? text : "", cv::FONT_HERSHEY_SIMPLEX, scale,
		                              thickness, &base);
		*w = sz.width;
		*h = sz.height;
	} catch (...) {
		// a size of 0 draws nothing wrong
	}
}
