// Frame-by-frame feature pipeline behind the `mfcc` element: static MFCC
// of each analysis window, Δ/ΔΔ with a lookahead of 2 (4) frames, then
// CMN and CVN (none, running, or utterance = held until finish()), then optionally
// the speech PCA of a model (b_m per frame). Plain C++ (no
// GStreamer) so that the element stays a thin adapter; all maths is the
// library's (hf::Mfcc, appendDeltas, RunningCmn/RunningCvn, applyUtteranceCmn/Cvn).
//
// Contract: feeding consecutive windows one hop apart and then finish()
// yields exactly the rows of Mfcc::computeAll (+ applyNormalisation) on the same samples,
// or of model.apply(model.features(samples)) with a model.
//
// Thread safety: one object per stream; not thread-safe.
#pragma once

#include "hierface/audio/mfcc.hpp"
#include "hierface/audio/speech_pca.hpp"

#include <Eigen/Core>
#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace hf::audio {

struct FeatureFrame {
    long index = 0;            // frame number since the last reset()
    std::vector<float> values;  // dims() values
    bool finite = true;         // false: some value is NaN/Inf
};

// A speech model read from a .hface file, with the file's model id.
struct SpeechModelFile {
    std::shared_ptr<const SpeechModel> model;
    std::string modelId;
};
// Throws hf::IoError when `path` does not exist or cannot be opened and
// hf::FormatError when it holds no valid speech model.
SpeechModelFile loadSpeechModel(const std::string& path);

class FeatureStream {
public:
    // Throws hf::InvalidArgument for bad options, cmnWindow < 1 (the window
    // of running CMN and CVN) or a CVN mode checkCvnMode refuses.
    FeatureStream(const MfccOptions& options, CmnMode cmn, int cmnWindow, CvnMode cvn = CvnMode::None);
    // Speech-PCA output: options, CMN, CVN and window are the model's.
    explicit FeatureStream(std::shared_ptr<const SpeechModel> model);

    bool speechPca() const { return model_ != nullptr; }
    // Frames per second as a reduced fraction sampleRate / frameShift.
    void frameRate(int& num, int& den) const;

    // Values per output frame: MFCC dims, or the model's modes.
    int dims() const { return model_ ? model_->modes() : options_.outputDims(); }
    const MfccOptions& options() const { return options_; }
    CmnMode cmn() const { return cmn_; }
    CvnMode cvn() const { return cvn_; }
    int frameLength() const { return options_.frameLength(); }
    int frameShift() const { return options_.frameShift(); }
    // Frames a window waits for before it is emitted (Δ lookahead);
    // utterance CMN additionally holds everything until finish().
    int lookahead() const { return lookahead_; }

    // `window` holds frameLength() samples starting one hop after the
    // previous window. Appends the frames that became ready to `out`.
    // Returns false when the window held NaN/Inf samples.
    bool push(const float* window, std::vector<FeatureFrame>& out);
    // End of the stream: appends every frame still held.
    void finish(std::vector<FeatureFrame>& out);
    // Forgets everything (new stream; frame numbers restart at 0).
    void reset();

private:
    void emit(long index, std::vector<FeatureFrame>& out);
    void deliver(FeatureFrame&& frame, std::vector<FeatureFrame>& out);
    void finalize(FeatureFrame& frame);  // speech PCA, finiteness

    std::shared_ptr<const SpeechModel> model_;
    MfccOptions options_;
    Mfcc mfcc_;
    CmnMode cmn_;
    CvnMode cvn_;
    std::unique_ptr<RunningCmn> runningCmn_;
    std::unique_ptr<RunningCvn> runningCvn_;
    int lookahead_;                       // 0, 2 (Δ) or 4 (Δ+ΔΔ)
    std::deque<Eigen::VectorXf> statics_;  // static cepstra of frames [firstStatic_, pushed_)
    long firstStatic_ = 0;
    long pushed_ = 0;                      // windows pushed since reset
    long emitted_ = 0;                     // next frame index to emit
    std::vector<FeatureFrame> held_;       // utterance CMN only
};

}  // namespace hf::audio
