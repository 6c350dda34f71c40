// How well footage's face fits a model's node (the warning of `hierface
// redub` for footage of another person or under other light): the frame's
// normalised shape-free luminance minus its projection on the node's
// grey-level PCA, squared, over the variance the model's own PCA leaves out
// of its training frames. About 1 for the model's training footage.
//
// Thread safety: free functions; reentrant (the model is only read).
#pragma once

#include "hierface/core/frame_source.hpp"
#include "hierface/core/landmark_scheme.hpp"
#include "hierface/model/node_model.hpp"

#include <vector>

namespace hf::eval {

// Above this ratio the face fits the model badly (chosen on GRID s1,
// docs/tutorial.md "Re-dubbing").
constexpr double kBadFitRatio = 4.0;

// The ratio for one frame and its 68 landmarks, read as the model's
// training frames were (`sampling`): +inf when the frame is nothing like
// the model (its analysis fails), NaN when the model's PCA leaves no
// training residual to compare with.
double fitResidualRatio(const model::NodeModel& node, shape::Interpolation sampling, const cv::Mat& bgr,
                        const Landmarks& landmarks);

// The median ratio over up to `samples` frames spread evenly over the frames
// of `frames` that have a face in `landmarks` (one entry per frame, NaN rows
// without one); NaN without a face or a training residual. Reads `frames`
// only as far as the last sampled frame.
double footageFitRatio(const model::NodeModel& node, shape::Interpolation sampling, FrameSource& frames,
                       const std::vector<Landmarks>& landmarks, int samples = 12);

}  // namespace hf::eval
