// Pixel kernels of the compositor (internal): the per-triangle background
// warp and the feathered face paste. Both touch only the rectangle they are
// given and never allocate per pixel.
#pragma once

#include "hierface/render/compositor.hpp"
#include "hierface/shape/piecewise_affine.hpp"

#include <opencv2/core.hpp>

namespace hf::render::detail {

// For every pixel of `clip` (inside out) whose centre lies in a triangle of
// `to`, out = src bilinearly sampled (clamped to the border) at the affine
// image of the pixel in the corresponding triangle of `from`.
// Requires: src, out the same size and type (CV_8UC3/4), distinct memory;
// every triangle positive in `to` and `from`; clip inside out.
void warpTriangles(const cv::Mat& src, const WarpShape& from, const WarpShape& to,
                   const shape::Triangulation& triangles, cv::Rect clip, cv::Mat& out);

// The face in blending form: `view` becomes a CV_32FC4 image (R·w, G·w, B·w,
// w), w the feathered weight, covering the alpha bounding box with a
// one-pixel zero border; it is a region of `premultiplied`. `origin` is the
// face-image position of view(0, 0). Returns false (nothing to paste) when
// alpha is 0 everywhere. The scratch Mats (alpha, mask, dist, premultiplied)
// are face-sized and reallocate only when the face size changes.
bool prepareFace(const cv::Mat& faceRgba, int feather, cv::Mat& alpha, cv::Mat& mask, cv::Mat& dist,
                 cv::Mat& premultiplied, cv::Mat& view, cv::Point& origin);

// Blends the prepared face over out: out = P + (1 − w)·out at the face
// position T⁻¹(p) of every pixel p of out, P and w read bilinearly or with
// Catmull-Rom (4 × 4 taps, bilinear within two pixels of the image edge).
// Returns the rectangle of out that was visited.
cv::Rect pasteFace(const cv::Mat& premultiplied, cv::Point origin, const shape::Similarity& faceToOut,
                   ChannelOrder order, shape::Interpolation interpolation, cv::Mat& out);

}  // namespace hf::render::detail
