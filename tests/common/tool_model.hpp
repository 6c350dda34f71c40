// The tool-built test model (test::buildToolModel) opened once per test
// process for the element and pipeline tests: its files, model id, the
// loaded SpeakerModel and the keyframe targets of its nodes.
#pragma once

#include "hierface/animation/keyframe_target.hpp"
#include "hierface/model/speaker_model.hpp"
#include "test_support.hpp"

#include <memory>
#include <string>
#include <vector>

namespace hf::test {

struct LoadedToolModel {
    std::string dir;    // scratch folder: corpus/ (video/, truth/) and the model
    std::string path;   // the .hface file
    std::string error;  // which step failed; the other fields are empty then
    std::string id;     // the model id (params and features caps' model-id)
    std::shared_ptr<const model::SpeakerModel> model;
    std::vector<animation::KeyframeTarget> targets;  // every animated node, model order

    // Requires a node of that name (throws std::out_of_range otherwise).
    const animation::KeyframeTarget& target(const std::string& node) const;
    // The corpus' first clip (corpus/video, sorted) and its truth landmark file.
    std::string clip() const;
    std::string truthFor(const std::string& clipPath) const;
};

// buildToolModel(name, layout, clips) then loaded, once per name in this
// process (the first call's layout and clip count win). Thread safety: call
// from the test thread only.
const LoadedToolModel& loadedToolModel(const std::string& name, const std::string& layout = "model1", int clips = 3);

}  // namespace hf::test

// Fails the test with the reason when the tool model could not be made.
#define HF_REQUIRE_TOOL_MODEL(m) ASSERT_TRUE((m).error.empty()) << (m).error
