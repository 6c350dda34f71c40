#include "hierface/animation/keyframe_presets.hpp"

#include "hierface/core/error.hpp"

#include <cmath>

namespace hf::animation {

namespace {

struct PresetInfo {
    Preset preset;
    const char* name;
    std::vector<std::string> nodes;
    model::Feature feature;
    int direction;
    double amount, onset, hold, offset;
    bool holds;  // takes a duration
};

// Onset/offset from thesis §10.1 (25 fps frames): blink 3/7, brow 6/10.
constexpr double kBlinkOn = 3 / 25.0, kBlinkOff = 7 / 25.0;
constexpr double kBrowOn = 6 / 25.0, kBrowOff = 10 / 25.0;

const std::vector<PresetInfo>& table()
{
    using model::Feature;
    static const std::vector<PresetInfo> t = {
        {Preset::Blink, "blink", {"eye_l", "eye_r"}, Feature::EyeOpen, -1, 3.0, kBlinkOn, 0.0, kBlinkOff, false},
        {Preset::WinkLeft, "wink-left", {"eye_l"}, Feature::EyeOpen, -1, 3.0, kBlinkOn, 0.0, kBlinkOff, false},
        {Preset::WinkRight, "wink-right", {"eye_r"}, Feature::EyeOpen, -1, 3.0, kBlinkOn, 0.0, kBlinkOff, false},
        // The thesis holds both eyes closed for 10 frames (§10.2.1).
        {Preset::EyesClosed, "eyes-closed", {"eye_l", "eye_r"}, Feature::EyeOpen, -1, 3.0, kBlinkOn, 10 / 25.0, kBlinkOff, true},
        // 2.5 s.d.: the thesis's "relaxed and natural" raise (§10.1).
        {Preset::BrowRaise, "brow-raise", {"brow_l", "brow_r"}, Feature::BrowRaise, +1, 2.5, kBrowOn, 1.0, kBrowOff, true},
        {Preset::BrowLower, "brow-lower", {"brow_l", "brow_r"}, Feature::BrowRaise, -1, 2.5, kBrowOn, 1.0, kBrowOff, true},
        {Preset::BrowRaiseLeft, "brow-raise-left", {"brow_l"}, Feature::BrowRaise, +1, 2.5, kBrowOn, 1.0, kBrowOff, true},
        {Preset::BrowRaiseRight, "brow-raise-right", {"brow_r"}, Feature::BrowRaise, +1, 2.5, kBrowOn, 1.0, kBrowOff, true},
        {Preset::BrowLowerLeft, "brow-lower-left", {"brow_l"}, Feature::BrowRaise, -1, 2.5, kBrowOn, 1.0, kBrowOff, true},
        {Preset::BrowLowerRight, "brow-lower-right", {"brow_r"}, Feature::BrowRaise, -1, 2.5, kBrowOn, 1.0, kBrowOff, true},
        // Widening follows the brow's onset and offset (§10.1, Fig. 10.6).
        {Preset::EyeWiden, "eye-widen", {"eye_l", "eye_r"}, Feature::EyeOpen, +1, 2.0, kBrowOn, 1.0, kBrowOff, true},
        {Preset::EyeNarrow, "eye-narrow", {"eye_l", "eye_r"}, Feature::EyeOpen, -1, 1.5, kBrowOn, 1.0, kBrowOff, true},
    };
    return t;
}

const PresetInfo& info(Preset p)
{
    for (const auto& i : table())
        if (i.preset == p) return i;
    throw InvalidArgument("Unknown preset value " + std::to_string(int(p)) + ".");
}

// Negative = default; explicit values must be finite and > 0 (>= 0 if zeroOk).
double pick(double given, double fallback, const char* preset, const char* field, bool zeroOk)
{
    if (given < 0 && std::isfinite(given)) return fallback;
    if (!std::isfinite(given) || (given == 0 && !zeroOk))
        throw InvalidArgument(std::string("Preset ") + preset + ": " + field + " must be a positive number.");
    return given;
}

}  // namespace

const char* presetName(Preset p) { return info(p).name; }

std::vector<std::string> presetNames()
{
    std::vector<std::string> names;
    for (const auto& i : table()) names.push_back(i.name);
    return names;
}

Preset parsePreset(const std::string& name)
{
    for (const auto& i : table())
        if (name == i.name) return i.preset;
    std::string list;
    for (const auto& i : table()) list += (list.empty() ? "" : ", ") + std::string(i.name);
    throw InvalidArgument("Unknown preset \"" + name + "\" (expected one of " + list + ").");
}

PresetShape presetShape(const PresetEvent& e)
{
    const PresetInfo& i = info(e.preset);
    if (!std::isfinite(e.time) || e.time < 0)
        throw InvalidArgument(std::string("Preset ") + i.name + ": time must be a non-negative number of seconds.");
    if (!i.holds && e.duration > 0)
        throw InvalidArgument(std::string("Preset ") + i.name + " takes no duration (use eyes-closed to hold the eyes shut).");
    PresetShape s;
    s.nodes = i.nodes;
    s.feature = i.feature;
    s.direction = i.direction;
    s.amount = pick(e.amount, i.amount, i.name, "amount", false);
    s.onset = pick(e.onset, i.onset, i.name, "onset", false);
    s.offset = pick(e.offset, i.offset, i.name, "offset", false);
    s.hold = i.holds ? pick(e.duration, i.hold, i.name, "duration", true) : 0.0;
    return s;
}

}  // namespace hf::animation
