// Low-pass filtering of a masked texture before it is drawn smaller than its
// own frame (internal to lib/render): sampling a texture at fewer points than
// it has pixels aliases its fine detail (stubble, teeth edges) into noise.
#pragma once

#include <opencv2/core.hpp>

namespace hf::render::detail {

// The Gaussian σ (source pixels) that band-limits a texture drawn at
// `scale` < 1 to the output's Nyquist rate: 0.5 · sqrt(1/scale² − 1), the
// extra blur an output pixel of 1/scale source pixels needs over one of 1
// (0 for scale ≥ 1, and when it would be below 0.25 px: a kernel that
// narrow changes nothing visible, so scales just under 1 cost nothing).
double antialiasSigma(double scale);

// `image` (CV_8UC3) blurred with a Gaussian of `sigmaX` × `sigmaY` inside
// `mask` (CV_8UC1, 255 inside) by normalised convolution: pixels outside the
// mask carry no weight, so the black outside never darkens the face's
// border. A σ of 0 leaves that axis unfiltered. Pixels outside the mask are
// left as they were. `maskF`, `imageF` and `blurredMask` are scratch.
// Requires sigmaX, sigmaY >= 0 and equal sizes.
void lowPassInside(cv::Mat& image, const cv::Mat& mask, double sigmaX, double sigmaY, cv::Mat& maskF, cv::Mat& imageF,
                   cv::Mat& blurredMask);

}  // namespace hf::render::detail
