#include "hierface/audio/mfcc.hpp"
#include "hierface/core/enum_names.hpp"
#include "hierface/core/error.hpp"

#include <cmath>
#include <string>

namespace hf::audio {

namespace {

bool allFinite(const float* v, int n)
{
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i]))
            return false;
    return true;
}

}  // namespace

void applyUtteranceCmn(Eigen::MatrixXf& features)
{
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(features.cols());
    long count = 0;
    for (Eigen::Index r = 0; r < features.rows(); ++r) {
        if (!features.row(r).allFinite())
            continue;
        sum += features.row(r).transpose().cast<double>();
        ++count;
    }
    if (count == 0)
        return;
    const Eigen::RowVectorXf mean = (sum / double(count)).transpose().cast<float>();
    features.rowwise() -= mean;
}

RunningCmn::RunningCmn(int dims, int windowFrames) : dims_(dims), window_(windowFrames)
{
    if (dims < 1)
        throw InvalidArgument("RunningCmn dims = " + std::to_string(dims) + " must be >= 1.");
    if (windowFrames < 1)
        throw InvalidArgument("RunningCmn windowFrames = " + std::to_string(windowFrames) +
                              " must be >= 1.");
    sum_ = Eigen::VectorXd::Zero(dims);
}

void RunningCmn::reset()
{
    history_.clear();
    sum_.setZero();
    pushesSinceResum_ = 0;
}

void RunningCmn::apply(float* frame)
{
    Eigen::Map<Eigen::VectorXf> x(frame, dims_);
    if (allFinite(frame, dims_)) {
        Eigen::VectorXd slot;
        if (static_cast<int>(history_.size()) == window_) {
            slot = std::move(history_.front());  // reuse the oldest vector's storage
            history_.pop_front();
            sum_ -= slot;
        } else {
            slot.resize(dims_);
        }
        slot = x.cast<double>();
        sum_ += slot;
        history_.push_back(std::move(slot));
        // Adding and removing frames for hours would let rounding drift in.
        if (++pushesSinceResum_ >= window_) {
            sum_.setZero();
            for (const auto& h : history_)
                sum_ += h;
            pushesSinceResum_ = 0;
        }
    }
    if (history_.empty())
        return;
    x -= (sum_ / double(history_.size())).cast<float>();
}

namespace {
constexpr EnumName<CmnMode> kCmnNames[] = {
    {CmnMode::None, "none"}, {CmnMode::Utterance, "utterance"}, {CmnMode::Running, "running"}};
}  // namespace

CmnMode parseCmnMode(const std::string& name)
{
    return parseEnum(kCmnNames, name, "CMN mode");
}

const char* cmnModeName(CmnMode mode)
{
    return enumName(kCmnNames, mode);
}

void applyCmn(Eigen::MatrixXf& features, CmnMode mode, int windowFrames)
{
    if (mode == CmnMode::Utterance) {
        applyUtteranceCmn(features);
    } else if (mode == CmnMode::Running) {
        RunningCmn running(static_cast<int>(features.cols()), windowFrames);
        Eigen::VectorXf row(features.cols());
        for (Eigen::Index r = 0; r < features.rows(); ++r) {
            row = features.row(r).transpose();
            running.apply(row.data());
            features.row(r) = row.transpose();
        }
    }
}

void applyNormalisation(Eigen::MatrixXf& features, CmnMode cmn, CvnMode cvn, int windowFrames, int numFilters)
{
    checkCvnMode(cmn, cvn);
    if (cvn == CvnMode::None) {
        applyCmn(features, cmn, windowFrames);
    } else if (cvn == CvnMode::Utterance) {
        applyUtteranceCmn(features);
        applyUtteranceCvn(features);
    } else {
        const int d = static_cast<int>(features.cols());
        RunningCmn mean(d, windowFrames);
        RunningCvn variance(d, windowFrames, numFilters);
        Eigen::VectorXf row(d);
        for (Eigen::Index r = 0; r < features.rows(); ++r) {
            row = features.row(r).transpose();
            variance.update(row.data());
            mean.apply(row.data());
            variance.apply(row.data());
            features.row(r) = row.transpose();
        }
    }
}

Eigen::MatrixXf speechFeatures(const std::vector<float>& samples, const MfccOptions& options, CmnMode cmn,
                               int cmnWindowFrames, CvnMode cvn)
{
    Mfcc mfcc(options);
    Eigen::MatrixXf f = mfcc.computeAll(samples);
    applyNormalisation(f, cmn, cvn, cmnWindowFrames, options.numFilters);
    return f;
}

}  // namespace hf::audio
