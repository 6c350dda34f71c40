#include "hierface/animation/keyframe_player.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace hf::animation {

KeyframePlayer::KeyframePlayer(Keyframes keyframes, const KeyframePlayerOptions& options)
    : kf_(std::move(keyframes)), opt_(options)
{
    if (opt_.rateNum <= 0 || opt_.rateDen <= 0)
        throw InvalidArgument("The keyframe frame rate must be positive, not " + std::to_string(opt_.rateNum) + "/" +
                              std::to_string(opt_.rateDen) + ".");
    if (!std::isfinite(opt_.duration))
        throw InvalidArgument("The keyframe duration must be a finite number of seconds.");
    if (opt_.nodes.empty()) {
        out_ = kf_.animatedTargets();
    } else {
        for (const auto& n : opt_.nodes) {
            const int t = kf_.find(n);
            if (t < 0) {
                std::string list;
                for (const auto& tg : kf_.targets()) list += (list.empty() ? "" : ", ") + tg.name;
                throw InvalidArgument("Output node \"" + n + "\" is not a node of the model (it has " + list + ").");
            }
            if (std::find(out_.begin(), out_.end(), t) != out_.end())
                throw InvalidArgument("Output node \"" + n + "\" is listed twice.");
            out_.push_back(t);
        }
    }
    if (out_.empty())
        throw InvalidArgument("The keyframes animate no node: add keys, presets or auto-blink, or list output nodes.");
    for (int t : out_) dims_ += kf_.targets()[size_t(t)].modes;
    if (dims_ == 0) throw InvalidArgument("The output nodes have no appearance modes.");

    if (opt_.duration >= 0)
        duration_ = opt_.duration;
    else if (kf_.hasKeys() || kf_.blinkTargets().empty())
        duration_ = kf_.lastKeyTime() + 1.0;
    if (duration_ >= 0) {
        // Frames starting before the end; the small tolerance keeps 2.4 s at 50 Hz at 120 frames.
        const double f = duration_ * opt_.rateNum / opt_.rateDen;
        frames_ = std::int64_t(std::ceil(f - 1e-9));
    }
}

std::vector<std::string> KeyframePlayer::outputNames() const
{
    std::vector<std::string> n;
    for (int t : out_) n.push_back(kf_.targets()[size_t(t)].name);
    return n;
}

std::vector<int> KeyframePlayer::outputDims() const
{
    std::vector<int> d;
    for (int t : out_) d.push_back(kf_.targets()[size_t(t)].modes);
    return d;
}

double KeyframePlayer::frameTime(std::int64_t i) const { return double(i) * opt_.rateDen / opt_.rateNum; }

std::int64_t KeyframePlayer::frameAt(double t) const
{
    if (!(t > 0)) return 0;
    return std::int64_t(std::ceil(t * opt_.rateNum / opt_.rateDen - 1e-9));
}

void KeyframePlayer::frame(std::int64_t i, float* out)
{
    if (i < 0 || (frames_ >= 0 && i >= frames_))
        throw InvalidArgument("Keyframe frame " + std::to_string(i) + " is outside the animation (" +
                              std::to_string(frames_) + " frames).");
    kf_.evaluate(frameTime(i), c_);
    for (int t : out_) {
        const Eigen::VectorXd& c = c_[size_t(t)];
        for (Eigen::Index k = 0; k < c.size(); ++k) *out++ = float(c[k]);
    }
}

}  // namespace hf::animation
