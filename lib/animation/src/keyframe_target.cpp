#include "hierface/animation/keyframe_target.hpp"

#include "hierface/core/error.hpp"

#include <cmath>

namespace hf::animation {

const model::ModeMeaning* KeyframeTarget::meaning(model::Feature f) const
{
    for (const auto& m : meanings)
        if (m.feature == f) return &m;
    return nullptr;
}

void validateTarget(const KeyframeTarget& t)
{
    const std::string who = "Keyframe target \"" + t.name + "\"";
    if (t.name.empty()) throw InvalidArgument("A keyframe target has an empty node name.");
    if (t.modes < 0) throw InvalidArgument(who + " has a negative mode count.");
    if (t.standardDeviations.size() != t.modes)
        throw InvalidArgument(who + " has " + std::to_string(t.standardDeviations.size()) +
                              " standard deviations for " + std::to_string(t.modes) + " modes.");
    for (int i = 0; i < t.modes; ++i)
        if (!std::isfinite(t.standardDeviations[i]) || t.standardDeviations[i] <= 0)
            throw InvalidArgument(who + " has a non-positive standard deviation for mode " + std::to_string(i) + ".");
    for (const auto& m : t.meanings) {
        if (m.mode < 0 || m.mode >= t.modes)
            throw InvalidArgument(who + " has a mode meaning for mode " + std::to_string(m.mode) + " of " +
                                  std::to_string(t.modes) + ".");
        if (m.sign != 1 && m.sign != -1)
            throw InvalidArgument(who + " has a mode meaning with sign " + std::to_string(m.sign) + " (must be ±1).");
    }
}

}  // namespace hf::animation
