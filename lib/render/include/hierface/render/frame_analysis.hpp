// A footage frame analysed for re-rendering its own face (`hierface
// resynth`, docs/method.md §11): brought to the model's scale
// (footage_scale.hpp), every node's c at the frame's landmarks, then the
// reconstructor's colour choice for those parameters.
//
// Thread safety: as Reconstructor (chooseColours keeps search hints): one
// thread per reconstructor.
#pragma once

#include "hierface/core/landmark_scheme.hpp"
#include "hierface/render/reconstructor.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace hf::render {

struct FrameAnalysisOptions {
    bool meanFace = false;        // every node's c left empty (c = 0): the baseline to beat
    bool ownPhotometric = false;  // colours carry the frame's own α, β instead of the LUT row's
};

struct FrameAnalysis {
    std::vector<Eigen::VectorXd> c;   // per node of recon.model() (empty with meanFace)
    std::vector<NodeColour> colours;  // per node
};

// `scale`: the face's size in the footage over the model's (pasteScale).
// Requires a BGR frame with finite landmarks (a frame with a face). Throws
// hf::DataError when a node finds the frame unlike the model
// (NodeModel::analyse).
FrameAnalysis analyseFrame(Reconstructor& recon, const cv::Mat& bgr, const Landmarks& points, double scale,
                           const FrameAnalysisOptions& options = {});

}  // namespace hf::render
