// Zero-copy cv::Mat views of mapped GstVideoFrames that honour the plane
// stride (STYLE.md guideline 8: RGB rows at widths that are not a multiple
// of 4 are padded, so width × channels is not the row step).
//
// Thread safety: stateless; the views live as long as the frame is mapped.
#pragma once

#include <gst/video/video.h>

#include <opencv2/core.hpp>

namespace hf::gst {

// True for the packed 8-bit formats wrapFrame accepts: GRAY8, RGB, BGR,
// RGBx, BGRx, xRGB, xBGR, RGBA, BGRA, ARGB, ABGR.
bool isWrappableFormat(GstVideoFormat format);

// The first plane of a mapped frame as CV_8UC1/3/4 with the frame's stride.
// Writing into the view writes into the frame (map it with GST_MAP_WRITE).
// Throws hf::InvalidArgument for other formats.
cv::Mat wrapFrame(GstVideoFrame* frame);

// True when the colour channels of `format` are in R,G,B order (RGB, RGBx,
// RGBA, xRGB, ARGB); false for BGR orders and grey.
bool isRgbOrder(GstVideoFormat format);

// 8-bit grey of a mapped frame in `gray` (reallocated only when the size
// changes; GRAY8 is referenced, not copied). The 4-byte formats with the
// padding/alpha byte first (xRGB, ARGB, ...) are handled too.
void frameToGray(GstVideoFrame* frame, cv::Mat& gray);

}  // namespace hf::gst
