// The web runner's result files (mcgurk.hpp).
#include "hierface/eval/mcgurk.hpp"

#include "json_reader.hpp"

#include "hierface/core/paths.hpp"

#include <map>

namespace hf::eval::mcgurk {

namespace {

using detail::JsonReader;

constexpr const char* kResultsFormat = "hierface-mcgurk-results";

VideoType readType(const JsonReader& r, const std::string& p, const char* key)
{
    const std::string type = r.string(p, key, true);
    if (type == "real") return VideoType::Real;
    if (type == "synthetic") return VideoType::Synthetic;
    throw r.error(p + "/" + key, std::string("\"") + key + "\" must be \"real\" or \"synthetic\", found \"" + type + "\".");
}

// Each stimulus once per block: a repeat means two runs were merged.
void requireFirst(const JsonReader& r, std::map<std::string, std::string>& seen, const std::string& id, const std::string& p)
{
    const auto [it, fresh] = seen.emplace(id, p);
    if (!fresh) throw r.error(p + "/stimulus", "stimulus \"" + id + "\" was already answered (" + it->second + ").");
}

TrialAnswer readTrial(const JsonReader& r, const std::string& p, int position)
{
    r.object(p);
    TrialAnswer t;
    t.index = r.integer(p, "index", false, position, 0, 1 << 30);
    t.stimulus = r.string(p, "stimulus", true);
    t.tuple = r.string(p, "tuple", true);
    t.type = readType(r, p, "type");
    t.size = r.string(p, "size", true);
    // A skipped clip: the answer is empty, null or absent only with "skipped": true.
    const bool markedSkipped = r.boolean(p, "skipped", false, false);
    t.answer = r.string(p, "answer", !markedSkipped);
    t.skipped = markedSkipped || normaliseAnswer(t.answer).empty();
    t.replays = r.integer(p, "replays", false, 0, 0, 1 << 20);
    return t;
}

TuringAnswer readTuring(const JsonReader& r, const std::string& p, int position)
{
    r.object(p);
    TuringAnswer t;
    t.index = r.integer(p, "index", false, position, 0, 1 << 30);
    t.stimulus = r.string(p, "stimulus", true);
    t.type = readType(r, p, "type");
    t.size = r.string(p, "size", true);
    const std::string judged = r.string(p, "answer", false);
    if (judged == "real") t.judged = VideoType::Real;
    else if (judged == "computer") t.judged = VideoType::Synthetic;
    else if (!judged.empty()) throw r.error(p + "/answer", "\"answer\" must be \"real\", \"computer\" or null, found \"" + judged + "\".");
    t.confidence = r.integer(p, "confidence", false, 0, 0, 5);
    t.replays = r.integer(p, "replays", false, 0, 0, 1 << 20);
    return t;
}

}  // namespace

Results parseResults(const std::string& text, const std::string& name)
{
    const JsonReader r(text, name);
    r.object("");
    if (r.string("", "format", true) != kResultsFormat)
        throw r.error("/format", std::string("\"format\" must be \"") + kResultsFormat + "\": not a McGurk result file.");
    if (r.integer("", "version", true, 0, 0, 1000) != 1) throw r.error("/version", "unknown results version (this build reads version 1).");
    Results res;
    res.file = name;
    res.participant = r.string("", "participant", true);
    if (res.participant.empty()) throw r.error("/participant", "the participant id is empty.");
    if (r.has("", "seed")) {
        const auto& seed = r.root().at("seed");
        if (!seed.is_number_unsigned() || seed.get<unsigned long long>() > 0xffffffffull)
            throw r.error("/seed", "\"seed\" must be a 32-bit unsigned whole number.");
        res.seed = seed.get<std::uint32_t>();
    } else {
        res.seed = orderSeed(res.participant, "trials");
    }

    // Each record keeps its line for the analysis's errors (an unknown tuple).
    std::map<std::string, std::string> seen;
    const auto& trials = r.array("/trials", true);
    for (size_t i = 0; i < trials.size(); ++i) {
        const std::string p = "/trials/" + std::to_string(i);
        TrialAnswer t = readTrial(r, p, int(i));
        requireFirst(r, seen, t.stimulus, p);
        t.line = r.line(p);
        res.trials.push_back(std::move(t));
    }
    seen.clear();
    const auto& turing = r.array("/turing", false);
    for (size_t i = 0; i < turing.size(); ++i) {
        const std::string p = "/turing/" + std::to_string(i);
        TuringAnswer t = readTuring(r, p, int(i));
        requireFirst(r, seen, t.stimulus, p);
        t.line = r.line(p);
        res.turing.push_back(std::move(t));
    }
    if (r.has("", "questions")) {
        r.object("/questions");
        res.closing.noticed = r.string("/questions", "noticed", false);
        res.closing.computerGenerated = r.string("/questions", "computer_generated", false);
        res.closing.computerGeneratedWhich = r.string("/questions", "computer_generated_which", false);
        res.closing.replayUsed = r.string("/questions", "replay_used", false);
    }
    return res;
}

Results loadResults(const std::string& path)
{
    return parseResults(readTextFile(path), path);
}

}  // namespace hf::eval::mcgurk
