// RGB <-> YIQ colour conversion (thesis §4.7; docs/method.md §3).
//
// The forward matrix is the NTSC (FCC 1953) one, on R, G, B in 0..255:
//   Y = 0.299 R + 0.587 G + 0.114 B
//   I = 0.596 R - 0.274 G - 0.322 B
//   Q = 0.211 R - 0.523 G + 0.312 B
// so Y is in 0..255, I in about ±152 and Q in about ±134. The I and Q rows sum
// to exactly zero (greys have I = Q = 0). The inverse used by yiqToRgb is the
// exact inverse of this matrix (computed in double once), not the rounded
// coefficients usually printed, so a float round trip is exact to rounding.
//
// Thread safety: free functions without shared state; reentrant.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace hf::texture {

// The forward (RGB -> YIQ) and inverse (YIQ -> RGB) matrices.
const Eigen::Matrix3d& rgbToYiqMatrix();
const Eigen::Matrix3d& yiqToRgbMatrix();

// One colour (R, G, B) -> (Y, I, Q) and back; no clamping.
Eigen::Vector3d rgbToYiq(const Eigen::Vector3d& rgb);
Eigen::Vector3d yiqToRgb(const Eigen::Vector3d& yiq);

// Requires bgr.type() == CV_8UC3 (OpenCV's BGR order), else hf::InvalidArgument.
// Ensures: yiq is CV_32FC3, same size, channels (Y, I, Q). `yiq` is
// reallocated only if its size or type differ, so a reused output allocates
// nothing per frame.
void bgrToYiq(const cv::Mat& bgr, cv::Mat& yiq);

// Requires yiq.type() == CV_32FC3, else hf::InvalidArgument.
// Ensures: bgr is CV_8UC3 BGR, each channel rounded to nearest and clamped to
// 0..255. Reallocates `bgr` only when needed.
void yiqToBgr(const cv::Mat& yiq, cv::Mat& bgr);

}  // namespace hf::texture
