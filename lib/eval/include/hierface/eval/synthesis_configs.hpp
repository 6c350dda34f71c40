// The configurations `hierface eval` compares (docs/method.md §13): the
// model's default synthesis, the thesis HMCM, HMCM with Viterbi, nn, the
// MLP with and without the post-filter and SAM when /synth has them, and
// four baselines: the mean mouth (c = 0), another test sentence's real
// trajectory, the opening following loudness and k-NN regression from
// ±80 ms of standardised speech.
//
// Synthesis reaches the protocol through SynthesisMethods, a small
// interface (ModelSynthesis runs a /synth; tests give their own), so the
// list of configurations can be checked without training a model.
//
// Thread safety: ModelSynthesis and SpeechBaselines are immutable after
// construction; the configurations keep references to them (and to the
// methods object), which must outlive the configurations.
#pragma once

#include "hierface/audio/speech_pca.hpp"
#include "hierface/eval/loudness_baseline.hpp"
#include "hierface/eval/synthesis_eval.hpp"
#include "hierface/speech2face/knn_regression.hpp"
#include "hierface/speech2face/speech_context.hpp"
#include "hierface/speech2face/synth_model.hpp"
#include "hierface/speech2face/training_set.hpp"

#include <functional>
#include <optional>
#include <vector>

namespace hf::eval {

// Speech features (T × D at 50 Hz) → c (T × >= d at 50 Hz).
using SynthesisRun = std::function<Eigen::MatrixXd(const Eigen::MatrixXf& features)>;

// What a /synth offers and how to run it.
class SynthesisMethods {
public:
    virtual ~SynthesisMethods() = default;
    virtual speech2face::SynthesisOptions defaults() const = 0;
    virtual bool hasSam() const = 0;
    // Frames each side the MLP's speech context spans; nullopt without an MLP.
    virtual std::optional<int> mlpContextFrames() const = 0;
    // Called once per configuration, before any sentence.
    virtual SynthesisRun make(const speech2face::SynthesisOptions& options) const = 0;
};

// A /synth and its /speech (both must outlive it): make() builds one
// speech2face::Synthesiser per configuration (method nn standardises its
// whole candidate table when it is made).
class ModelSynthesis : public SynthesisMethods {
public:
    ModelSynthesis(const speech2face::SynthModel& synth, const audio::SpeechModel& speech) : synth_(synth), speech_(speech) {}
    speech2face::SynthesisOptions defaults() const override { return synth_.defaults; }
    bool hasSam() const override { return synth_.sam.has_value(); }
    std::optional<int> mlpContextFrames() const override;
    SynthesisRun make(const speech2face::SynthesisOptions& options) const override;

private:
    const speech2face::SynthModel& synth_;
    const audio::SpeechModel& speech_;
};

// The two baselines that learn from the training sentences.
class SpeechBaselines {
public:
    static constexpr speech2face::SpeechContext kKnnContext{4, 1};  // ±80 ms at 50 Hz

    // train: one utterance per training sentence (b_m without context, the
    // speech-driven nodes' c at 50 Hz, NaN rows invalid), trainFeatures: the
    // same sentences' features (column 0: log energy). The first d columns
    // of c are learnt (the first speech-driven node's modes), openMode
    // follows loudness (openingMode). Requires equal counts (else
    // hf::InvalidArgument); throws what KnnRegression and LoudnessBaseline
    // throw (too few frames, a mode outside d).
    SpeechBaselines(const std::vector<speech2face::Utterance>& train, const std::vector<Eigen::MatrixXf>& trainFeatures,
                    int d, int openMode, int knnNeighbours);

    // T × d at 50 Hz from a sentence's b_m (T × modes, finite).
    Eigen::MatrixXd knn(const Eigen::MatrixXd& speech) const;
    // T × d at 50 Hz from a sentence's features.
    Eigen::MatrixXd loudness(const Eigen::MatrixXf& features) const;
    const LoudnessBaseline& loudnessModel() const { return loudness_; }

private:
    speech2face::KnnRegression knn_;
    LoudnessBaseline loudness_;
};

// The node's measured mouth-opening mode (model::Feature::MouthOpen), 0
// without one.
int openingMode(const model::NodeModel& node);

// Every configuration, in the order the report lists them: default,
// hmcm-thesis, hmcm-viterbi, nn, [mlp, mlp-raw], [sam], mean,
// [other-sentence: with two or more sentences], loudness, knn. d: the
// node's modes; synthesised 50 Hz trajectories (`rate` Hz) are cut to d
// columns and sampled at the video frames (`fps`) by sampleAtVideoFrames.
// `sentences` is only asked for its size.
std::vector<Configuration> standardConfigurations(const SynthesisMethods& methods, const SpeechBaselines& baselines,
                                                  const std::vector<EvalSentence>& sentences, int d, double rate, double fps);

}  // namespace hf::eval
