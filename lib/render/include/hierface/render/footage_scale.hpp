// Footage at another size than the model's training clips (issue 12): the
// appearance analysis takes the landmarks' shape parameters without a scale
// (the PDM's pose is rotation and translation, as the thesis's), so a smaller
// face reads as a different, narrower shape, and it samples one footage pixel
// per model pixel (bilinear, no prefilter), so a larger face aliases its fine
// texture. Bringing the frame to the model's scale first (area averaging when
// reducing, bicubic when enlarging) keeps the analysis what it is on
// training-sized footage; rendering back at the footage's size is
// Reconstructor::setRenderScale's job.
//
// Thread safety: pure function.
#pragma once

#include "hierface/core/landmark_scheme.hpp"

#include <opencv2/core.hpp>

namespace hf::render {

// Footage whose face is within this fraction of the model's size is analysed
// as it is: the PDM's own size variation covers it.
constexpr double kAnalyseAsIsWithin = 0.1;

// `frame` and its `points` at 1/scale of their size when |scale − 1| >
// kAnalyseAsIsWithin (points mapped pixel centre to pixel centre), else
// `frame` itself (shared, not copied) and `points`. `scale` is the face's
// size in the footage over its size in the model (render::pasteScale of the
// model's mean face). Requires a non-empty frame and a finite scale > 0
// (else hf::InvalidArgument).
void toModelScale(const cv::Mat& frame, const Landmarks& points, double scale, cv::Mat& outFrame, Landmarks& outPoints);

}  // namespace hf::render
