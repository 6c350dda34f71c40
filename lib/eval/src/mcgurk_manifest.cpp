// The stimulus manifest and the presentation order (mcgurk.hpp).
#include "hierface/eval/mcgurk.hpp"

#include "json_reader.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"

#include <algorithm>
#include <map>
#include <utility>

namespace hf::eval::mcgurk {

namespace {

using detail::JsonReader;
using Json = nlohmann::ordered_json;

constexpr const char* kManifestFormat = "hierface-mcgurk-manifest";

bool isSize(const std::string& s)
{
    const auto x = s.find('x');
    if (x == std::string::npos || x == 0 || x + 1 == s.size()) return false;
    for (size_t i = 0; i < s.size(); ++i)
        if (i != x && (s[i] < '0' || s[i] > '9')) return false;
    return s[0] != '0' && s[x + 1] != '0';
}

// Files are opened by the page relative to index.html: no way out of the folder.
bool isSafeRelative(const std::string& f)
{
    if (f.empty() || f[0] == '/' || f[0] == '\\' || f.find(':') != std::string::npos) return false;
    std::string::size_type start = 0;
    for (;;) {
        const auto slash = f.find_first_of("/\\", start);
        if (f.substr(start, slash == std::string::npos ? std::string::npos : slash - start) == "..") return false;
        if (slash == std::string::npos) return true;
        start = slash + 1;
    }
}

Json stimulusJson(const Stimulus& s)
{
    Json j;
    j["id"] = s.id;
    j["block"] = toString(s.block);
    if (s.block == Block::McGurk) j["tuple"] = s.tuple;
    j["type"] = toString(s.type);
    j["size"] = s.size;
    j["file"] = s.file;
    j["practice"] = s.practice;
    if (!s.sentence.empty()) j["sentence"] = s.sentence;
    return j;
}

}  // namespace

const char* toString(VideoType t)
{
    return t == VideoType::Real ? "real" : "synthetic";
}

const char* toString(Block b)
{
    return b == Block::McGurk ? "mcgurk" : "turing";
}

Manifest parseManifest(const std::string& text, const std::string& name)
{
    const JsonReader r(text, name);
    r.object("");
    if (r.string("", "format", true) != kManifestFormat)
        throw r.error("/format", std::string("\"format\" must be \"") + kManifestFormat + "\": not a McGurk manifest.");
    if (r.integer("", "version", true, 0, 0, 1000) != 1) throw r.error("/version", "unknown manifest version (this build reads version 1).");
    Manifest m;
    m.title = r.string("", "title", false);
    m.tuples = r.string("", "tuples", false);
    const auto& list = r.array("/stimuli", true);
    std::map<std::string, std::string> seen;  // id -> pointer
    for (size_t i = 0; i < list.size(); ++i) {
        const std::string p = "/stimuli/" + std::to_string(i);
        r.object(p);
        Stimulus s;
        s.id = r.string(p, "id", true);
        if (s.id.empty()) throw r.error(p + "/id", "a stimulus id cannot be empty.");
        if (!seen.emplace(s.id, p).second) throw r.error(p + "/id", "stimulus id \"" + s.id + "\" is used twice.");
        const std::string block = r.string(p, "block", false, "mcgurk");
        if (block == "mcgurk") s.block = Block::McGurk;
        else if (block == "turing") s.block = Block::Turing;
        else throw r.error(p + "/block", "\"block\" must be \"mcgurk\" or \"turing\", found \"" + block + "\".");
        s.tuple = r.string(p, "tuple", s.block == Block::McGurk);
        const std::string type = r.string(p, "type", true);
        if (type == "real") s.type = VideoType::Real;
        else if (type == "synthetic") s.type = VideoType::Synthetic;
        else throw r.error(p + "/type", "\"type\" must be \"real\" or \"synthetic\", found \"" + type + "\".");
        s.size = r.string(p, "size", true);
        if (!isSize(s.size)) throw r.error(p + "/size", "\"size\" must be WIDTHxHEIGHT such as \"72x75\", found \"" + s.size + "\".");
        s.file = r.string(p, "file", true);
        if (!isSafeRelative(s.file))
            throw r.error(p + "/file", "\"file\" must be a path relative to the manifest's folder without \"..\", found \"" + s.file + "\".");
        s.practice = r.boolean(p, "practice", false, false);
        if (s.practice && s.block == Block::Turing) throw r.error(p + "/practice", "the Turing block has no practice clips.");
        s.sentence = r.string(p, "sentence", false);
        m.stimuli.push_back(std::move(s));
    }
    return m;
}

Manifest loadManifest(const std::string& path)
{
    return parseManifest(readTextFile(path), path);
}

void checkManifest(const Manifest& manifest, const TupleTable& table)
{
    int trials = 0;
    for (const Stimulus& s : manifest.stimuli) {
        if (s.block != Block::McGurk) continue;
        const Tuple* t = table.find(s.tuple);
        if (!t) throw DataError("stimulus \"" + s.id + "\" names tuple \"" + s.tuple + "\", which " + table.name + " lacks.");
        if (t->practice != s.practice)
            throw DataError("stimulus \"" + s.id + "\" is a " + (s.practice ? "practice clip" : "trial") + " but tuple \"" + s.tuple +
                            "\" is a " + (t->practice ? "practice" : "trial") + " tuple in " + table.name +
                            " (practice tuples are never used in trials).");
        trials += s.practice ? 0 : 1;
    }
    if (trials == 0) throw DataError("the manifest has no McGurk trial.");
}

std::string manifestJson(const Manifest& m)
{
    Json head;
    head["format"] = kManifestFormat;
    head["version"] = 1;
    head["title"] = m.title;
    head["tuples"] = m.tuples;
    std::string out = "{\n";
    for (const auto& [key, value] : head.items()) out += "  " + Json(key).dump() + ": " + value.dump() + ",\n";
    out += "  \"stimuli\": [";
    for (size_t i = 0; i < m.stimuli.size(); ++i) out += (i ? ",\n    " : "\n    ") + stimulusJson(m.stimuli[i]).dump();
    out += m.stimuli.empty() ? "]\n}\n" : "\n  ]\n}\n";
    return out;
}

std::string manifestScript(const Manifest& m)
{
    const std::string json = manifestJson(m);
    return "// Written with manifest.json: pages opened from file:// cannot fetch() it.\nwindow.HIERFACE_MCGURK_MANIFEST = " +
           json.substr(0, json.size() - 1) + ";\n";
}

std::uint32_t orderSeed(const std::string& participant, const std::string& block)
{
    std::uint32_t h = 2166136261u;
    for (const char c : participant + "/" + block) {
        h ^= static_cast<unsigned char>(c);
        h *= 16777619u;
    }
    return h == 0 ? 0x9e3779b9u : h;
}

std::vector<int> seededOrder(std::uint32_t seed, int n)
{
    std::vector<int> order(size_t(std::max(n, 0)));
    for (int i = 0; i < n; ++i) order[size_t(i)] = i;
    std::uint32_t x = seed == 0 ? 0x9e3779b9u : seed;
    for (int i = n - 1; i > 0; --i) {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        const int j = int((std::uint64_t(x) * std::uint64_t(i + 1)) >> 32);
        std::swap(order[size_t(i)], order[size_t(j)]);
    }
    return order;
}

}  // namespace hf::eval::mcgurk
