// Fixed-lag decoding of a live stream of speech frames (the hmcmsynth
// element with a latency): output frame t is final, and handed over, once
// input frame t + L has arrived (L = the lookahead in frames), computed
// from the input up to there only; memory stays bounded however long the
// stream runs.
//
// The stages are Synthesiser's, each in fixed-lag form, and the lookahead
// is split between them (LagBudget):
//  - speech vectors (speech_context.hpp): the future context reaches at
//    most `context` frames ahead; beyond, the newest frame is repeated (as
//    at the end of an utterance). GAP frames take the nearest valid frame
//    known.
//  - mlp, nn: each frame from its own speech vector (no further lag).
//  - sam: per frame, then the median filter (medianWidth / 2 frames).
//  - hmcm (HmcmDecoder): the λ_M state of frame t is committed `states`
//    frames after its speech vector (partial traceback; earlier when all
//    surviving paths agree), its candidate `trellis` frames after that
//    (search viterbi; the thesis's choice needs none).
//  - post-filter (render::InverseSdFilter): one frame.
//
// Offline decoding is the same code with the whole utterance as horizon:
// nothing is committed before the first output frame is due (input frame
// L), so with L >= T the output equals Synthesiser::fromFeatures
// (fromSpeechPca for b_m input) of the T frames bit for bit when they make
// one segment (T <= maxSegmentFrames).
//
// Thread safety: one decoder per stream/thread; the Synthesiser it keeps a
// reference to must outlive it.
#pragma once

#include "hierface/render/temporal_filter.hpp"
#include "hierface/speech2face/hmcm.hpp"
#include "hierface/speech2face/streaming_decoder.hpp"
#include "hierface/speech2face/synthesiser.hpp"

#include <Eigen/Core>

#include <deque>
#include <memory>
#include <optional>

namespace hf::speech2face {

// How a lookahead of L frames is shared by the stages (total() == L when
// L >= the fixed lags median + post).
struct LagBudget {
    int context = 0;  // future speech context a speech vector sees
    int states = 0;   // hmcm: λ_M state commit after the speech vector
    int trellis = 0;  // hmcm, search viterbi: candidate commit after the state
    int median = 0;   // sam: medianWidth / 2
    int post = 0;     // post-filter: 1
    int total() const { return context + states + trellis + median + post; }
};
// The split for `synth`'s method: the fixed lags (median, post) first;
// for hmcm a third of the rest (at most the model's context) to the
// future context, the remainder halved between the two searches (all to
// the states with the thesis search); otherwise all to the context.
LagBudget lagBudget(const Synthesiser& synth, int lookaheadFrames);

// Frames of lookahead a latency of `ms` allows at `framesPerSecond`
// (rounded down: the latency is never exceeded).
int lookaheadFrames(double ms, double framesPerSecond);

class FixedLagDecoder : public FrameDecoder {
public:
    // A lookahead no stream reaches: offline decoding of the whole stream.
    static constexpr int kWholeStream = 1 << 29;

    // Requires frameDims >= 1 and lookaheadFrames >= the fixed lags (1 with
    // the post-filter, + medianWidth / 2 for sam), else hf::InvalidArgument.
    FixedLagDecoder(const Synthesiser& synth, SpeechInput input, int frameDims, int lookaheadFrames);

    int frameDims() const { return dims_; }
    int outputDims() const { return synth_.outputDims(); }
    int lookahead() const { return lookahead_; }
    const LagBudget& budget() const { return budget_; }

    // One frame of frameDims() values; nullptr (or non-finite values) = a
    // GAP frame. Output rows may become ready().
    void push(const float* frame) override;
    // The stream ended: every frame's output becomes ready.
    void finish() override;
    // Forgets the stream (a flush or a new stream).
    void reset() override;

    // Rows ready and not taken yet, in input order (ready() × outputDims()).
    int ready() const override { return static_cast<int>(out_.size() / size_t(outputDims())); }
    Eigen::MatrixXd take() override;

    long pushed() const { return pushed_; }
    long emitted() const { return emitted_; }  // rows made ready since reset()
    // Frame rows kept across all stages (input history for the speech
    // context, open decisions, filter windows): bounded by the lookahead
    // and the context, not the stream's length.
    int held() const override;
    bool anyValid() const override { return anyValid_; }

private:
    void step(bool final);
    // Speech vectors of frames [nextVector_, end) from the input known.
    Eigen::MatrixXd speechVectors(long end) const;
    void decodeVectors(const Eigen::MatrixXd& vectors, bool final, long now);
    void addRaw(const Eigen::MatrixXd& raw, bool final);
    void addSmoothed(const Eigen::MatrixXd& rows, bool final);
    void emit(const Eigen::MatrixXd& rows);

    const Synthesiser& synth_;
    SpeechInput input_;
    int dims_, lookahead_, back_;  // back_: past context frames
    LagBudget budget_;

    // Input: b_m of frames [bmBase_, pushed_), validity per frame.
    std::deque<Eigen::VectorXd> bm_;
    std::deque<bool> valid_;
    long bmBase_ = 0, pushed_ = 0;
    std::optional<std::pair<long, Eigen::VectorXd>> lastValid_;  // the newest valid frame before bmBase_
    bool anyValid_ = false;

    // Stages count frames from stageBase_ (frames before it were output as
    // the mean mouth: no valid speech had come yet).
    long stageBase_ = 0, nextVector_ = 0;
    std::unique_ptr<HmcmDecoder> hmcm_;
    Eigen::MatrixXd raw_;       // sam: rows [rawBase_, rawEnd_) before the median filter
    long rawBase_ = 0, rawEnd_ = 0, medianNext_ = 0;
    std::unique_ptr<render::InverseSdFilter> post_;

    std::vector<double> out_;  // row-major rows ready
    long emitted_ = 0;
};

}  // namespace hf::speech2face
