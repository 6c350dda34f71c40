// Structural similarity (Wang, Bovik, Sheikh & Simoncelli 2004) of a face
// region: how well a resynthesis keeps the structure of the footage (eyes,
// brows, nose) where PSNR mostly sees brightness. Used for footage at other
// sizes than the training clips (issue 12), where a face pasted at the wrong
// scale or cut open shows up at once.
//
// Thread safety: pure functions.
#pragma once

#include "hierface/core/landmark_scheme.hpp"

#include <opencv2/core.hpp>

namespace hf::eval {

// Mean SSIM of the luminance (BT.601 grey) of `b` against `a` (CV_8UC3, the
// same size) over the pixels of `box`: the standard form, an 11-tap Gaussian
// window of σ 1.5, K1 0.01, K2 0.03, L 255, statistics taken with the
// neighbouring pixels outside the box (mirrored at the frame's edge). 1 for
// identical images. NaN when box ∩ frame is empty. Throws
// hf::InvalidArgument for other types or sizes.
double ssim(const cv::Mat& a, const cv::Mat& b, cv::Rect box);

// The upper face: the bounding box of the brows, nose and eyes (landmarks
// 17–47) in `frame`, clipped to it; empty when a point is not finite.
cv::Rect upperFaceBox(const Landmarks& points, cv::Size frame);

}  // namespace hf::eval
