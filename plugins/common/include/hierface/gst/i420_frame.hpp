// I420 frames for algorithms that work in BGR (bgcompose's compositor):
// read a mapped frame into OpenCV's contiguous I420 layout and BGR, and write
// a BGR region back so that everything outside it stays bit-identical.
// Chroma is subsampled 2×2, so a region is written in whole chroma samples:
// evenAligned() grows it to even corners first.
//
// Every plane is read and written at its own stride (GStreamer pads the rows
// of a 15-pixel-wide Y plane to 16 and its 8-sample chroma rows to 8, of an
// 18-wide frame to 20 and 12).
//
// Thread safety: stateless; the frames must stay mapped during a call.
#pragma once

#include <gst/video/video.h>

#include <opencv2/core.hpp>

namespace hf::gst {

// The mapped I420 frame `f` as one contiguous (h·3/2) × w CV_8UC1 matrix in
// `yuv` (Y rows, then U, then V, each w/2 × h/2 packed: what
// cv::COLOR_YUV2BGR_I420 takes), reallocated only when the size changes.
// Requires an I420 frame of even width and height (else hf::InvalidArgument).
void i420ToMat(GstVideoFrame* f, cv::Mat& yuv);

// The frame in BGR (CV_8UC3) via i420ToMat into `yuv` (scratch). Requires as
// i420ToMat.
void i420ToBgr(GstVideoFrame* f, cv::Mat& yuv, cv::Mat& bgr);

// `r` grown to even corners (x, y down to even; right and bottom edges up to
// even) and clipped to the even part of `size` (an odd last column or row is
// never included). May be empty.
cv::Rect evenAligned(const cv::Rect& r, cv::Size size);

// Converts the region `r` of the BGR image `bgr` to I420 (via `scratch`) and
// writes it into the same region of the mapped I420 frame `f`, chroma at
// (r.x/2, r.y/2); nothing else in `f` changes. Requires an even-aligned,
// non-empty `r` inside both `bgr` (CV_8UC3) and the even part of `f` (else
// hf::InvalidArgument). `f` may have odd dimensions.
void writeBgrRegionToI420(const cv::Mat& bgr, const cv::Rect& r, cv::Mat& scratch, GstVideoFrame* f);

}  // namespace hf::gst
