#include "hierface/speech2face/fixed_lag_decoder.hpp"

#include "hierface/core/error.hpp"
#include "row_buffer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

namespace hf::speech2face {

LagBudget lagBudget(const Synthesiser& synth, int lookahead)
{
    const SynthesisOptions& o = synth.options();
    LagBudget b;
    b.post = o.postFilter ? 1 : 0;
    if (o.method == Method::Sam) b.median = synth.model().sam->options().medianWidth / 2;
    const int rest = std::max(0, lookahead - b.post - b.median);
    if (o.method == Method::Hmcm) {
        // The searches gain more from lookahead than the HMCM's short
        // context does, but a speech vector with no future at all hears
        // onsets late: a third to the context, up to the context itself.
        b.context = std::min(synth.contextFrames(), rest / 3);
        if (o.hmcm.search == TrellisSearch::Viterbi) {
            b.states = (rest - b.context + 1) / 2;
            b.trellis = rest - b.context - b.states;
        } else {
            b.states = rest - b.context;
        }
    } else {
        b.context = rest;
    }
    return b;
}

int lookaheadFrames(double ms, double framesPerSecond)
{
    if (!(ms >= 0.0) || !(framesPerSecond > 0.0)) throw InvalidArgument("A latency needs ms >= 0 and a positive frame rate.");
    return static_cast<int>(std::floor(ms * framesPerSecond / 1000.0 + 1e-9));
}

FixedLagDecoder::FixedLagDecoder(const Synthesiser& synth, SpeechInput input, int frameDims, int lookahead)
    : synth_(synth), input_(input), dims_(frameDims), lookahead_(lookahead), back_(synth.contextFrames()),
      budget_(lagBudget(synth, lookahead))
{
    const int want = input == SpeechInput::Features ? synth.speech_.featureDims() : synth.speech_.modes();
    if (frameDims != want)
        throw InvalidArgument("The decoder was given frames of " + std::to_string(frameDims) + " values; the model's " +
                              (input == SpeechInput::Features ? "speech features have " : "speech PCA has ") +
                              std::to_string(want) + ".");
    if (lookahead < budget_.median + budget_.post || lookahead > kWholeStream)
        throw InvalidArgument("A lookahead of " + std::to_string(lookahead) + " frames is too short for this method's "
                              "filters (they need " + std::to_string(budget_.median + budget_.post) + ").");
    reset();
}

void FixedLagDecoder::reset()
{
    bm_.clear();
    valid_.clear();
    bmBase_ = pushed_ = 0;
    lastValid_.reset();
    anyValid_ = false;
    stageBase_ = nextVector_ = 0;
    hmcm_.reset();
    if (synth_.options().method == Method::Hmcm)
        hmcm_ = std::make_unique<HmcmDecoder>(*synth_.model_.hmcm, synth_.options().hmcm);
    raw_.resize(0, outputDims());
    rawBase_ = rawEnd_ = medianNext_ = 0;
    post_.reset();
    if (synth_.options().postFilter) post_ = std::make_unique<render::InverseSdFilter>(outputDims());
    out_.clear();
    emitted_ = 0;
}

int FixedLagDecoder::held() const
{
    return static_cast<int>(bm_.size()) + (hmcm_ ? hmcm_->held() : 0) + static_cast<int>(raw_.rows()) +
           (post_ ? post_->held() : 0);
}

void FixedLagDecoder::push(const float* frame)
{
    const audio::SpeechModel& speech = synth_.speech_;
    Eigen::VectorXd bm = Eigen::VectorXd::Constant(speech.modes(), std::nan(""));
    if (frame && input_ == SpeechInput::Features) {
        if (std::all_of(frame, frame + dims_, [](float v) { return std::isfinite(v); })) speech.applyFrame(frame, bm.data());
    } else if (frame) {
        for (int j = 0; j < dims_; ++j) bm(j) = double(frame[j]);
    }
    const bool valid = bm.allFinite();
    anyValid_ = anyValid_ || valid;
    bm_.push_back(std::move(bm));
    valid_.push_back(valid);
    ++pushed_;
    step(false);
}

void FixedLagDecoder::finish() { step(true); }

Eigen::MatrixXd FixedLagDecoder::speechVectors(long end) const
{
    // The input from the oldest frame a new vector's context reaches to the
    // newest: the horizon, where the context is clamped as at an utterance's end.
    const long lo = std::max(bmBase_, nextVector_ - back_), h = pushed_;
    // GAP frames take the nearest valid frame's speech (ties: the later),
    // as Synthesiser does over a whole utterance.
    std::vector<long> at;
    std::vector<const Eigen::VectorXd*> value;
    if (lastValid_) at.push_back(lastValid_->first), value.push_back(&lastValid_->second);
    for (long t = lo; t < h; ++t)
        if (valid_[size_t(t - bmBase_)]) at.push_back(t), value.push_back(&bm_[size_t(t - bmBase_)]);
    Eigen::MatrixXd filled(h - lo, synth_.speech_.modes());
    size_t k = 0;
    for (long t = lo; t < h; ++t) {
        while (k + 1 < at.size() && std::labs(at[k + 1] - t) <= std::labs(at[k] - t)) ++k;
        filled.row(t - lo) = value[k]->transpose();
    }
    return withContext(filled, synth_.context()).middleRows(nextVector_ - lo, end - nextVector_);
}

void FixedLagDecoder::step(bool final)
{
    // Nothing is decided before the first output frame is due: with a
    // lookahead beyond the stream, the whole stream is decoded at once.
    if (!final && pushed_ <= lookahead_) return;
    const long h = pushed_;
    const long due = final ? h : h - lookahead_;
    if (!anyValid_) {
        // No speech yet: the mean mouth, and the stages start after it.
        if (due > emitted_) emit(Eigen::MatrixXd::Zero(due - emitted_, outputDims()));
        stageBase_ = nextVector_ = rawBase_ = rawEnd_ = medianNext_ = emitted_;
    } else {
        const long end = final ? h : std::max(nextVector_, h - budget_.context);
        Eigen::MatrixXd vectors(0, 0);
        if (end > nextVector_) {
            vectors = speechVectors(end);
            nextVector_ = end;
        }
        decodeVectors(vectors, final, h);
    }
    // Input no new vector's context reaches any more.
    while (bmBase_ < nextVector_ - back_) {
        if (valid_.front()) lastValid_.emplace(bmBase_, std::move(bm_.front()));
        bm_.pop_front();
        valid_.pop_front();
        ++bmBase_;
    }
}

void FixedLagDecoder::decodeVectors(const Eigen::MatrixXd& v, bool final, long now)
{
    const SynthesisOptions& o = synth_.options();
    const SynthModel& m = synth_.model_;
    Eigen::MatrixXd raw(0, outputDims());
    if (o.method == Method::Hmcm) {
        if (v.rows() > 0) hmcm_->push(v);
        const long n = hmcm_->pushed();
        long states = n, output = n;
        if (!final) {
            const long stateDue = now - budget_.context - budget_.states - stageBase_;
            states = std::clamp(std::max(stateDue, hmcm_->statesConverged()), hmcm_->statesCommitted(), n);
            output = std::clamp(stateDue - budget_.trellis, hmcm_->committed(), states);
        }
        raw = hmcm_->advance(states, output);
    } else if (v.rows() > 0) {
        raw = o.method == Method::Sam  ? m.sam->synthesiseFrames(v)
              : o.method == Method::Nn ? synth_.nn_->predict(v)
                                       : m.mlp->predict(v);
    }
    addRaw(raw, final);
}

void FixedLagDecoder::addRaw(const Eigen::MatrixXd& raw, bool final)
{
    if (budget_.median == 0) return addSmoothed(raw, final);
    const int half = budget_.median, width = synth_.model_.sam->options().medianWidth;
    raw_.conservativeResize(raw_.rows() + raw.rows(), Eigen::NoChange);
    raw_.bottomRows(raw.rows()) = raw;
    rawEnd_ += raw.rows();
    const long end = final ? rawEnd_ : rawEnd_ - half;
    if (end <= medianNext_) return addSmoothed(Eigen::MatrixXd(0, outputDims()), final);
    // medianFilter over a window holding each row's neighbours (cut where
    // the stream starts and, at its end, where it ends: as offline).
    const long lo = std::max(rawBase_, medianNext_ - half), hi = final ? rawEnd_ : std::min(rawEnd_, end + half);
    const Eigen::MatrixXd smoothed =
        medianFilter(raw_.middleRows(lo - rawBase_, hi - lo), width).middleRows(medianNext_ - lo, end - medianNext_);
    medianNext_ = end;
    const long keep = std::max(rawBase_, medianNext_ - half);
    raw_ = Eigen::MatrixXd(raw_.bottomRows(rawEnd_ - keep));
    rawBase_ = keep;
    addSmoothed(smoothed, final);
}

void FixedLagDecoder::addSmoothed(const Eigen::MatrixXd& rows, bool final)
{
    if (!post_) return emit(rows);
    post_->push(rows);
    if (final) return emit(post_->finish());
    const long upTo = post_->pushed() - 1;  // each row needs the one after it
    if (post_->pushed() >= 3 && upTo > post_->emitted()) emit(post_->emit(upTo));
}

void FixedLagDecoder::emit(const Eigen::MatrixXd& rows)
{
    detail::appendRows(out_, rows);
    emitted_ += rows.rows();
}

Eigen::MatrixXd FixedLagDecoder::take() { return detail::takeRows(out_, outputDims()); }

}  // namespace hf::speech2face
