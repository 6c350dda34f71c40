#include "hierface/gst/i420_frame.hpp"

#include "hierface/core/error.hpp"

#include <opencv2/imgproc.hpp>

#include <cstring>
#include <string>

namespace hf::gst {

namespace {

void requireI420(GstVideoFrame* f)
{
    if (GST_VIDEO_FRAME_FORMAT(f) != GST_VIDEO_FORMAT_I420)
        throw InvalidArgument(std::string("An I420 frame was expected, not ") +
                              gst_video_format_to_string(GST_VIDEO_FRAME_FORMAT(f)) + ".");
}

guint8* row(GstVideoFrame* f, int plane, int y)
{
    return static_cast<guint8*>(GST_VIDEO_FRAME_PLANE_DATA(f, plane)) + y * GST_VIDEO_FRAME_PLANE_STRIDE(f, plane);
}

}  // namespace

void i420ToMat(GstVideoFrame* f, cv::Mat& yuv)
{
    requireI420(f);
    const int w = GST_VIDEO_FRAME_WIDTH(f), h = GST_VIDEO_FRAME_HEIGHT(f);
    if (w % 2 || h % 2)
        throw InvalidArgument("An I420 frame of " + std::to_string(w) + "x" + std::to_string(h) +
                              " has an odd side; OpenCV's I420 layout needs an even width and height.");
    yuv.create(h * 3 / 2, w, CV_8UC1);
    for (int y = 0; y < h; ++y) std::memcpy(yuv.ptr(y), row(f, 0, y), size_t(w));
    for (int p = 1; p <= 2; ++p) {
        guint8* dst = yuv.ptr(h) + (p - 1) * (w / 2) * (h / 2);
        for (int y = 0; y < h / 2; ++y) std::memcpy(dst + y * (w / 2), row(f, p, y), size_t(w / 2));
    }
}

void i420ToBgr(GstVideoFrame* f, cv::Mat& yuv, cv::Mat& bgr)
{
    i420ToMat(f, yuv);
    cv::cvtColor(yuv, bgr, cv::COLOR_YUV2BGR_I420);
}

cv::Rect evenAligned(const cv::Rect& r, cv::Size size)
{
    const cv::Rect grown(cv::Point(r.x & ~1, r.y & ~1), cv::Point((r.x + r.width + 1) & ~1, (r.y + r.height + 1) & ~1));
    return grown & cv::Rect(0, 0, size.width & ~1, size.height & ~1);
}

void writeBgrRegionToI420(const cv::Mat& bgr, const cv::Rect& r, cv::Mat& scratch, GstVideoFrame* f)
{
    requireI420(f);
    const cv::Size even(GST_VIDEO_FRAME_WIDTH(f) & ~1, GST_VIDEO_FRAME_HEIGHT(f) & ~1);
    if (bgr.type() != CV_8UC3 || r.empty() || evenAligned(r, even) != r || (r & cv::Rect(0, 0, bgr.cols, bgr.rows)) != r)
        throw InvalidArgument("The region written into an I420 frame must be even-aligned and inside both the BGR "
                              "image and the frame.");
    cv::cvtColor(bgr(r), scratch, cv::COLOR_BGR2YUV_I420);
    for (int y = 0; y < r.height; ++y) std::memcpy(row(f, 0, r.y + y) + r.x, scratch.ptr(y), size_t(r.width));
    const int cw = r.width / 2, ch = r.height / 2;
    for (int p = 1; p <= 2; ++p) {
        const guint8* src = scratch.ptr(r.height) + (p - 1) * cw * ch;
        for (int y = 0; y < ch; ++y) std::memcpy(row(f, p, r.y / 2 + y) + r.x / 2, src + y * cw, size_t(cw));
    }
}

}  // namespace hf::gst
