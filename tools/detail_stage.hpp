// The detail stage shared by `hierface detail` (a built model, its clips
// decoded again) and `hierface build` (the model it has just trained):
// which nodes get a layer, with which stride and gain, and the pass over the
// training frames that fills them (lib/model detail_builder.hpp).
#pragma once

#include "hierface/core/landmark_scheme.hpp"
#include "hierface/model/detail_builder.hpp"
#include "hierface/model/speaker_model.hpp"

#include <functional>
#include <set>
#include <string>
#include <vector>

namespace hf::cli {

// The default node list: the mouth every 4th training frame at the
// DetailOptions gain, the face every 8th at gain 1 (docs/method.md §11).
inline constexpr const char* kDefaultDetailNodes = "mouth,face:8:1";

struct DetailNodeSpec {
    std::string node;
    model::DetailOptions options;
};

// "NAME[:STRIDE[:GAIN]],..." → one spec per item, unset fields from `base`.
// Throws UsageError naming the item that is not of that form or out of
// range, or when the list names no node.
std::vector<DetailNodeSpec> parseDetailNodes(const std::string& list, const model::DetailOptions& base);

// A training clip's video and its landmarks per frame (non-finite rows:
// no face).
struct DetailClip {
    std::string videoPath;
    std::vector<Landmarks> landmarks;
};

struct DetailResult {
    int node = -1;                 // index in the model's nodes
    model::DetailLayer layer;
    long skipped = 0;              // frames unlike the model, not stored
};

// Decodes every training clip of `m` that holds a frame some spec keeps
// (clips named in `skipClips` store none), through `clip(id)`, and returns
// one layer per spec. Nodes the model lacks are refused (UsageError naming
// the model path `modelName`). Shows progress per clip.
std::vector<DetailResult> buildDetailLayers(const model::SpeakerModel& m, const std::string& modelName,
                                            const std::vector<DetailNodeSpec>& specs,
                                            const std::set<std::string>& skipClips,
                                            const std::function<DetailClip(const std::string& id)>& clip);

// One line: the node, the frames stored and skipped, the layer's size.
void printDetailLayer(const std::string& node, const DetailResult& r);

}  // namespace hf::cli
