#include "hierface/animation/keyframes.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace hf::animation {

namespace {

std::string prefixed(const std::string& origin, const std::string& msg)
{
    return origin.empty() ? msg : origin + ": " + msg;
}

// " (ORIGIN)" or nothing.
std::string at(const std::string& origin) { return origin.empty() ? "" : " (" + origin + ")"; }

std::string fmt(double v)
{
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
}

void insertKey(KeyTrack& track, Key key)
{
    const auto pos = std::upper_bound(track.keys.begin(), track.keys.end(), key.time,
                                      [](double x, const Key& k) { return x < k.time; });
    track.keys.insert(pos, std::move(key));
}

}  // namespace

const char* interpolationName(Interpolation i) { return i == Interpolation::Smooth ? "smooth" : "linear"; }

Interpolation parseInterpolation(const std::string& name)
{
    if (name == "linear") return Interpolation::Linear;
    if (name == "smooth") return Interpolation::Smooth;
    throw InvalidArgument("Unknown interpolation \"" + name + "\" (expected linear or smooth).");
}

double KeyTrack::valueAt(double t) const
{
    if (t <= keys.front().time) return keys.front().value;
    if (t >= keys.back().time) return keys.back().value;
    const auto hi = std::upper_bound(keys.begin(), keys.end(), t, [](double x, const Key& k) { return x < k.time; });
    const Key& b = *hi;
    const Key& a = *(hi - 1);
    double s = (t - a.time) / (b.time - a.time);
    if (interpolation == Interpolation::Smooth) s = s * s * (3.0 - 2.0 * s);
    return a.value + (b.value - a.value) * s;
}

Keyframes::Keyframes(std::vector<KeyframeTarget> targets, KeyframeOptions options)
    : targets_(std::move(targets)), opt_(options)
{
    if (!std::isfinite(opt_.limit) || opt_.limit <= 0)
        throw InvalidArgument("The keyframe limit must be a positive number of s.d., not " + fmt(opt_.limit) + ".");
    for (size_t i = 0; i < targets_.size(); ++i) {
        validateTarget(targets_[i]);
        for (size_t j = 0; j < i; ++j)
            if (targets_[j].name == targets_[i].name)
                throw InvalidArgument("Two keyframe targets are called \"" + targets_[i].name + "\".");
    }
}

int Keyframes::find(const std::string& node) const
{
    for (size_t i = 0; i < targets_.size(); ++i)
        if (targets_[i].name == node) return int(i);
    return -1;
}

void Keyframes::warn(const std::string& origin, const std::string& msg) { warnings_.push_back(prefixed(origin, msg)); }

static std::string nodeList(const std::vector<KeyframeTarget>& targets)
{
    std::string s;
    for (const auto& t : targets) s += (s.empty() ? "" : ", ") + t.name;
    return s.empty() ? "none" : s;
}

int Keyframes::resolveNode(const std::string& node, const std::string& origin, const char* what)
{
    const int t = find(node);
    if (t >= 0) return t;
    const std::string msg = std::string(what) + " needs node \"" + node + "\", which the model does not have (it has " +
                            nodeList(targets_) + ")";
    if (!opt_.ignoreMissingNodes) throw InvalidArgument(prefixed(origin, msg + "."));
    warn(origin, msg + "; ignored.");
    return -1;
}

int Keyframes::trackIndex(int target, int mode) const
{
    for (size_t i = 0; i < tracks_.size(); ++i)
        if (tracks_[i].target == target && tracks_[i].mode == mode) return int(i);
    return -1;
}

KeyTrack& Keyframes::track(int target, int mode)
{
    const int i = trackIndex(target, mode);
    if (i >= 0) return tracks_[size_t(i)];
    KeyTrack t;
    t.target = target;
    t.mode = mode;
    t.interpolation = opt_.interpolation;
    // Keep tracks ordered by (target, mode) so output order never depends on file order.
    const auto pos = std::find_if(tracks_.begin(), tracks_.end(), [&](const KeyTrack& k) {
        return k.target > target || (k.target == target && k.mode > mode);
    });
    const int inserted = int(pos - tracks_.begin());
    for (auto& s : presetSpans_)
        if (s.track >= inserted) ++s.track;
    return *tracks_.insert(pos, std::move(t));
}

