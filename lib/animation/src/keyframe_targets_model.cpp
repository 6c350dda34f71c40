// The only part of lib/animation's keyframes that knows the speaker model.
#include "hierface/core/error.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/animation/keyframe_target.hpp"

namespace hf::animation {

std::vector<KeyframeTarget> targetsFromModel(const model::SpeakerModel& model)
{
    std::vector<KeyframeTarget> out;
    out.reserve(model.nodes.size());
    for (const auto& node : model.nodes) {
        KeyframeTarget t;
        t.name = node.name;
        t.modes = node.appearance.modes();
        t.standardDeviations = node.appearance.standardDeviations();
        t.meanings = node.meanings;
        try {
            validateTarget(t);
        } catch (const InvalidArgument& e) {
            throw FormatError(std::string("The model's node \"") + node.name + "\" cannot be animated: " + e.what());
        }
        out.push_back(std::move(t));
    }
    return out;
}

}  // namespace hf::animation
