#include "hierface/animation/blink_schedule.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace hf::animation {

namespace {

void require(bool ok, const char* field, const char* rule)
{
    if (!ok) throw InvalidArgument(std::string("Auto-blink option ") + field + " " + rule + ".");
}

// Uniform in (0, 1]: 53 random bits, never 0 so that log() is finite.
double uniform(std::mt19937_64& rng)
{
    return (double(rng() >> 11) + 1.0) * (1.0 / 9007199254740992.0);
}

}  // namespace

void validate(const AutoBlinkOptions& o)
{
    for (double v : {o.meanInterval, o.sdInterval, o.minInterval, o.start, o.amount, o.onset, o.offset})
        require(std::isfinite(v), "values", "must be finite");
    require(o.onset > 0, "onset", "must be > 0 s");
    require(o.offset > 0, "offset", "must be > 0 s");
    require(o.amount > 0, "amount", "must be > 0 s.d.");
    require(o.start >= 0, "start", "must be >= 0 s");
    require(o.sdInterval > 0, "sd-interval", "must be > 0 s");
    // One blink at a time keeps closure() a single lookup.
    require(o.minInterval >= o.onset + o.offset, "min-interval", "must be at least onset + offset");
    require(o.meanInterval > o.minInterval, "mean-interval", "must exceed min-interval");
}

BlinkSchedule::BlinkSchedule(const AutoBlinkOptions& options) : opt_(options), rng_(options.seed)
{
    validate(opt_);
    const double m = opt_.meanInterval - opt_.minInterval;
    const double v = opt_.sdInterval * opt_.sdInterval;
    sigma_ = std::sqrt(std::log1p(v / (m * m)));
    mu_ = std::log(m) - 0.5 * sigma_ * sigma_;
}

double BlinkSchedule::drawInterval()
{
    // Box–Muller, one normal per pair of uniforms: simple and reproducible.
    const double u1 = uniform(rng_), u2 = uniform(rng_);
    const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    return opt_.minInterval + std::exp(mu_ + sigma_ * z);
}

double BlinkSchedule::start(int k)
{
    if (k < 0) throw InvalidArgument("Blink index " + std::to_string(k) + " is negative.");
    while (int(starts_.size()) <= k)
        starts_.push_back((starts_.empty() ? opt_.start : starts_.back()) + drawInterval());
    return starts_[size_t(k)];
}

void BlinkSchedule::extendPast(double t)
{
    if (starts_.empty()) start(0);
    while (starts_.back() <= t) start(int(starts_.size()));
}

std::vector<double> BlinkSchedule::startsBetween(double from, double to)
{
    if (!std::isfinite(to)) throw InvalidArgument("Blink schedule range end must be finite.");
    extendPast(to);
    const auto b = std::lower_bound(starts_.begin(), starts_.end(), from);
    const auto e = std::lower_bound(starts_.begin(), starts_.end(), to);
    return std::vector<double>(b, e);
}

double BlinkSchedule::closure(double t)
{
    if (!opt_.enabled || !std::isfinite(t)) return 0.0;
    extendPast(t);
    // The last blink starting at or before t is the only one that can be active.
    const auto it = std::upper_bound(starts_.begin(), starts_.end(), t);
    if (it == starts_.begin()) return 0.0;
    const double dt = t - *(it - 1);
    if (dt < opt_.onset) return opt_.amount * dt / opt_.onset;
    if (dt < opt_.onset + opt_.offset) return opt_.amount * (1.0 - (dt - opt_.onset) / opt_.offset);
    return 0.0;
}

}  // namespace hf::animation
