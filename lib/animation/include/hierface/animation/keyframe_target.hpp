// What a keyframe animation drives (thesis §10; docs/method.md §10): one entry
// per model node, holding only what the animator needs — the node's name,
// the length of its appearance parameters c, each mode's standard deviation
// (the unit of keyframe values) and the meanings found at build time.
// Keeping this small lets keyframes be parsed, validated and evaluated
// without a model file (tests build targets by hand; the element and the
// CLI use targetsFromModel).
//
// Thread safety: value types and free functions; reentrant.
#pragma once

#include "hierface/model/mode_meaning.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace hf::model {
class SpeakerModel;
}

namespace hf::animation {

struct KeyframeTarget {
    std::string name;                       // node name from the layout ("eye_l", "mouth", ...)
    int modes = 0;                          // length of the node's c
    Eigen::VectorXd standardDeviations;     // modes entries, each > 0
    std::vector<model::ModeMeaning> meanings;

    // The meaning of `f` for this node, nullptr when the node has none.
    const model::ModeMeaning* meaning(model::Feature f) const;
};

// One target per node of `model`, in the model's node order, with
// standardDeviations = node.appearance.standardDeviations() and the node's
// meanings. Throws hf::FormatError when a node's meanings point outside its
// modes or a standard deviation is not positive.
std::vector<KeyframeTarget> targetsFromModel(const model::SpeakerModel& model);

// Checks one target (used by the animator on construction). Throws
// hf::InvalidArgument naming the node when modes < 0, the s.d. vector has
// another length or a non-positive/non-finite entry, or a meaning's mode is
// out of range or its sign is not ±1.
void validateTarget(const KeyframeTarget& target);

}  // namespace hf::animation
