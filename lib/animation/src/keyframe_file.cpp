// The JSON keyframe file (docs/file-formats.md, "Keyframe files") → Keyframes.
#include "hierface/core/error.hpp"
#include "hierface/animation/keyframes.hpp"
#include "hierface/core/json_lines.hpp"

#include <nlohmann/json.hpp>

#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace hf::animation {

namespace {

using nlohmann::json;

constexpr const char* kMagic = "hierface-keyframes";
constexpr int kVersion = 1;

// Where a value sits: its JSON pointer (for the line map) and a readable path.
struct At {
    std::string ptr, path;
    At field(const std::string& key) const { return {ptr + "/" + key, path.empty() ? key : path + "." + key}; }
    At index(size_t i) const { return {ptr + "/" + std::to_string(i), path + "[" + std::to_string(i) + "]"}; }
};

class FileReader {
public:
    FileReader(const std::string& name, const std::string& text) : name_(name), lines_(text) {}

    // "NAME:LINE: PATH" (LINE omitted when unknown, PATH when at the root).
    std::string origin(const At& at) const
    {
        const int line = lines_.line(at.ptr);
        std::string s = name_;
        if (line > 0) s += ":" + std::to_string(line);
        if (!at.path.empty()) s += ": " + at.path;
        return s;
    }
    [[noreturn]] void fail(const At& at, const std::string& msg) const { throw FormatError(origin(at) + ": " + msg); }

