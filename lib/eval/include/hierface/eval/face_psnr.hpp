// Face-region PSNR: how close a composited frame is to the original over the
// pixels the face replaced (`hierface resynth`, the evaluation's baselines),
// so that the background, identical by construction, does not inflate it.
//
// Thread safety: pure functions.
#pragma once

#include "hierface/render/compositor.hpp"

#include <opencv2/core.hpp>

namespace hf::eval {

// The PSNR given to a face reproduced exactly (MSE 0), in dB.
inline constexpr double kMaxPsnrDb = 99.0;

// The pixels the face replaced: the face render's alpha (channel 3 of
// `faceRgba`) moved into a `frame`-sized image by the fit's similarity
// (bilinear, 0 outside), in `mask` (CV_8UC1). `alpha` is scratch, reused
// between frames.
void replacedFaceMask(const cv::Mat& faceRgba, const render::ComposeResult& fit, cv::Size frame, cv::Mat& alpha,
                      cv::Mat& mask);

// PSNR in dB of `b` against `a` (CV_8UC3, the same size) over the pixels
// where `mask` (CV_8UC1, the same size) is ≥ 128, from the mean squared
// error over their three channels; capped at kMaxPsnrDb; NaN when no pixel
// is in the mask. Throws hf::InvalidArgument for other types or sizes.
double maskedPsnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask);

}  // namespace hf::eval
