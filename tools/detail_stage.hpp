// Detail layers on the command line, shared by `hierface detail` (a built
// model, its clips decoded again) and `hierface build` (from its own
// training patches): the node list and the line reporting a layer.
#pragma once

#include "hierface/model/detail_builder.hpp"

#include <string>
#include <vector>

namespace hf::cli {

// The default node list: the mouth every 4th training frame at the
// DetailOptions gain, the face every 8th at gain 1 (docs/method.md §11).
inline constexpr const char* kDefaultDetailNodes = "mouth,face:8:1";

// "NAME[:STRIDE[:GAIN]],..." → one request per item, unset fields from
// `base`. Throws UsageError naming the item that is not of that form or out
// of range, or when the list names no node.
std::vector<model::DetailRequest> parseDetailNodes(const std::string& list, const model::DetailOptions& base);

// One line: the node, the frames stored and skipped, the layer's size.
void printDetailLayer(const std::string& node, const model::DetailLayer& layer, long skipped);

}  // namespace hf::cli
