// Scores of a synthesised appearance trajectory of one node against the
// truth measured in the real frames (thesis §11; docs/method.md §13), per
// sentence, at the video frames where the real face was found:
//   luminance RMS  √mean over pixels of (α g_s + β − y)², g_s the
//                  synthesised normalised luminance, α, β and y (the
//                  frame's shape-free luminance, 0–255) the real frame's
//   shape RMS      √mean over coordinates of (x_s − x_g)², px, in the
//                  node's model frame (x_g: the real landmarks mapped there
//                  through the inverse of the frame's pose)
//   c, b_x, b_l RMS √mean over modes of the difference of the parameters
//   opening r0/lag the inner-lip gap of the synthesised shape against the
//                  real landmarks' (Pearson r at lag 0; best lag in
//                  ±maxLag, POSITIVE = synthesis late)
// Each RMS is computed per frame and averaged over frames.
//
// Thread safety: pure functions.
#pragma once

#include "hierface/core/landmark_scheme.hpp"
#include "hierface/model/node_model.hpp"

#include <Eigen/Core>

#include <vector>

namespace hf::eval {

struct TruthFrame {
    bool valid = false;          // a face was found and analysed
    model::NodeAnalysis analysis;
    Landmarks landmarks;         // image coordinates
};

struct TrajectoryScores {
    int frames = 0;              // frames scored
    double luminanceRms = 0.0, shapeRmsPx = 0.0;
    double cRms = 0.0, bxRms = 0.0, blRms = 0.0;
    double openingR0 = 0.0;      // NaN when undefined
    int openingLag = 0;
    double openingRLag = 0.0;
    std::vector<double> openingSynth, openingTruth;  // per scored frame, px
    // The synthesised gap in image px (× the real frame's pose scale), as a
    // re-dub shows it: comparable with openingTruth in absolute terms.
    std::vector<double> openingSynthImage;
    std::vector<int> openingFrames;                  // the video frame of each
};

// `synth` holds one row of c per video frame (rows >= truth.size(); extra
// rows ignored; NaN rows are skipped like frames without a face).
// Throws hf::DataError when fewer than 3 frames can be scored.
TrajectoryScores scoreTrajectory(const model::NodeModel& node, const std::vector<TruthFrame>& truth,
                                 const Eigen::MatrixXd& synth, int maxLag = 5);

// A 50 Hz (rate) trajectory sampled at video frame times k / fps by linear
// interpolation (rows: frames; held at the ends).
Eigen::MatrixXd sampleAtVideoFrames(const Eigen::MatrixXd& trajectory, double rate, double fps, int frames);

// The inner-lip gap (px) of a node's model-frame shape; NaN when the node
// lacks the inner-lip points.
double nodeMouthOpening(const model::NodeModel& node, const shape::Shape2d& modelShape);

}  // namespace hf::eval