void Keyframes::addKey(const std::string& node, int mode, double time, double value, const std::string& origin)
{
    const int t = resolveNode(node, origin, "A key");
    if (t < 0) return;
    const KeyframeTarget& tg = targets_[size_t(t)];
    if (mode < 0 || mode >= tg.modes)
        throw InvalidArgument(prefixed(origin, "Node \"" + node + "\" has modes 0.." + std::to_string(tg.modes - 1) +
                                                   ", not " + std::to_string(mode) + "."));
    if (!std::isfinite(time) || time < 0)
        throw InvalidArgument(prefixed(origin, "Key time " + fmt(time) + " s is not a non-negative number."));
    if (!std::isfinite(value))
        throw InvalidArgument(prefixed(origin, "Key value is not a finite number."));
    const int ti = trackIndex(t, mode);
    if (ti >= 0) {
        for (const auto& k : tracks_[size_t(ti)].keys)
            if (k.time == time)
                throw InvalidArgument(prefixed(origin, "Node \"" + node + "\" mode " + std::to_string(mode) +
                                                           " already has a key at " + fmt(time) + " s" + at(k.origin) + "."));
        for (const auto& sp : presetSpans_)
            if (sp.track == ti && time >= sp.begin && time <= sp.end)
                throw InvalidArgument(prefixed(origin, "Key at " + fmt(time) + " s on " + node + " mode " +
                                                           std::to_string(mode) + " falls inside the preset at " +
                                                           fmt(sp.begin) + ".." + fmt(sp.end) + " s" + at(sp.origin) + "."));
    }
    double v = value;
    if (std::abs(v) > opt_.limit) {
        v = std::copysign(opt_.limit, v);
        warn(origin, "value " + fmt(value) + " s.d. on " + node + " mode " + std::to_string(mode) +
                         " is beyond the limit ±" + fmt(opt_.limit) + " s.d.; clamped to " + fmt(v) + ".");
    }
    insertKey(track(t, mode), Key{time, v, origin});
}

void Keyframes::setInterpolation(const std::string& node, int mode, Interpolation interpolation, const std::string& origin)
{
    const int t = resolveNode(node, origin, "An interpolation setting");
    if (t < 0) return;
    if (mode < 0 || mode >= targets_[size_t(t)].modes)
        throw InvalidArgument(prefixed(origin, "Node \"" + node + "\" has modes 0.." +
                                                   std::to_string(targets_[size_t(t)].modes - 1) + ", not " +
                                                   std::to_string(mode) + "."));
    const int i = trackIndex(t, mode);
    if (i < 0)
        throw InvalidArgument(prefixed(origin, "Node \"" + node + "\" mode " + std::to_string(mode) + " has no keys."));
    tracks_[size_t(i)].interpolation = interpolation;
}

void Keyframes::addPreset(const PresetEvent& event, const std::string& origin)
{
    PresetShape s;
    try {
        s = presetShape(event);
    } catch (const InvalidArgument& e) {
        throw InvalidArgument(prefixed(origin, e.what()));
    }
    const char* name = presetName(event.preset);
    const double amount = std::min(s.amount, opt_.limit);
    if (s.amount > opt_.limit)
        warn(origin, std::string("preset ") + name + " amount " + fmt(s.amount) + " s.d. is beyond the limit ±" +
                         fmt(opt_.limit) + " s.d.; clamped.");
    const double t0 = event.time, t1 = t0 + s.onset, t2 = t1 + s.hold, t3 = t2 + s.offset;
    // Resolve everything first so that a failure leaves the animation unchanged.
    struct Plan {
        int target;
        int mode;
        double peak;
    };
    std::vector<Plan> plans;
    for (const auto& node : s.nodes) {
        const int t = resolveNode(node, origin, (std::string("Preset ") + name).c_str());
        if (t < 0) continue;
        const model::ModeMeaning* m = targets_[size_t(t)].meaning(s.feature);
        if (!m) {
            const std::string msg = std::string("Preset ") + name + " needs node \"" + node + "\" to have a " +
                                    model::featureName(s.feature) + " mode meaning, and it has none";
            if (!opt_.ignoreMissingNodes) throw InvalidArgument(prefixed(origin, msg + "."));
            warn(origin, msg + "; ignored.");
            continue;
        }
        const int ti = trackIndex(t, m->mode);
        const std::string what = std::string("Preset ") + name + " at " + fmt(t0) + ".." + fmt(t3) + " s on " + node +
                                 " mode " + std::to_string(m->mode);
        for (const auto& sp : presetSpans_)
            if (ti >= 0 && sp.track == ti && t0 <= sp.end && t3 >= sp.begin)
                throw InvalidArgument(prefixed(origin, what + " overlaps the preset at " + fmt(sp.begin) + ".." +
                                                           fmt(sp.end) + " s" + at(sp.origin) + "."));
        if (ti >= 0)
            for (const auto& k : tracks_[size_t(ti)].keys)
                if (k.time >= t0 && k.time <= t3)
                    throw InvalidArgument(prefixed(origin, what + " contains the key at " + fmt(k.time) + " s" +
                                                               at(k.origin) + "."));
        plans.push_back({t, m->mode, s.direction * m->sign * amount});
    }
    for (const auto& p : plans) {
        KeyTrack& k = track(p.target, p.mode);
        insertKey(k, {t0, 0.0, origin});
        insertKey(k, {t1, p.peak, origin});
        if (s.hold > 0) insertKey(k, {t2, p.peak, origin});
        insertKey(k, {t3, 0.0, origin});
        presetSpans_.push_back({trackIndex(p.target, p.mode), t0, t3, origin});
    }
}

