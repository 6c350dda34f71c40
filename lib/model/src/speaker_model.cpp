// The appearance part of a model file: /layout, /corpus, /nodes.
#include "hierface/model/speaker_model.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

#include <filesystem>

#include <sstream>

namespace hf::model {

namespace {

std::string joinLines(const std::vector<std::string>& v)
{
    std::string s;
    for (const auto& x : v) s += x + "\n";
    return s;
}

std::vector<std::string> splitLines(const std::string& s)
{
    std::vector<std::string> out;
    std::istringstream in(s);
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) out.push_back(line);
    return out;
}

}  // namespace

int SpeakerModel::find(const std::string& name) const
{
    for (size_t k = 0; k < nodes.size(); ++k)
        if (nodes[k].name == name) return static_cast<int>(k);
    return -1;
}

const NodeModel& SpeakerModel::node(const std::string& name) const
{
    const int k = find(name);
    if (k < 0) {
        std::string names;
        for (const auto& n : nodes) names += (names.empty() ? "" : ", ") + n.name;
        throw InvalidArgument("the model has no node '" + name + "' (it has " + names + ").");
    }
    return nodes[static_cast<size_t>(k)];
}

void SpeakerModel::save(io::ModelWriter& w) const
{
    w.resetGroup("/layout");
    w.setAttribute("/layout", "text", layoutText);
    w.setAttribute("/layout", "source", layout.source);

    w.resetGroup("/corpus");
    w.setAttribute("/corpus", "clip_ids", joinLines(corpus.clipIds));
    w.writeIntVector("/corpus/clip_frames", corpus.clipFrames);
    w.writeIntVector("/corpus/frame_clip", corpus.frameClip);
    w.writeIntVector("/corpus/frame_index", corpus.frameIndex);
    w.setAttribute("/corpus", "frames_used", corpus.framesUsed);
    w.setAttribute("/corpus", "frames_skipped", corpus.framesSkipped);
    w.setAttribute("/corpus", "width", static_cast<std::int64_t>(corpus.width));
    w.setAttribute("/corpus", "height", static_cast<std::int64_t>(corpus.height));
    w.setAttribute("/corpus", "fps", corpus.fps);

    w.resetGroup("/nodes");
    w.setAttribute("/nodes", "format_version", static_cast<std::int64_t>(kAppearanceFormatVersion));
    w.setAttribute("/nodes", "energy", energy);
    w.setAttribute("/nodes", "sampling", std::string(interpolationName(sampling)));
    std::vector<std::string> order;
    for (const auto& n : nodes) order.push_back(n.name);
    w.setAttribute("/nodes", "order", joinLines(order));
    for (const auto& n : nodes) n.save(w, "/nodes/" + n.name);
}

SpeakerModel SpeakerModel::load(const std::string& path)
{
    const io::ModelReader reader(path);
    return load(reader);
}

std::shared_ptr<const SpeakerModel> loadAppearanceModel(const std::string& path)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw IoError(withPath(path, "no such model file."));
    const io::ModelReader reader(path);
    if (!reader.has("/nodes"))
        throw FormatError(withPath(path, "the model has no appearance part (/nodes); run `hierface build` first."));
    return std::make_shared<const SpeakerModel>(SpeakerModel::load(reader));
}

SpeakerModel SpeakerModel::load(const io::ModelReader& r)
{
    const auto bad = [&](const std::string& what) { return FormatError(withPath(r.path(), what)); };
    if (!r.has("/nodes"))
        throw bad("the model has no appearance part (/nodes); build it with `hierface build`.");
    const std::int64_t version = r.intAttribute("/nodes", "format_version");
    if (version != kAppearanceFormatVersion)
        throw bad("the appearance part has format version " + std::to_string(version) + "; this hierface reads version " +
                  std::to_string(kAppearanceFormatVersion) + ".");
    SpeakerModel m;
    r.require("/layout");
    m.layoutText = r.stringAttribute("/layout", "text");
    try {
        m.layout = texture::parseLayout(m.layoutText, r.path() + ":/layout");
    } catch (const Error& e) {
        throw bad(std::string("its stored layout is invalid: ") + e.what());
    }
    m.layout.source = r.stringAttribute("/layout", "source");
    m.energy = r.doubleAttribute("/nodes", "energy");
    if (r.hasAttribute("/nodes", "sampling")) {
        const std::string sampling = r.stringAttribute("/nodes", "sampling");
        if (!parseInterpolation(sampling, m.sampling))
            throw bad("/nodes has an unknown sampling '" + sampling + "' (bilinear or cubic).");
    }

    r.require("/corpus");
    m.corpus.clipIds = splitLines(r.stringAttribute("/corpus", "clip_ids"));
    m.corpus.clipFrames = r.readIntVector("/corpus/clip_frames");
    m.corpus.frameClip = r.readIntVector("/corpus/frame_clip");
    m.corpus.frameIndex = r.readIntVector("/corpus/frame_index");
    m.corpus.framesUsed = r.intAttribute("/corpus", "frames_used");
    m.corpus.framesSkipped = r.intAttribute("/corpus", "frames_skipped");
    m.corpus.width = static_cast<int>(r.intAttribute("/corpus", "width"));
    m.corpus.height = static_cast<int>(r.intAttribute("/corpus", "height"));
    m.corpus.fps = r.doubleAttribute("/corpus", "fps");
    if (m.corpus.frameClip.size() != static_cast<size_t>(m.corpus.framesUsed) ||
        m.corpus.frameIndex.size() != m.corpus.frameClip.size() ||
        m.corpus.clipFrames.size() != m.corpus.clipIds.size())
        throw bad("its /corpus tables disagree with each other.");
    for (int c : m.corpus.frameClip)
        if (c < 0 || c >= static_cast<int>(m.corpus.clipIds.size())) throw bad("/corpus/frame_clip names a clip that is not listed.");

    const std::vector<std::string> order = splitLines(r.stringAttribute("/nodes", "order"));
    if (order.size() != m.layout.nodes.size()) throw bad("/nodes lists a different number of nodes than its layout.");
    for (size_t k = 0; k < order.size(); ++k) {
        const texture::LayoutNode& ln = m.layout.nodes[k];
        if (order[k] != ln.name) throw bad("/nodes order disagrees with the layout at node " + ln.name + ".");
        NodeModel n = NodeModel::load(r, "/nodes/" + ln.name);
        n.parent = ln.parent;
        n.children = ln.children;
        if (!n.lut.empty() && n.lut.rows() != m.corpus.framesUsed)
            throw bad("node " + ln.name + "'s colour table has " + std::to_string(n.lut.rows()) + " rows for " +
                      std::to_string(m.corpus.framesUsed) + " training frames.");
        m.nodes.push_back(std::move(n));
    }
    return m;
}

}  // namespace hf::model
