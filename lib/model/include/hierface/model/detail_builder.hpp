// Builds a node's detail layer (detail_layer.hpp) from its training frames:
// the caller decodes the training clips and hands over every frame the
// builder wants (every `stride`-th training frame, so consecutive, nearly
// identical video frames are not stored twice), at its landmarks.
//
// Thread safety: one builder per thread.
#pragma once

#include "hierface/model/detail_layer.hpp"
#include "hierface/model/node_model.hpp"

#include <opencv2/core.hpp>

namespace hf::model {

struct DetailOptions {
    int stride = 4;               // keep training frames 0, stride, 2·stride, ...
    double highPassSigma = 2.0;   // px of the shape-free frame: the residual minus its blur of this σ
    double step = 0.5;            // grey levels per int8 step (±63.5 grey levels representable)
    // Strength the layer is rendered with (DetailLayer::gain). Above 1: the
    // residual is measured before the render's and the encoder's resampling
    // take their share. Chosen on 11 GRID training clips left out of the
    // layer, with cubic sampling and paste (mouth:4): mouth sharpness 0.64
    // without detail, 0.69 at gain 1, 0.75 at 1.5, 0.85 at 2, for −0.08,
    // −0.19 and −0.34 dB of face PSNR and flicker 1.12 / 1.19 / 1.32
    // (docs/method.md §11). 1.5 meets the sharpness target with margin.
    double gain = 1.5;
    void validate() const;        // hf::InvalidArgument when out of range
};

// A detail layer asked for on one node (hierface build --detail, hierface
// detail --nodes).
struct DetailRequest {
    std::string node;
    DetailOptions options;
};

class DetailBuilder {
public:
    // The node must have its training parameters and colour table (a built
    // model). Throws hf::InvalidArgument otherwise.
    DetailBuilder(const NodeModel& node, const DetailOptions& options);

    // Whether training frame j is to be stored.
    bool wants(int trainingFrame) const;
    // Training frame j: its BGR video frame (CV_8UC3) and extended shape.
    // Frames may come in any order; one that does not resemble the node
    // (hf::DataError from its analysis) is skipped and counted.
    void add(int trainingFrame, const cv::Mat& bgr, const shape::Shape2d& extended);
    // The same from the frame's shape-free luminance, already sampled (the
    // model builder's own patches): pixels() values, mask order.
    void addLuminance(int trainingFrame, const Eigen::VectorXf& y);
    long skipped() const { return skipped_; }
    int added() const { return static_cast<int>(rows_.size()); }

    // The layer of the frames added, in frame order.
    DetailLayer finish() const;

private:
    const NodeModel& node_;
    DetailOptions options_;
    std::vector<std::pair<int, Eigen::Matrix<std::int8_t, 1, Eigen::Dynamic>>> rows_;
    long skipped_ = 0;
    cv::Mat maskF_, maskBlur_;  // the mask as float and its blur (normalised convolution)
};

// r − blur(r) inside the mask of `warp`, blur = Gaussian of σ px by
// normalised convolution (only mask pixels contribute), for a shape-free
// vector r. σ = 0 returns r.
Eigen::VectorXf highPass(const shape::PiecewiseAffineWarp& warp, const Eigen::VectorXf& r, double sigma);

}  // namespace hf::model