void Keyframes::setAutoBlink(const AutoBlinkOptions& options, const std::string& origin)
{
    try {
        blink_ = BlinkSchedule(options);
    } catch (const InvalidArgument& e) {
        throw InvalidArgument(prefixed(origin, e.what()));
    }
    blinkTargets_.clear();
    if (!options.enabled) return;
    for (const char* node : {"eye_l", "eye_r"}) {
        const int t = resolveNode(node, origin, "Automatic blinking");
        if (t < 0) continue;
        if (!targets_[size_t(t)].meaning(model::Feature::EyeOpen)) {
            const std::string msg = std::string("Automatic blinking needs node \"") + node +
                                    "\" to have an eye-open mode meaning, and it has none";
            if (!opt_.ignoreMissingNodes) throw InvalidArgument(prefixed(origin, msg + "."));
            warn(origin, msg + "; ignored.");
            continue;
        }
        blinkTargets_.push_back(t);
    }
}

double Keyframes::lastKeyTime() const
{
    double last = 0.0;
    for (const auto& t : tracks_) last = std::max(last, t.keys.back().time);
    return last;
}

std::vector<int> Keyframes::animatedTargets() const
{
    std::vector<int> out = blinkTargets_;
    for (const auto& t : tracks_) out.push_back(t.target);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

double Keyframes::value(int target, int mode, double t)
{
    if (target < 0 || target >= int(targets_.size()) || mode < 0 || mode >= targets_[size_t(target)].modes)
        throw InvalidArgument("Keyframe value requested for target " + std::to_string(target) + " mode " +
                              std::to_string(mode) + ", which does not exist.");
    const int i = trackIndex(target, mode);
    double v = i >= 0 ? tracks_[size_t(i)].valueAt(t) : 0.0;
    if (std::find(blinkTargets_.begin(), blinkTargets_.end(), target) != blinkTargets_.end()) {
        const model::ModeMeaning* m = targets_[size_t(target)].meaning(model::Feature::EyeOpen);
        if (m->mode == mode) {
            // In the closing coordinate u = −sign·v, the blink pulls u towards its
            // closed value A by its progress f, and never opens an eye that is
            // already more closed than A.
            const double closed = std::min(blink_.options().amount, opt_.limit);
            const double f = blink_.closure(t) / blink_.options().amount;
            if (f > 0) {
                const double u = -m->sign * v;
                v = -m->sign * (u + std::max(0.0, closed - u) * f);
            }
        }
    }
    return v;
}

void Keyframes::evaluate(double t, std::vector<Eigen::VectorXd>& c)
{
    c.resize(targets_.size());
    for (size_t i = 0; i < targets_.size(); ++i) {
        const KeyframeTarget& tg = targets_[i];
        if (c[i].size() != tg.modes) c[i].resize(tg.modes);
        c[i].setZero();
    }
    for (const auto& k : tracks_)
        c[size_t(k.target)][k.mode] = value(k.target, k.mode, t) * targets_[size_t(k.target)].standardDeviations[k.mode];
    for (int b : blinkTargets_) {
        const int mode = targets_[size_t(b)].meaning(model::Feature::EyeOpen)->mode;
        c[size_t(b)][mode] = value(b, mode, t) * targets_[size_t(b)].standardDeviations[mode];
    }
}

Eigen::VectorXd Keyframes::evaluate(int target, double t)
{
    if (target < 0 || target >= int(targets_.size()))
        throw InvalidArgument("Keyframe target " + std::to_string(target) + " does not exist.");
    const KeyframeTarget& tg = targets_[size_t(target)];
    Eigen::VectorXd c = Eigen::VectorXd::Zero(tg.modes);
    for (int m = 0; m < tg.modes; ++m)
        if (trackIndex(target, m) >= 0 ||
            std::find(blinkTargets_.begin(), blinkTargets_.end(), target) != blinkTargets_.end())
            c[m] = value(target, m, t) * tg.standardDeviations[m];
    return c;
}

}  // namespace hf::animation
