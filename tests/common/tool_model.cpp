#include "tool_model.hpp"

#include "hierface/io/model_file.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <stdexcept>

namespace fsys = std::filesystem;

namespace hf::test {

const animation::KeyframeTarget& LoadedToolModel::target(const std::string& node) const
{
    for (const auto& t : targets)
        if (t.name == node) return t;
    throw std::out_of_range("the test model has no node " + node);
}

std::string LoadedToolModel::clip() const
{
    std::vector<std::string> clips;
    for (const auto& e : fsys::directory_iterator(dir + "/corpus/video")) clips.push_back(e.path().string());
    if (clips.empty()) throw std::out_of_range("the test corpus " + dir + "/corpus/video has no clip");
    return *std::min_element(clips.begin(), clips.end());
}

std::string LoadedToolModel::truthFor(const std::string& clipPath) const
{
    return dir + "/corpus/truth/" + fsys::path(clipPath).stem().string() + ".landmarks";
}

const LoadedToolModel& loadedToolModel(const std::string& name, const std::string& layout, int clips)
{
    static std::map<std::string, LoadedToolModel> loaded;
    const auto found = loaded.find(name);
    if (found != loaded.end()) return found->second;
    LoadedToolModel& m = loaded[name];
    const ToolModel built = buildToolModel(name, layout, clips);
    m.dir = built.dir;
    m.error = built.error;
    if (!m.error.empty()) return m;
    try {
        const io::ModelReader reader(built.path);
        m.id = reader.modelId();
        m.model = std::make_shared<const model::SpeakerModel>(model::SpeakerModel::load(reader));
        m.targets = animation::targetsFromModel(*m.model);
        m.path = built.path;
    } catch (const std::exception& e) {
        m.error = "loading " + built.path + " failed: " + e.what();
    }
    return m;
}

}  // namespace hf::test