    void onlyFields(const json& obj, const At& at, const std::set<std::string>& allowed) const
    {
        if (!obj.is_object()) fail(at, "expected a JSON object.");
        for (auto it = obj.begin(); it != obj.end(); ++it)
            if (!allowed.count(it.key())) {
                std::string list;
                for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
                fail(at.field(it.key()), "unknown field \"" + it.key() + "\" (allowed: " + list + ").");
            }
    }
    const json* get(const json& obj, const char* key) const
    {
        const auto it = obj.find(key);
        return it == obj.end() ? nullptr : &*it;
    }
    const json& need(const json& obj, const At& at, const char* key) const
    {
        const json* j = get(obj, key);
        if (!j) fail(at, std::string("missing required field \"") + key + "\".");
        return *j;
    }
    double number(const json& j, const At& at) const
    {
        if (!j.is_number()) fail(at, "expected a number, found " + std::string(j.type_name()) + ".");
        return j.get<double>();
    }
    int integer(const json& j, const At& at, int lo, int hi) const
    {
        if (!j.is_number_integer()) fail(at, "expected an integer, found " + describe(j) + ".");
        if (j.is_number_unsigned() ? j.get<std::uint64_t>() > std::uint64_t(hi) : j.get<std::int64_t>() < lo ||
                                                                                   j.get<std::int64_t>() > hi)
            fail(at, "integer " + j.dump() + " is outside " + std::to_string(lo) + ".." + std::to_string(hi) + ".");
        return int(j.get<std::int64_t>());
    }
    std::string string(const json& j, const At& at) const
    {
        if (!j.is_string()) fail(at, "expected a string, found " + describe(j) + ".");
        return j.get<std::string>();
    }
    bool boolean(const json& j, const At& at) const
    {
        if (!j.is_boolean()) fail(at, "expected true or false, found " + describe(j) + ".");
        return j.get<bool>();
    }
    static std::string describe(const json& j)
    {
        return j.is_number() || j.is_boolean() || j.is_null() ? j.dump() : std::string(j.type_name());
    }

private:
    std::string name_;
    JsonLines lines_;
};

// Runs a Keyframes call, turning its InvalidArgument into the file's FormatError.
template <typename F>
void apply(F&& f)
{
    try {
        f();
    } catch (const InvalidArgument& e) {
        throw FormatError(e.what());
    }
}

using SeenTracks = std::map<std::pair<int, int>, std::string>;

void readTrack(const FileReader& r, const json& t, const At& at, Keyframes& kf, SeenTracks& seen)
{
    r.onlyFields(t, at, {"node", "mode", "feature", "interpolation", "keys"});
    const At na = at.field("node");
    const std::string node = r.string(r.need(t, at, "node"), na);
    const json* modeJ = r.get(t, "mode");
    const json* featJ = r.get(t, "feature");
    if (!modeJ == !featJ) r.fail(at, "give exactly one of \"mode\" (an index) or \"feature\" (a mode meaning).");
    const int target = kf.find(node);
    if (target < 0) {
        // addKey reports the missing node: an error, or one warning when ignored.
        apply([&] { kf.addKey(node, 0, 0.0, 0.0, r.origin(na)); });
        return;
    }
    int mode = 0;
    int sign = 1;  // feature keys are in the feature's direction: +1 = more open / raised
    if (modeJ) {
        mode = r.integer(*modeJ, at.field("mode"), 0, 1 << 20);
        const int modes = kf.targets()[size_t(target)].modes;
        if (mode >= modes)
            r.fail(at.field("mode"), "node \"" + node + "\" has modes 0.." + std::to_string(modes - 1) + ", not " +
                                         std::to_string(mode) + ".");
    } else {
        const At fa = at.field("feature");
        const std::string name = r.string(*featJ, fa);
        model::Feature f;
        try {
            f = model::parseFeature(name);
        } catch (const InvalidArgument&) {
            r.fail(fa, "unknown feature \"" + name + "\" (expected eye-open, brow-raise or mouth-open).");
        }
        const model::ModeMeaning* m = kf.targets()[size_t(target)].meaning(f);
        if (!m) r.fail(fa, "node \"" + node + "\" has no " + name + " mode meaning.");
        mode = m->mode;
        sign = m->sign;
    }
    const auto [it, fresh] = seen.emplace(std::make_pair(target, mode), at.path);
    if (!fresh)
        r.fail(at, "a second track for node \"" + node + "\" mode " + std::to_string(mode) + " (merge it into " +
                       it->second + ").");
    const At ka = at.field("keys");
    const json& keys = r.need(t, at, "keys");
    if (!keys.is_array() || keys.empty()) r.fail(ka, "expected a non-empty array of keys.");
    double previous = -1.0;
    for (size_t i = 0; i < keys.size(); ++i) {
        const At a = ka.index(i);
        const json& k = keys[i];
        double time = 0, value = 0;
        if (k.is_array()) {
            if (k.size() != 2) r.fail(a, "a key is [time, value] (2 numbers), this one has " + std::to_string(k.size()) + ".");
            time = r.number(k[0], a.index(0));
            value = r.number(k[1], a.index(1));
        } else if (k.is_object()) {
            r.onlyFields(k, a, {"time", "value"});
            time = r.number(r.need(k, a, "time"), a.field("time"));
            value = r.number(r.need(k, a, "value"), a.field("value"));
        } else {
            r.fail(a, "a key is [time, value] or {\"time\": t, \"value\": v}, found " + FileReader::describe(k) + ".");
        }
        if (i > 0 && time <= previous)
            r.fail(a, "key time " + json(time).dump() + " s is not after the previous key's " + json(previous).dump() +
                          " s (keys must be in increasing time).");
        previous = time;
        apply([&] { kf.addKey(node, mode, time, sign * value, r.origin(a)); });
    }
    if (const json* ij = r.get(t, "interpolation")) {
        const At ia = at.field("interpolation");
        const std::string s = r.string(*ij, ia);
        Interpolation interp;
        try {
            interp = parseInterpolation(s);
        } catch (const InvalidArgument& e) {
            r.fail(ia, e.what());
        }
        apply([&] { kf.setInterpolation(node, mode, interp, r.origin(ia)); });
    }
}

void readPreset(const FileReader& r, const json& p, const At& at, Keyframes& kf)
{
    r.onlyFields(p, at, {"preset", "time", "duration", "amount", "onset", "offset"});
    PresetEvent e;
    const At na = at.field("preset");
    try {
        e.preset = parsePreset(r.string(r.need(p, at, "preset"), na));
    } catch (const InvalidArgument& ex) {
        r.fail(na, ex.what());
    }
    e.time = r.number(r.need(p, at, "time"), at.field("time"));
    // Explicit values must be positive: negative ones would silently mean "default".
    auto positive = [&](const char* key, double& out, bool zeroOk) {
        if (const json* j = r.get(p, key)) {
            out = r.number(*j, at.field(key));
            if (out < 0 || (out == 0 && !zeroOk))
                r.fail(at.field(key), std::string(key) + " must be " + (zeroOk ? ">= 0" : "> 0") + ", not " + j->dump() + ".");
        }
    };
    positive("duration", e.duration, true);
    positive("amount", e.amount, false);
    positive("onset", e.onset, false);
    positive("offset", e.offset, false);
    apply([&] { kf.addPreset(e, r.origin(at)); });
}

AutoBlinkOptions readAutoBlink(const FileReader& r, const json& b, const At& at)
{
    r.onlyFields(b, at, {"enabled", "seed", "mean-interval", "sd-interval", "min-interval", "start", "amount", "onset",
                         "offset"});
    AutoBlinkOptions o;
    o.enabled = true;
    if (const json* j = r.get(b, "enabled")) o.enabled = r.boolean(*j, at.field("enabled"));
    if (const json* j = r.get(b, "seed")) {
        if (!j->is_number_unsigned() && !(j->is_number_integer() && j->get<std::int64_t>() >= 0))
            r.fail(at.field("seed"), "expected a non-negative integer, found " + FileReader::describe(*j) + ".");
        o.seed = j->get<std::uint64_t>();
    }
    const std::pair<const char*, double*> fields[] = {
        {"mean-interval", &o.meanInterval}, {"sd-interval", &o.sdInterval}, {"min-interval", &o.minInterval},
        {"start", &o.start}, {"amount", &o.amount}, {"onset", &o.onset}, {"offset", &o.offset}};
    for (const auto& [key, out] : fields)
        if (const json* j = r.get(b, key)) *out = r.number(*j, at.field(key));
    return o;
}

}  // namespace

