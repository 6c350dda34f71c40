// Picture sharpness of a face region (issue 12, "Measure it first"): the
// variance of the Laplacian of the grey image over a box around a group of
// landmarks. A blur removes the high frequencies the Laplacian responds
// to, so the variance falls with the square of their loss; compared
// synthetic over original on the same box, it says how much of the
// footage's fine detail (teeth, stubble, lip edges) a render keeps.
//
// Thread safety: pure functions.
#pragma once

#include "hierface/core/landmark_scheme.hpp"

#include <opencv2/core.hpp>

namespace hf::eval {

// The regions measured: the mouth (48–67) and the inner face (17–67: brows,
// nose, eyes, mouth — the jaw line and the background behind it left out),
// each box grown by kBoxPad of its width and height on every side.
inline constexpr int kMouthFirst = 48, kMouthLast = 67;
inline constexpr int kInnerFaceFirst = 17, kInnerFaceLast = 67;
inline constexpr double kBoxPad = 0.2;

// Bounding box of points first..last of `p`, grown by pad × its width
// (height) left and right (above and below), rounded outwards and clipped
// to `frame`. Empty when any of those points is not finite or the box
// leaves the frame. Requires 0 <= first <= last < 68 (else
// hf::InvalidArgument).
cv::Rect landmarkBox(const Landmarks& p, int first, int last, double pad, cv::Size frame);

// Variance of the 4-neighbour Laplacian [0 1 0; 1 -4 1; 0 1 0] of `grey`
// (CV_8UC1) over `box`; pixels just outside the box take part as
// neighbours, the frame's own border is replicated. NaN for an empty box.
// Throws hf::InvalidArgument for another type or a box outside the image.
double laplacianVariance(const cv::Mat& grey, const cv::Rect& box);

}  // namespace hf::eval
