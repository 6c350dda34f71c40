// Draws the synthetic speaker from its landmarks: every visible feature
// (jaw line, brows, eye corners and lids, nostrils, lip contours) is drawn
// through the landmark positions, so a tracker's error against the
// ground-truth landmarks is an honest measure.
#pragma once

#include "hierface/core/landmark_scheme.hpp"
#include "hierface/synthetic/face_model.hpp"

#include <opencv2/core.hpp>

#include <cstdint>

namespace hf::synthetic {

// Colours of one speaker (BGR), drawn from the corpus seed.
struct Appearance {
    cv::Vec3f background, skin, lipUpper, lipLower, hair, brow, iris, sclera, mouth, teeth,
        tongue, shirt, lash;
};

// Slow whole-frame lighting of one frame: out = in * gain * (1 + gradX*u + gradY*v)
// with u, v in [-1, 1] across the frame.
struct FrameLighting {
    double gain = 1.0;
    double gradX = 0.0;
    double gradY = 0.0;
};

struct RenderOptions {
    int width = 360;
    int height = 288;
    double noiseSigma = 2.0;  // Gaussian sensor noise, grey levels
};

// Requires: options.width >= 200, options.height >= 200 (the face layout is
// for 360x288; other sizes keep the face at the same pixel size).
// Thread safety: render() reuses internal buffers, so one renderer per
// thread; distinct renderers are independent.
class FaceRenderer {
public:
    FaceRenderer(const FaceModel& model, std::uint64_t seed, const RenderOptions& options = {});

    // Draws one frame. `pts` are the posed landmarks (FaceModel::shape),
    // `pose` the same pose (it moves the rigid parts: hair, forehead, skin
    // texture); `noiseSeed` selects the frame's sensor noise.
    // Ensures: out is CV_8UC3 BGR, options.height x options.width; the
    // result depends only on the arguments and the constructor's seed.
    void render(const Landmarks& pts, const FacePose& pose, const FrameLighting& light,
                std::uint64_t noiseSeed, cv::Mat& out);
    cv::Mat render(const Landmarks& pts, const FacePose& pose, const FrameLighting& light,
                   std::uint64_t noiseSeed);

    const Appearance& appearance() const { return look_; }
    const RenderOptions& options() const { return opt_; }

private:
    void drawRigidLayers(const Eigen::Matrix<double, 2, 3>& pose, const Landmarks& pts);
    void drawEye(const Landmarks& pts, int base);
    void drawMouth(const Landmarks& pts);
    void drawShading(const Landmarks& pts);
    void finish(const FrameLighting& light, std::uint64_t noiseSeed, cv::Mat& out);

    const FaceModel& model_;
    RenderOptions opt_;
    Appearance look_;
    cv::Mat background_;   // CV_8UC3, static camera so never warped
    cv::Mat texCanon_;     // CV_32FC2: skin modulation, hair modulation (pose zero)
    cv::Mat tex_;          // texCanon_ warped by the current pose
    cv::Mat canvas_;       // CV_8UC3 drawing surface
    cv::Mat shade_;        // CV_32F soft shading, multiplied in as (1 - shade)
    cv::Mat noise_;        // CV_32FC3
    cv::Mat mask_, layer_; // scratch for composited features
    std::vector<cv::Point2d> hairBack_, fringe_, neck_, ears_[2];
};

}  // namespace hf::synthetic
