#include "hierface/speech2face/streaming_decoder.hpp"

#include "hierface/core/error.hpp"
#include "row_buffer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hf::speech2face {

namespace {

using RowMajorF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

}  // namespace

StreamingDecoder::StreamingDecoder(const Synthesiser& synth, SpeechInput input, int frameDims)
    : synth_(synth), input_(input), dims_(frameDims)
{
    if (frameDims < 1) throw InvalidArgument("Speech frames need at least one value.");
    if (synth.maxSegmentFrames < 8) throw InvalidArgument("Segments must be allowed at least 8 frames.");
}

void StreamingDecoder::reset()
{
    history_.clear();
    held_.clear();
    out_.clear();
    anyValid_ = false;
}

void StreamingDecoder::push(const float* frame)
{
    const size_t at = held_.size();
    held_.resize(at + size_t(dims_), std::numeric_limits<float>::quiet_NaN());
    if (frame) {
        std::copy(frame, frame + dims_, held_.begin() + std::ptrdiff_t(at));
        anyValid_ = anyValid_ || std::all_of(frame, frame + dims_, [](float v) { return std::isfinite(v); });
    }
    const int m = synth_.maxSegmentFrames;
    if (held() <= m) return;
    // Whole-utterance decoding cuts here too (more than m frames follow the
    // last cut); wait until the cut frame's context has arrived.
    const int cut = nextCut();
    if (held() >= cut + synth_.contextFrames()) decodeHead(cut);
}

void StreamingDecoder::finish()
{
    while (held() > synth_.maxSegmentFrames) decodeHead(nextCut());
    if (held() > 0) decodeHead(held());
}

int StreamingDecoder::nextCut() const
{
    const int m = synth_.maxSegmentFrames;
    Eigen::VectorXd energy = Eigen::VectorXd::Zero(m + 1);
    if (input_ == SpeechInput::Features)
        for (int t = 0; t <= m; ++t) energy(t) = double(held_[size_t(t) * size_t(dims_)]);
    return segmentAtSilences(energy, m).front().end;
}

void StreamingDecoder::decodeHead(int cut)
{
    const int h = static_cast<int>(history_.size() / size_t(dims_)), n = held();
    RowMajorF window(h + n, dims_);
    std::copy(history_.begin(), history_.end(), window.data());
    std::copy(held_.begin(), held_.end(), window.data() + history_.size());
    const Segment core{h, h + cut};
    const Eigen::MatrixXd c = input_ == SpeechInput::Features
                                  ? synth_.fromFeatures(Eigen::MatrixXf(window), core)
                                  : synth_.fromSpeechPca(Eigen::MatrixXf(window).cast<double>(), core);
    detail::appendRows(out_, c);
    // The last context frames before the new first held frame.
    const int keep = std::min(synth_.contextFrames(), h + cut);
    history_.assign(window.data() + size_t(h + cut - keep) * size_t(dims_), window.data() + size_t(h + cut) * size_t(dims_));
    held_.erase(held_.begin(), held_.begin() + std::ptrdiff_t(size_t(cut) * size_t(dims_)));
}

Eigen::MatrixXd StreamingDecoder::take() { return detail::takeRows(out_, outputDims()); }

}  // namespace hf::speech2face
