// The analysis as JSON and CSV (mcgurk.hpp "Report").
#include "hierface/eval/mcgurk.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

namespace hf::eval::mcgurk {

namespace {

using Json = nlohmann::ordered_json;  // fields in the documented order

// JSON has no NaN or infinity: an undefined figure is null.
Json number(double v)
{
    return std::isfinite(v) ? Json(v) : Json(nullptr);
}

Json countsJson(const Counts& c)
{
    return Json{{"clips", c.clips},       {"skipped", c.skipped},   {"answered", c.answered()},
                {"audio", c.audio},       {"mcgurk", c.mcgurk},     {"other", c.other},
                {"unlisted", c.unlisted}, {"rate", number(c.mcgurkRate())}};
}

Json schemesJson(const SchemeCounts& c)
{
    return Json{{"any", countsJson(c.any)}, {"expected", countsJson(c.expected)}};
}

Json effectJson(const RmEffect& e)
{
    return Json{{"ss", number(e.ss)},   {"df", number(e.df)}, {"ss_error", number(e.ssError)},
                {"df_error", number(e.dfError)}, {"f", number(e.f)}, {"p", number(e.p)},
                {"partial_eta2", number(e.partialEta2)}, {"epsilon_gg", number(e.epsilonGG)}};
}

Json anovaJson(const AnovaReport& r)
{
    Json j{{"computed", r.computed}, {"excluded", r.excluded}};
    if (!r.computed) return j;
    j["subjects"] = r.anova.subjects;
    j["grand_mean"] = number(r.anova.grandMean);
    j["type"] = effectJson(r.anova.a);
    j["size"] = effectJson(r.anova.b);
    j["interaction"] = effectJson(r.anova.ab);
    return j;
}

Json turingJson(const TuringRow& t)
{
    return Json{{"size", t.size},
                {"answered", t.answered},
                {"skipped", t.skipped},
                {"correct", t.correct},
                {"rate", number(t.test.rate)},
                {"p_two_sided", number(t.test.pTwoSided)},
                {"p_greater", number(t.test.pGreater)},
                {"synth_called_computer", t.synthCalledComputer},
                {"synth_answered", t.synthAnswered},
                {"real_called_computer", t.realCalledComputer},
                {"real_answered", t.realAnswered},
                {"mean_confidence", number(t.meanConfidence)}};
}

// A CSV field: quoted when it holds a comma, quote or line break (RFC 4180).
std::string field(const std::string& s)
{
    if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

std::string rate(double v)
{
    if (!std::isfinite(v)) return "";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", v);
    return buf;
}

// The clip counts (the same in both schemes) and each scheme's codes and rate.
std::string countsCsv(const SchemeCounts& c)
{
    const Counts& x = c.any;
    const Counts& e = c.expected;
    return std::to_string(x.clips) + "," + std::to_string(x.skipped) + "," + std::to_string(x.answered()) + "," +
           std::to_string(x.audio) + "," + std::to_string(x.mcgurk) + "," + rate(x.mcgurkRate()) + "," +
           std::to_string(e.audio) + "," + std::to_string(e.mcgurk) + "," + std::to_string(e.other) + "," +
           rate(e.mcgurkRate());
}

const char* kCountsHeader =
    "clips,skipped,answered,any_audio,any_mcgurk,any_rate,expected_audio,expected_mcgurk,expected_other,expected_rate";

}  // namespace

std::string analysisJson(const Analysis& a, const TupleTable& table)
{
    Json j;
    j["format"] = "hierface-mcgurk-analysis";
    j["version"] = 1;
    j["tuple_table"] = table.name;
    j["sizes"] = a.sizes;
    j["participant_count"] = a.participants.size();
    j["skipped"] = a.skipped;
    Json tuples = Json::array();
    for (const Tuple& t : table.tuples)
        if (!t.practice)
            tuples.push_back({{"id", t.id}, {"audio", t.audio}, {"video", t.video}, {"mcgurk", t.mcgurk},
                              {"source", t.source}});
    j["tuple_words"] = tuples;
    Json cells = Json::array();
    for (const CellRow& c : a.cells) {
        Json row{{"type", toString(c.type)}, {"size", c.size}};
        row.update(schemesJson(c.counts));
        cells.push_back(row);
    }
    j["cells"] = cells;
    Json rows = Json::array();
    for (const TupleRow& t : a.tuples) {
        Json row{{"tuple", t.tuple}, {"type", toString(t.type)}, {"size", t.size}};
        row.update(schemesJson(t.counts));
        rows.push_back(row);
    }
    j["tuples"] = rows;
    Json people = Json::array();
    for (const ParticipantRow& p : a.participants)
        people.push_back({{"participant", p.participant},
                          {"file", p.file},
                          {"real", schemesJson(p.real)},
                          {"synthetic", schemesJson(p.synthetic)},
                          {"replays", p.replays},
                          {"missing", p.missing},
                          {"order_matches", p.orderMatches},
                          {"closing",
                           {{"noticed", p.closing.noticed},
                            {"computer_generated", p.closing.computerGenerated},
                            {"computer_generated_which", p.closing.computerGeneratedWhich},
                            {"replay_used", p.closing.replayUsed}}}});
    j["participants"] = people;
    Json unlisted = Json::array();
    for (const UnlistedAnswer& u : a.unlisted)
        unlisted.push_back({{"tuple", u.tuple}, {"answer", u.answer}, {"count", u.count}});
    j["unlisted"] = unlisted;
    j["anova"] = {{"any", anovaJson(a.anovaAny)}, {"expected", anovaJson(a.anovaExpected)}};
    Json turing = Json::array();
    for (const TuringRow& t : a.turing) turing.push_back(turingJson(t));
    j["turing"] = turing;
    return j.dump(2) + "\n";
}

std::string tupleRatesCsv(const Analysis& a)
{
    std::string out = std::string("tuple,type,size,") + kCountsHeader + "\n";
    for (const TupleRow& t : a.tuples)
        out += field(t.tuple) + "," + toString(t.type) + "," + t.size + "," + countsCsv(t.counts) + "\n";
    return out;
}

std::string participantRatesCsv(const Analysis& a)
{
    std::string out = std::string("participant,type,") + kCountsHeader + ",replays,missing,order_matches\n";
    for (const ParticipantRow& p : a.participants)
        for (const auto* type : {&p.real, &p.synthetic})
            out += field(p.participant) + "," + (type == &p.real ? "real" : "synthetic") + "," +
                   countsCsv(*type) + "," + std::to_string(p.replays) + "," +
                   std::to_string(p.missing) + "," + (p.orderMatches ? "true" : "false") + "\n";
    return out;
}

}  // namespace hf::eval::mcgurk
