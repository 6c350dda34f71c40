#include "model_input.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

#include <filesystem>

namespace hf::cli {

void copyModelFile(const std::string& from, const std::string& to)
{
    std::error_code ec;
    if (std::filesystem::equivalent(from, to, ec)) return;
    const std::string copy = to + ".copy-tmp";
    std::filesystem::copy_file(from, copy, std::filesystem::copy_options::overwrite_existing, ec);
    if (!ec) std::filesystem::rename(copy, to, ec);
    if (ec) {
        std::error_code ignored;
        std::filesystem::remove(copy, ignored);
        throw IoError(withPath(to, "cannot copy the model there: " + ec.message()));
    }
}

std::vector<const model::NodeModel*> selectNodes(const model::SpeakerModel& m, const std::string& name,
                                                 const std::string& path)
{
    std::vector<const model::NodeModel*> nodes;
    if (name.empty()) {
        for (const auto& n : m.nodes) nodes.push_back(&n);
        return nodes;
    }
    const int k = m.find(name);
    if (k < 0) {
        std::string names;
        for (const auto& n : m.nodes) names += (names.empty() ? "" : ", ") + n.name;
        throw InvalidArgument(withPath(path, "no node '" + name + "' in the model (its nodes: " + names + ")."));
    }
    nodes.push_back(&m.nodes[static_cast<size_t>(k)]);
    return nodes;
}

}  // namespace hf::cli
