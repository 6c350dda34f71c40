#include "hierface/audio/cvn.hpp"
#include "hierface/audio/mfcc.hpp"

#include "hierface/core/enum_names.hpp"
#include "hierface/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hf::audio {

namespace {
constexpr EnumName<CvnMode> kCvnNames[] = {
    {CvnMode::None, "none"}, {CvnMode::Utterance, "utterance"}, {CvnMode::Running, "running"}};
}  // namespace

CvnMode parseCvnMode(const std::string& name)
{
    return parseEnum(kCvnNames, name, "CVN mode");
}

const char* cvnModeName(CvnMode mode)
{
    return enumName(kCvnNames, mode);
}

void checkCvnMode(CmnMode cmn, CvnMode cvn)
{
    if (cvn == CvnMode::None) return;
    const bool same = (cvn == CvnMode::Utterance && cmn == CmnMode::Utterance) ||
                      (cvn == CvnMode::Running && cmn == CmnMode::Running);
    if (!same)
        throw InvalidArgument(std::string("Variance normalisation cvn=") + cvnModeName(cvn) +
                              " needs the mean removed over the same frames (cmn=" + cvnModeName(cvn) + "), not cmn=" +
                              cmnModeName(cmn) + ".");
}

CvnMode cvnLike(CmnMode cmn)
{
    switch (cmn) {
    case CmnMode::None: return CvnMode::None;
    case CmnMode::Utterance: return CvnMode::Utterance;
    case CmnMode::Running: return CvnMode::Running;
    }
    return CvnMode::None;
}

CvnMode resolveCvnMode(const std::string& name, CmnMode cmn)
{
    if (name != "auto" && name != "none" && name != "utterance" && name != "running")
        throw InvalidArgument("Unknown CVN mode '" + name + "'; expected auto, none, utterance or running.");
    const CvnMode cvn = name == "auto" ? cvnLike(cmn) : parseCvnMode(name);
    checkCvnMode(cmn, cvn);
    return cvn;
}

void applyUtteranceCvn(Eigen::MatrixXf& features)
{
    const Eigen::Index d = features.cols();
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(d), sumSq = Eigen::VectorXd::Zero(d);
    long count = 0;
    for (Eigen::Index r = 0; r < features.rows(); ++r) {
        if (!features.row(r).allFinite()) continue;
        const Eigen::VectorXd x = features.row(r).transpose().cast<double>();
        sum += x;
        sumSq += x.cwiseAbs2();
        ++count;
    }
    if (count == 0) return;
    for (Eigen::Index i = 0; i < d; ++i) {
        const double mean = sum(i) / double(count);
        const double sd = std::sqrt(std::max(0.0, sumSq(i) / double(count) - mean * mean));
        if (sd >= RunningCvn::kMinSd) features.col(i) /= float(sd);
    }
}

// ---- RunningCvn::Window ----------------------------------------------------

RunningCvn::Window::Window(int dims, int window) : window_(window)
{
    sum_ = Eigen::VectorXd::Zero(dims);
    sumSq_ = Eigen::VectorXd::Zero(dims);
}

void RunningCvn::Window::push(const Eigen::VectorXd& x)
{
    Eigen::VectorXd slot;
    if (long(history_.size()) == window_) {
        slot = std::move(history_.front());  // reuse the oldest vector's storage
        history_.pop_front();
        sum_ -= slot;
        sumSq_ -= slot.cwiseAbs2();
    }
    slot = x;
    sum_ += slot;
    sumSq_ += slot.cwiseAbs2();
    history_.push_back(std::move(slot));
    // Hours of adding and removing would let rounding drift in (and the
    // difference of squares cancel): re-sum exactly once per window.
    if (++pushesSinceResum_ >= window_) {
        sum_.setZero();
        sumSq_.setZero();
        for (const auto& h : history_) {
            sum_ += h;
            sumSq_ += h.cwiseAbs2();
        }
        pushesSinceResum_ = 0;
    }
}

void RunningCvn::Window::clear()
{
    history_.clear();
    sum_.setZero();
    sumSq_.setZero();
    pushesSinceResum_ = 0;
}

double RunningCvn::Window::sd(int i) const
{
    if (history_.empty()) return 0.0;
    const double n = double(history_.size());
    const double mean = sum_(i) / n;
    return std::sqrt(std::max(0.0, sumSq_(i) / n - mean * mean));
}

// ---- RunningCvn --------------------------------------------------------------

RunningCvn::RunningCvn(int dims, int windowFrames, int numFilters)
    : dims_(dims),
      dbPerC0_(numFilters >= 1 ? 10.0 / std::log(10.0) / std::sqrt(double(numFilters)) : 0.0),
      peak_(-std::numeric_limits<double>::infinity()),
      speech_(std::max(dims, 1), std::max(windowFrames, 1)),
      all_(std::max(dims, 1), std::max(windowFrames, 1))
{
    if (dims < 1) throw InvalidArgument("RunningCvn dims = " + std::to_string(dims) + " must be >= 1.");
    if (windowFrames < 1)
        throw InvalidArgument("RunningCvn windowFrames = " + std::to_string(windowFrames) + " must be >= 1.");
    if (numFilters < 1)
        throw InvalidArgument("RunningCvn numFilters = " + std::to_string(numFilters) + " must be >= 1.");
    scratch_.resize(dims);
}

void RunningCvn::update(const float* raw)
{
    const Eigen::Map<const Eigen::VectorXf> x(raw, dims_);
    if (!x.allFinite()) return;
    scratch_ = x.cast<double>();
    all_.push(scratch_);
    // c0 = Σ ln E_m / √M, so c0 / √M is the mean log energy.
    const double level = dbPerC0_ * scratch_(0);
    peak_ = std::max(level, peak_ - kPeakDecayDb);
    if (level >= peak_ - kGateDb) speech_.push(scratch_);
}

void RunningCvn::apply(float* frame) const
{
    for (int i = 0; i < dims_; ++i) {
        const double sd = std::max(speech_.sd(i), kFloorFraction * all_.sd(i));
        if (sd >= kMinSd) frame[i] = float(double(frame[i]) / sd);
    }
}

void RunningCvn::reset()
{
    speech_.clear();
    all_.clear();
    peak_ = -std::numeric_limits<double>::infinity();
}

}  // namespace hf::audio
