#include "hierface/gst/frame_wrap.hpp"

#include "hierface/core/error.hpp"

#include <opencv2/imgproc.hpp>

namespace hf::gst {

bool isWrappableFormat(GstVideoFormat format)
{
    switch (format) {
    case GST_VIDEO_FORMAT_GRAY8:
    case GST_VIDEO_FORMAT_RGB:
    case GST_VIDEO_FORMAT_BGR:
    case GST_VIDEO_FORMAT_RGBx:
    case GST_VIDEO_FORMAT_BGRx:
    case GST_VIDEO_FORMAT_xRGB:
    case GST_VIDEO_FORMAT_xBGR:
    case GST_VIDEO_FORMAT_RGBA:
    case GST_VIDEO_FORMAT_BGRA:
    case GST_VIDEO_FORMAT_ARGB:
    case GST_VIDEO_FORMAT_ABGR: return true;
    default: return false;
    }
}

bool isRgbOrder(GstVideoFormat format)
{
    switch (format) {
    case GST_VIDEO_FORMAT_RGB:
    case GST_VIDEO_FORMAT_RGBx:
    case GST_VIDEO_FORMAT_RGBA:
    case GST_VIDEO_FORMAT_xRGB:
    case GST_VIDEO_FORMAT_ARGB: return true;
    default: return false;
    }
}

cv::Mat wrapFrame(GstVideoFrame* frame)
{
    const GstVideoFormat format = GST_VIDEO_FRAME_FORMAT(frame);
    if (!isWrappableFormat(format))
        throw InvalidArgument(std::string("Video format ") + gst_video_format_to_string(format) +
                              " is not a packed 8-bit RGB or grey format.");
    const int channels = GST_VIDEO_FRAME_N_COMPONENTS(frame) == 1 ? 1 : GST_VIDEO_FRAME_COMP_PSTRIDE(frame, 0);
    return cv::Mat(GST_VIDEO_FRAME_HEIGHT(frame), GST_VIDEO_FRAME_WIDTH(frame), CV_8UC(channels),
                   GST_VIDEO_FRAME_PLANE_DATA(frame, 0), static_cast<size_t>(GST_VIDEO_FRAME_PLANE_STRIDE(frame, 0)));
}

void frameToGray(GstVideoFrame* frame, cv::Mat& gray)
{
    const GstVideoFormat format = GST_VIDEO_FRAME_FORMAT(frame);
    const cv::Mat view = wrapFrame(frame);
    // `gray` may still view an earlier (now unmapped) GRAY8 frame: never
    // convert into borrowed memory.
    if (format != GST_VIDEO_FORMAT_GRAY8 && !gray.empty() && (!gray.u || gray.u->refcount > 1)) gray.release();
    switch (format) {
    case GST_VIDEO_FORMAT_GRAY8: gray = view; return;
    case GST_VIDEO_FORMAT_RGB: cv::cvtColor(view, gray, cv::COLOR_RGB2GRAY); return;
    case GST_VIDEO_FORMAT_BGR: cv::cvtColor(view, gray, cv::COLOR_BGR2GRAY); return;
    case GST_VIDEO_FORMAT_RGBx:
    case GST_VIDEO_FORMAT_RGBA: cv::cvtColor(view, gray, cv::COLOR_RGBA2GRAY); return;
    case GST_VIDEO_FORMAT_BGRx:
    case GST_VIDEO_FORMAT_BGRA: cv::cvtColor(view, gray, cv::COLOR_BGRA2GRAY); return;
    default: break;
    }
    // Padding/alpha first: drop byte 0 and convert the remaining three.
    static thread_local cv::Mat three;
    three.create(view.rows, view.cols, CV_8UC3);
    const int fromTo[] = {1, 0, 2, 1, 3, 2};
    cv::mixChannels(&view, 1, &three, 1, fromTo, 3);
    cv::cvtColor(three, gray, isRgbOrder(format) ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY);
}

}  // namespace hf::gst
