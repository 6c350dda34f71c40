// Speech → appearance parameters for whole utterances (offline decoding):
// the model's speech PCA, the speech context, SAM or HMCM, then the
// post-filter. Long input is cut at silences into segments of at most
// `maxSegmentFrames` (each decoded on its own), so memory stays bounded
// however long the speech is.
//
// Thread safety: a Synthesiser is immutable; synthesise() is const and
// reentrant.
#pragma once

#include "hierface/audio/speech_pca.hpp"
#include "hierface/speech2face/knn_regression.hpp"
#include "hierface/speech2face/synth_model.hpp"

#include <Eigen/Core>

#include <memory>
#include <vector>

namespace hf::speech2face {

struct Segment {
    int begin = 0, end = 0;  // frames [begin, end)
};

// Cuts T frames into segments of at most maxFrames, each cut placed in the
// quietest 20 ms frame (lowest `energy`) of the last quarter of the span,
// where a pause is most likely. energy: T values (e.g. c0); maxFrames >= 8.
std::vector<Segment> segmentAtSilences(const Eigen::VectorXd& energy, int maxFrames);

class Synthesiser {
    friend class FixedLagDecoder;  // the same stages, frame by frame

public:
    // Keeps references: both must outlive the Synthesiser. Throws
    // hf::InvalidArgument when `options` asks for a method the model lacks.
    Synthesiser(const SynthModel& model, const audio::SpeechModel& speech, SynthesisOptions options);

    const SynthesisOptions& options() const { return options_; }
    const SynthModel& model() const { return model_; }
    int outputDims() const { return model_.outputDims(); }

    // features: T × D speech features (MFCC after the model's CMN, as from
    // SpeechModel::features or the mfcc element). Non-finite rows (GAP) are
    // replaced by the nearest finite row; all-invalid input gives the mean
    // mouth (c = 0). Returns T × outputDims().
    Eigen::MatrixXd fromFeatures(const Eigen::MatrixXf& features) const;
    // Rows [core.begin, core.end) of `features` decoded as ONE segment (no
    // cut inside it, the post-filter over it alone); the rows around the
    // core serve only as speech context and to fill GAP rows. Decoding an
    // utterance core by core with contextFrames() rows on each side gives
    // exactly fromFeatures' output (StreamingDecoder, streaming_decoder.hpp). Requires
    // 0 <= begin < end <= rows (hf::InvalidArgument). Returns
    // (end − begin) × outputDims().
    Eigen::MatrixXd fromFeatures(const Eigen::MatrixXf& features, Segment core) const;
    // The same for b_m rows (fromSpeechPca's input).
    Eigen::MatrixXd fromSpeechPca(const Eigen::MatrixXd& speech, Segment core) const;
    // Frames each side of a frame that its speech vector includes (the
    // MLP's own context for method mlp, else the model's).
    int contextFrames() const { return context().frames * context().step; }
    // The same from b_m (T × speech-PCA modes); long input is cut at fixed
    // positions (there is no energy to find pauses by).
    Eigen::MatrixXd fromSpeechPca(const Eigen::MatrixXd& speech) const;

    static constexpr int kDefaultMaxSegmentFrames = 1500;  // 30 s at 50 Hz
    int maxSegmentFrames = kDefaultMaxSegmentFrames;

private:
    const SpeechContext& context() const;
    Eigen::MatrixXd decode(const Eigen::MatrixXd& speechWithContext) const;
    // b_m with gaps filled and context added; empty when no row is valid.
    Eigen::MatrixXd speechVectors(const Eigen::MatrixXd& bm) const;
    Eigen::MatrixXd decodeCore(const Eigen::MatrixXd& bm, Segment core) const;
    // b_m of every row, each row computed on its own (SpeechModel::applyFrame).
    Eigen::MatrixXd speechPca(const Eigen::MatrixXf& features) const;
    // b_m with gaps filled, context added, cut where `energy` is lowest.
    Eigen::MatrixXd decodeAll(const Eigen::MatrixXd& bm, const Eigen::VectorXd& energy) const;

    const SynthModel& model_;
    const audio::SpeechModel& speech_;
    SynthesisOptions options_;
    std::shared_ptr<const KnnRegression> nn_;  // method nn
};

}  // namespace hf::speech2face
