#include "hierface/audio/feature_stream.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <string>

namespace hf::audio {

namespace {
bool allFinite(const std::vector<float>& v)
{
    return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}
}  // namespace

SpeechModelFile loadSpeechModel(const std::string& path)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw IoError(withPath(path, "no such speech model file."));
    const io::ModelReader reader(path);
    return {std::make_shared<const SpeechModel>(SpeechModel::load(reader)), reader.modelId()};
}

void FeatureStream::frameRate(int& num, int& den) const
{
    const int g = std::gcd(options_.sampleRate, frameShift());
    num = options_.sampleRate / g;
    den = frameShift() / g;
}

FeatureStream::FeatureStream(std::shared_ptr<const SpeechModel> model)
    : FeatureStream(model->mfccOptions(), model->cmnMode(), model->cmnWindowFrames(), model->cvnMode())
{
    model_ = std::move(model);
}

FeatureStream::FeatureStream(const MfccOptions& options, CmnMode cmn, int cmnWindow, CvnMode cvn)
    : options_(options),
      mfcc_(options),
      cmn_(cmn),
      cvn_(cvn),
      lookahead_(options.deltas ? (options.deltaDeltas ? 4 : 2) : 0)
{
    if (cmnWindow < 1)
        throw InvalidArgument("cmn-window must be at least 1 frame, not " + std::to_string(cmnWindow) + ".");
    checkCvnMode(cmn_, cvn_);
    if (cmn_ == CmnMode::Running)
        runningCmn_ = std::make_unique<RunningCmn>(options_.outputDims(), cmnWindow);
    if (cvn_ == CvnMode::Running)
        runningCvn_ = std::make_unique<RunningCvn>(options_.outputDims(), cmnWindow, options_.numFilters);
}

bool FeatureStream::push(const float* window, std::vector<FeatureFrame>& out)
{
    Eigen::VectorXf ceps(options_.numCeps);
    const bool ok = mfcc_.compute(window, ceps.data());
    statics_.push_back(std::move(ceps));
    ++pushed_;
    while (emitted_ + lookahead_ < pushed_) emit(emitted_++, out);
    // Δ of the next frame to emit still needs `lookahead_` frames before it.
    while (firstStatic_ < emitted_ - lookahead_) {
        statics_.pop_front();
        ++firstStatic_;
    }
    return ok;
}

void FeatureStream::emit(long index, std::vector<FeatureFrame>& out)
{
    FeatureFrame f;
    f.index = index;
    if (lookahead_ == 0) {
        const Eigen::VectorXf& c = statics_[index - firstStatic_];
        f.values.assign(c.data(), c.data() + c.size());
    } else {
        // appendDeltas replicates the block's edges; with the block clamped
        // to the frames that exist, those are exactly the stream's edges.
        const long first = std::max(0L, index - lookahead_);
        const long last = std::min(pushed_ - 1, index + lookahead_);
        Eigen::MatrixXf block(last - first + 1, options_.numCeps);
        for (long r = first; r <= last; ++r) block.row(r - first) = statics_[r - firstStatic_].transpose();
        const Eigen::MatrixXf full = audio::appendDeltas(block, options_.deltaDeltas);
        const Eigen::VectorXf row = full.row(index - first).transpose();
        f.values.assign(row.data(), row.data() + row.size());
    }
    deliver(std::move(f), out);
}

void FeatureStream::deliver(FeatureFrame&& f, std::vector<FeatureFrame>& out)
{
    if (cmn_ == CmnMode::Utterance) {
        held_.push_back(std::move(f));
        return;
    }
    // The order of applyNormalisation: the variance sees the raw frame.
    if (runningCvn_) runningCvn_->update(f.values.data());
    if (runningCmn_) runningCmn_->apply(f.values.data());
    if (runningCvn_) runningCvn_->apply(f.values.data());
    finalize(f);
    out.push_back(std::move(f));
}

void FeatureStream::finalize(FeatureFrame& f)
{
    if (model_) {
        std::vector<double> b(size_t(model_->modes()));
        model_->applyFrame(f.values.data(), b.data());
        f.values.assign(b.begin(), b.end());
    }
    f.finite = allFinite(f.values);
}

void FeatureStream::finish(std::vector<FeatureFrame>& out)
{
    while (emitted_ < pushed_) emit(emitted_++, out);
    if (held_.empty()) return;
    using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const int d = options_.outputDims();
    Eigen::MatrixXf all(long(held_.size()), d);
    for (size_t r = 0; r < held_.size(); ++r)
        all.row(long(r)) = Eigen::Map<const RowMajor>(held_[r].values.data(), 1, d);
    audio::applyUtteranceCmn(all);
    if (cvn_ == CvnMode::Utterance) audio::applyUtteranceCvn(all);
    for (size_t r = 0; r < held_.size(); ++r) {
        FeatureFrame& f = held_[r];
        Eigen::Map<RowMajor>(f.values.data(), 1, d) = all.row(long(r));
        finalize(f);
        out.push_back(std::move(f));
    }
    held_.clear();
}

void FeatureStream::reset()
{
    mfcc_.reset();
    if (runningCmn_) runningCmn_->reset();
    if (runningCvn_) runningCvn_->reset();
    statics_.clear();
    held_.clear();
    firstStatic_ = pushed_ = emitted_ = 0;
}

}  // namespace hf::audio
