#include "detail_stage.hpp"

#include "cli.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/text.hpp"

#include <cstdio>

namespace hf::cli {

std::vector<model::DetailRequest> parseDetailNodes(const std::string& list, const model::DetailOptions& base)
{
    try {
        base.validate();
    } catch (const InvalidArgument& e) {
        throw UsageError(e.what());
    }
    std::vector<model::DetailRequest> specs;
    for (const auto& item : splitCommas(list, EmptyFields::Skip)) {
        // NAME[:STRIDE[:GAIN]]: a larger node can afford fewer frames, and
        // each node is rendered at the strength measured for it.
        model::DetailRequest s;
        s.options = base;
        const auto colon = item.find(':');
        s.node = item.substr(0, colon);
        if (colon != std::string::npos) {
            const auto second = item.find(':', colon + 1);
            try {
                s.options.stride =
                    std::stoi(item.substr(colon + 1, second == std::string::npos ? std::string::npos : second - colon - 1));
                if (second != std::string::npos) s.options.gain = std::stod(item.substr(second + 1));
            } catch (const std::exception&) {
                throw UsageError("--nodes: '" + item + "' is not NAME[:STRIDE[:GAIN]]");
            }
            try {
                s.options.validate();
            } catch (const InvalidArgument& e) {
                throw UsageError("--nodes: '" + item + "': " + e.what());
            }
        }
        specs.push_back(s);
    }
    if (specs.empty()) throw UsageError("--nodes names no node");
    return specs;
}

void printDetailLayer(const std::string& node, const model::DetailLayer& layer, long skipped)
{
    std::printf("detail: node %s: %d training frames stored (%ld skipped as unlike the model), %.1f MB\n", node.c_str(),
                layer.rows(), skipped, layer.rows() * double(layer.pixels()) / 1e6);
}

}  // namespace hf::cli
