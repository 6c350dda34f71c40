// Speech → appearance by a feed-forward network over a wide speech context
// (beyond the thesis; docs/method.md §9). The thesis's §11.5 traces its
// late onsets and weak fast consonants to decoding each 20 ms frame on its
// own; the k-NN over ±80 ms already improves on that, and a network that
// sees ±300 ms (`context`, by default 15 frames each side) learns how the
// mouth anticipates and trails the sound, averaging where the speech is
// ambiguous instead of copying single frames.
//
// Training (per utterance: b_m of the model's speech PCA without context,
// c of the speech-driven nodes at 50 Hz):
//  - inputs: b_m with its context (speech_context.hpp), standardised per
//    column with the training mean and s.d.;
//  - targets: c divided by one scale (the mean per-mode s.d.), so the loss
//    is the squared appearance error in c's own metric;
//  - every `validationEvery`-th utterance is held out (sentence-disjoint)
//    for early stopping (stats/mlp.hpp); the network of the best held-out
//    epoch is kept;
//  - `ensemble` networks from different seeds are trained and their
//    outputs averaged, which removes part of each one's own error.
//
// Thread safety: immutable after training/loading; predict() is const and
// reentrant.
#pragma once

#include "hierface/io/model_file_fwd.hpp"
#include "hierface/speech2face/speech_context.hpp"
#include "hierface/speech2face/training_set.hpp"
#include "hierface/stats/mlp.hpp"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace hf::speech2face {

struct MlpRegressionOptions {
    SpeechContext context{15, 1};  // ±300 ms at 50 Hz
    stats::MlpOptions net;
    int validationEvery = 10;  // hold out utterances i ≡ validationEvery−1 (mod validationEvery); 0: none
    int ensemble = 3;          // networks averaged (seeds net.seed, net.seed + 1, ...)
    void validate() const;     // hf::InvalidArgument
};

class MlpRegression {
public:
    // (network index, its epoch)
    using Progress = std::function<void(int, const stats::MlpEpoch&)>;

    // utterances: speech WITHOUT context (the context is added here); rows
    // with non-finite speech or appearance are left out. Throws
    // hf::DataError when no valid frame is left.
    static MlpRegression train(const std::vector<Utterance>& utterances, const MlpRegressionOptions& options,
                               const Progress& progress = {});

    const SpeechContext& context() const { return options_.context; }
    const MlpRegressionOptions& options() const { return options_; }
    int speechDims() const { return static_cast<int>(inputMean_.size()); }  // S·(2K+1)
    int appearanceDims() const { return nets_.front().outputDims(); }
    int networks() const { return static_cast<int>(nets_.size()); }
    int bestEpoch() const { return bestEpoch_; }                // of the first network
    double validationLoss() const { return validationLoss_; }  // of the averaged output, per frame, in scaled c units; NaN without held-out data

    // speech: T × speechDims() (with context, finite). Returns T × d; each
    // row depends only on its own input row.
    Eigen::MatrixXd predict(const Eigen::MatrixXd& speech) const;

    void save(io::ModelWriter& writer, const std::string& group) const;
    static MlpRegression load(const io::ModelReader& reader, const std::string& group);

private:
    MlpRegressionOptions options_;
    Eigen::RowVectorXf inputMean_, inputInvSd_;
    float outputScale_ = 1.0f;
    std::vector<stats::Mlp> nets_;
    int bestEpoch_ = 0;
    double validationLoss_ = 0.0;
};

}  // namespace hf::speech2face
