// The Speech–Appearance Model (thesis §5–§6; docs/method.md §8).
//
// Training, from paired speech s_t and appearance c_t (50 Hz):
//  1. a GMM with `clusters` full-covariance components is fitted to the
//     appearance truncated to `energy` of its variance (c'); every frame
//     goes to the component of least Mahalanobis distance;
//  2. per cluster r: PCA of the joint vectors a = [c; s] of its frames,
//     a = ā_r + A_r b_a with A_r = [A_C; A_M] (keeping `jointEnergy`), and
//     the Gaussian of its speech vectors.
// Synthesis, per frame: the cluster r whose speech Gaussian is nearest
// (Mahalanobis) to s_t; b_a = the least-squares solution of
// A_M b_a = s_t − ā_M,r; c_t = ā_C,r + A_C b_a; then a median filter of
// width `medianWidth` over time.
//
// Thread safety: immutable after training/loading; synthesise() is const
// and reentrant.
#pragma once

#include "hierface/io/model_file_fwd.hpp"
#include "hierface/speech2face/training_set.hpp"
#include "hierface/stats/gaussian.hpp"
#include "hierface/stats/gmm.hpp"
#include "hierface/stats/pca.hpp"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace hf::speech2face {

struct SamOptions {
    int clusters = 120;            // GMM components (thesis: ≈120)
    double energy = 0.65;          // appearance variance the GMM sees (thesis: 65 %)
    double jointEnergy = 0.98;     // variance kept by each cluster's joint PCA
    int restarts = 4;              // EM restarts (thesis: 20; see docs/method.md §8)
    int iterations = 50;           // EM iterations per restart
    double regularisation = 1e-3;  // covariance ridge relative to the data's mean variance
    int medianWidth = 3;           // odd, >= 1 (1: no filter)
    std::uint64_t seed = 1;
    void validate() const;
    // The EM fit of the appearance GMM these options ask for (clusters,
    // iterations, restarts, seed, ridge), as train() and model selection
    // (model_selection.hpp) make it.
    stats::GmmOptions gmmOptions() const;
};

class SamModel {
public:
    using Progress = std::function<void(int restart, int iteration, double logLikelihood)>;

    static SamModel train(const std::vector<Utterance>& utterances, const SamOptions& options,
                          const Progress& progress = {});

    int clusters() const { return static_cast<int>(clusters_.size()); }
    int appearanceDims() const { return appearanceDims_; }  // d
    int speechDims() const { return speechDims_; }          // S
    const SamOptions& options() const { return options_; }

    // speech: T × S (finite). Returns T × d (median-filtered):
    // medianFilter(synthesiseFrames(speech), options().medianWidth).
    Eigen::MatrixXd synthesise(const Eigen::MatrixXd& speech) const;
    // The same before the median filter: each row depends only on its own
    // speech row (so a live decoder filters the rows itself, with a lag of
    // medianWidth / 2 frames).
    Eigen::MatrixXd synthesiseFrames(const Eigen::MatrixXd& speech) const;

    void save(io::ModelWriter& writer, const std::string& group) const;
    static SamModel load(const io::ModelReader& reader, const std::string& group);

private:
    struct Cluster {
        stats::Gaussian speech;        // of the cluster's s
        Eigen::VectorXd jointMean;     // d + S
        Eigen::MatrixXd jointBasis;    // (d + S) × m
        Eigen::MatrixXd speechSolve;   // m × S: pseudo-inverse of A_M (derived)
    };
    void prepare();

    SamOptions options_;
    int appearanceDims_ = 0, speechDims_ = 0;
    std::vector<Cluster> clusters_;
};

// Median of each column over a sliding window of `width` rows (odd; edges
// use the rows available). width 1 returns the input.
Eigen::MatrixXd medianFilter(const Eigen::MatrixXd& trajectory, int width);

}  // namespace hf::speech2face
