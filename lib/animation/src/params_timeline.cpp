#include "hierface/animation/params_timeline.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <string>

namespace hf::animation {

namespace {

void requirePositiveRate(int fpsN, int fpsD)
{
    if (fpsN <= 0 || fpsD <= 0)
        throw InvalidArgument("The output frame rate " + std::to_string(fpsN) + "/" + std::to_string(fpsD) +
                              " is not a positive fraction.");
}

}  // namespace

void ParamsTimeline::setRate(int fpsN, int fpsD)
{
    requirePositiveRate(fpsN, fpsD);
    fpsN_ = fpsN;
    fpsD_ = fpsD;
    reset(start_, stop_);
}

void ParamsTimeline::changeRate(int fpsN, int fpsD)
{
    requirePositiveRate(fpsN, fpsD);
    start_ = frameTime(k_);
    k_ = 0;
    fpsN_ = fpsN;
    fpsD_ = fpsD;
}

void ParamsTimeline::reset(std::uint64_t start, std::uint64_t stop)
{
    start_ = start;
    stop_ = stop;
    k_ = 0;
    clearFrames();
}

void ParamsTimeline::clearFrames()
{
    hasPrev_ = hasLast_ = false;
}

std::uint64_t ParamsTimeline::frameTime(std::int64_t k) const
{
    // Exact floor(k · 1e9 · D / N): k · 1e9 · D overflows 64 bits after
    // ≈ 1.8·10⁷ frames at D = 1001 (≈ 170 hours at 30000/1001).
    const unsigned __int128 num = static_cast<unsigned __int128>(static_cast<std::uint64_t>(k)) * 1000000000u *
                                  static_cast<unsigned>(fpsD_);
    return start_ + static_cast<std::uint64_t>(num / static_cast<unsigned>(fpsN_));
}

std::int64_t ParamsTimeline::firstFrameAtOrAfter(std::uint64_t t) const
{
    if (t <= start_) return k_;
    const unsigned __int128 num = static_cast<unsigned __int128>(t - start_) * static_cast<unsigned>(fpsN_);
    auto k = static_cast<std::int64_t>(num / (static_cast<unsigned __int128>(1000000000u) * static_cast<unsigned>(fpsD_)));
    while (frameTime(k) < t) ++k;  // frameTime rounds down: settle on the exact boundary
    while (k > 0 && frameTime(k - 1) >= t) --k;
    return std::max(k, k_);
}

bool ParamsTimeline::push(std::uint64_t pts, std::uint64_t duration, const Eigen::VectorXf& values)
{
    if (hasLast_ && pts < lastPts_) return false;
    if (hasLast_ && pts == lastPts_) {
        last_ = values;
    } else {
        if (hasLast_) {
            prev_.swap(last_);  // reuses both buffers: no allocation per frame
            prevPts_ = lastPts_;
            hasPrev_ = true;
        }
        if (!hasLast_) k_ = firstFrameAtOrAfter(pts);
        last_ = values;
        lastPts_ = pts;
        hasLast_ = true;
    }
    lastEnd_ = pts + duration;
    return true;
}

bool ParamsTimeline::next(bool draining, OutputFrame& frame, Eigen::VectorXf& values)
{
    if (!hasLast_) return false;
    const std::uint64_t t = frameTime(k_);
    if (t >= stop_) return false;
    if (draining ? (t > lastPts_ && t >= lastEnd_) : t > lastPts_) return false;
    if (!hasPrev_ || t >= lastPts_) {
        values = last_;
    } else if (t <= prevPts_) {
        values = prev_;
    } else {
        // Interpolate in double: the weights of long streams (ns) lose
        // nothing, and w only reaches the ends exactly at the anchors.
        const double w = double(t - prevPts_) / double(lastPts_ - prevPts_);
        values = (prev_.cast<double>() + w * (last_.cast<double>() - prev_.cast<double>())).cast<float>();
    }
    frame.index = k_;
    frame.pts = t;
    frame.duration = frameTime(k_ + 1) - t;
    ++k_;
    return true;
}

}  // namespace hf::animation
