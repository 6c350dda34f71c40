// The only part of lib/animation's parameter cleaning that knows the speaker
// model (as keyframe_targets_model.cpp is for keyframes).
#include "hierface/animation/params_cleaner.hpp"
#include "hierface/model/speaker_model.hpp"

namespace hf::animation {

std::vector<ParamsNode> paramsNodes(const model::SpeakerModel& model)
{
    std::vector<ParamsNode> out;
    out.reserve(model.nodes.size());
    for (const auto& n : model.nodes) out.push_back({n.name, n.appearance.standardDeviations()});
    return out;
}

}  // namespace hf::animation
