// Speech → appearance by a feed-forward network over a wide speech context
// (beyond the thesis; docs/method.md §9). The thesis's §11.5 traces its
// late onsets and weak fast consonants to decoding each 20 ms frame on its
// own; the k-NN over ±80 ms already improves on that, and a network that
// sees ±200 ms (`context`, by default 10 frames each side) learns how the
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
//    epoch is kept.
//
// Thread safety: immutable after training/loading; predict() is const and
// reentrant.
#pragma once

#include "hierface/speech2face/speech_context.hpp"
#include "hierface/speech2face/training_set.hpp"
#include "hierface/stats/mlp.hpp"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace hf::io {
class ModelWriter;
class ModelReader;
}  // namespace hf::io

namespace hf::speech2face {

struct MlpRegressionOptions {
    SpeechContext context{10, 1};  // ±200 ms at 50 Hz
    stats::MlpOptions net;
    int validationEvery = 10;  // hold out utterances i ≡ validationEvery−1 (mod validationEvery); 0: none
    void validate() const;     // hf::InvalidArgument
};

class MlpRegression {
public:
    using Progress = std::function<void(const stats::MlpEpoch&)>;

    // utterances: speech WITHOUT context (the context is added here); rows
    // with non-finite speech or appearance are left out. Throws
    // hf::DataError when no valid frame is left.
    static MlpRegression train(const std::vector<Utterance>& utterances, const MlpRegressionOptions& options,
                               const Progress& progress = {});

    const SpeechContext& context() const { return options_.context; }
    const MlpRegressionOptions& options() const { return options_; }
    int speechDims() const { return static_cast<int>(inputMean_.size()); }  // S·(2K+1)
    int appearanceDims() const { return net_.outputDims(); }
    int bestEpoch() const { return bestEpoch_; }
    double validationLoss() const { return validationLoss_; }  // per frame, in scaled c units; NaN without one

    // speech: T × speechDims() (with context, finite). Returns T × d; each
    // row depends only on its own input row.
    Eigen::MatrixXd predict(const Eigen::MatrixXd& speech) const;

    void save(io::ModelWriter& writer, const std::string& group) const;
    static MlpRegression load(const io::ModelReader& reader, const std::string& group);

private:
    MlpRegressionOptions options_;
    Eigen::RowVectorXf inputMean_, inputInvSd_;
    float outputScale_ = 1.0f;
    stats::Mlp net_;
    int bestEpoch_ = 0;
    double validationLoss_ = 0.0;
};

}  // namespace hf::speech2face