Keyframes parseKeyframes(const std::string& text, const std::string& name, std::vector<KeyframeTarget> targets,
                         const KeyframeOptions& options)
{
    json root;
    try {
        root = json::parse(text);
    } catch (const json::parse_error& e) {
        // e.what() reads "[json.exception.parse_error.101] parse error at line L, column C: ...".
        std::string what = e.what();
        const auto p = what.find("] ");
        if (p != std::string::npos) what = what.substr(p + 2);
        throw FormatError(name + ":" + std::to_string(lineOfOffset(text, e.byte > 0 ? e.byte - 1 : 0)) +
                          ": invalid JSON: " + what);
    }
    const FileReader r(name, text);
    const At top;
    r.onlyFields(root, top, {"format", "version", "description", "interpolation", "limit", "ignore-missing-nodes",
                             "tracks", "presets", "auto-blink"});
    const json* magic = r.get(root, "format");
    if (!magic || !magic->is_string() || magic->get<std::string>() != kMagic)
        r.fail(magic ? top.field("format") : top, std::string("not a keyframe file (expected \"format\": \"") + kMagic + "\").");
    const int version = r.integer(r.need(root, top, "version"), top.field("version"), 0, 1 << 30);
    if (version != kVersion)
        r.fail(top.field("version"), "keyframe format version " + std::to_string(version) + " is not supported (this build reads version " +
                                         std::to_string(kVersion) + ").");
    if (const json* d = r.get(root, "description")) r.string(*d, top.field("description"));

    KeyframeOptions opt = options;
    if (const json* j = r.get(root, "interpolation")) {
        try {
            opt.interpolation = parseInterpolation(r.string(*j, top.field("interpolation")));
        } catch (const InvalidArgument& e) {
            r.fail(top.field("interpolation"), e.what());
        }
    }
    if (const json* j = r.get(root, "limit")) {
        opt.limit = r.number(*j, top.field("limit"));
        if (!(opt.limit > 0)) r.fail(top.field("limit"), "limit must be > 0 s.d.");
    }
    if (const json* j = r.get(root, "ignore-missing-nodes"))
        opt.ignoreMissingNodes = options.ignoreMissingNodes || r.boolean(*j, top.field("ignore-missing-nodes"));

    Keyframes kf(std::move(targets), opt);
    if (const json* tracks = r.get(root, "tracks")) {
        const At ta = top.field("tracks");
        if (!tracks->is_array()) r.fail(ta, "expected an array of tracks.");
        // One track per (node, mode): a second would interleave keys unexpectedly.
        SeenTracks seen;
        for (size_t i = 0; i < tracks->size(); ++i) readTrack(r, (*tracks)[i], ta.index(i), kf, seen);
    }
    if (const json* presets = r.get(root, "presets")) {
        const At pa = top.field("presets");
        if (!presets->is_array()) r.fail(pa, "expected an array of presets.");
        for (size_t i = 0; i < presets->size(); ++i) readPreset(r, (*presets)[i], pa.index(i), kf);
    }
    if (const json* b = r.get(root, "auto-blink")) {
        const At ba = top.field("auto-blink");
        const AutoBlinkOptions o = readAutoBlink(r, *b, ba);
        apply([&] { kf.setAutoBlink(o, r.origin(ba)); });
    }
    return kf;
}

Keyframes loadKeyframes(const std::string& path, std::vector<KeyframeTarget> targets, const KeyframeOptions& options)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError("Cannot open the keyframe file " + path + ".");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw IoError("Cannot read the keyframe file " + path + ".");
    return parseKeyframes(ss.str(), path, std::move(targets), options);
}

Keyframes openKeyframes(const std::string& path, std::vector<KeyframeTarget> targets, const KeyframeOptions& options,
                        bool blink, std::int64_t seed, const std::string& origin)
{
    Keyframes kf = path.empty() ? Keyframes(std::move(targets), options) : loadKeyframes(path, std::move(targets), options);
    if (blink || seed >= 0) {
        AutoBlinkOptions b = kf.autoBlink();
        b.enabled = b.enabled || blink;
        if (seed >= 0) b.seed = static_cast<std::uint64_t>(seed);
        kf.setAutoBlink(b, origin);
    }
    return kf;
}

}  // namespace hf::animation
