// The before/after strip of `hierface resynth --strip`: a few frames of
// the original over the same frames resynthesised, cropped to the face.
#pragma once

#include "hierface/core/landmark_scheme.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace hf::cli {

// Original row over resynthesised row (BGR, equal sizes, at least one
// frame), cropped to the box around every finite shape among `shapes`
// (room for the virtual forehead above the brows and a margin around),
// the whole frame when none is finite; white gaps between the pictures.
cv::Mat beforeAfterStrip(const std::vector<cv::Mat>& before, const std::vector<cv::Mat>& after,
                         const std::vector<Landmarks>& shapes);

}  // namespace hf::cli
