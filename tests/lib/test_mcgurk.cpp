// Tests for the McGurk test kit (lib/eval mcgurk.hpp, rm_anova.hpp,
// binomial_test.hpp): answer coding on the shipped tables, result files
// built here with known rates, errors that name file and line, and the
// statistics against independent implementations:
//   - the repeated-measures ANOVA against statsmodels 0.13.5 AnovaRM
//     (Debian python3-statsmodels) on the 6-participant data below, whose
//     F values come out round (98.4545..., 65, 15); for one numerator df the
//     F upper tail is closed-form, (1 + 2F/df2)^(-df2/2), so p(15; 2, 10) =
//     4^-5 = 1/1024 and p(65; 2, 10) = 14^-5 exactly;
//   - the Greenhouse–Geisser ε against numpy 1.24 with Box's double-centred
//     covariance formula (not the contrast basis the library uses);
//   - the binomial test against R's binom.test / SciPy 1.10 binomtest,
//     including R's documented example binom.test(682, 925, p = 0.75),
//     p = 0.3825.
// The derivations (Python) are in the comments beside each figure.
#include "hierface/core/error.hpp"
#include "hierface/eval/binomial_test.hpp"
#include "hierface/eval/mcgurk.hpp"
#include "hierface/eval/rm_anova.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace hf::eval::mcgurk {
namespace {

std::string dataFile(const std::string& name)
{
    const char* root = std::getenv("HIERFACE_SOURCE_ROOT");
    return std::string(root ? root : ".") + "/data/mcgurk/" + name;
}

const TupleTable& gridTable()
{
    static const TupleTable table = loadTuples(dataFile("grid-letters.tsv"));
    return table;
}

const TupleTable& thesisTable()
{
    static const TupleTable table = loadTuples(dataFile("thesis-table-12-1.tsv"));
    return table;
}

const Tuple& tuple(const TupleTable& table, const std::string& id)
{
    const Tuple* t = table.find(id);
    if (!t) throw std::runtime_error("no tuple " + id);
    return *t;
}

// The message of the hf::FormatError `f` throws ("" when it throws none).
template <typename F>
std::string formatErrorOf(F f)
{
    try {
        f();
    } catch (const FormatError& e) {
        return e.what();
    }
    return "";
}

// ---- answers and coding ----------------------------------------------------

TEST(McGurkAnswers, NormalisationDropsCasePunctuationAndExtraBlanks)
{
    EXPECT_EQ(normaliseAnswer("D."), "d");
    EXPECT_EQ(normaliseAnswer("  Bee! "), "bee");
    EXPECT_EQ(normaliseAnswer("K-nock"), "knock");
    EXPECT_EQ(normaliseAnswer("\"the   letter\tD\""), "the letter d");
    EXPECT_EQ(normaliseAnswer(" ?! "), "");
    EXPECT_EQ(normaliseAnswer("Saldaña"), "salda\xc3\xb1" "a");  // UTF-8 kept
}

TEST(McGurkCoding, SpelledVariantsOfTheFusedLetterAreMcGurkInBothSchemes)
{
    const Tuple& t = tuple(gridTable(), "bee-gee-dee");
    for (const char* answer : {"dee", "d", "D.", "Dee", " de "}) {
        const Coding c = codeAnswer(t, answer);
        EXPECT_EQ(c.any, AnyCode::McGurk) << answer;
        EXPECT_TRUE(c.anyListed) << answer;
        EXPECT_EQ(c.expected, ExpectedCode::McGurk) << answer;
    }
}

TEST(McGurkCoding, ThHeardIsMcGurkOnlyInTheAnyScheme)
{
    // /th/ is a common answer to ba-on-ga, but not the expected consonant
    // (voicing aside), so the strict scheme calls it "other".
    const Coding c = codeAnswer(tuple(gridTable(), "bee-gee-dee"), "thee");
    EXPECT_EQ(c.any, AnyCode::McGurk);
    EXPECT_TRUE(c.anyListed);
    EXPECT_EQ(c.expected, ExpectedCode::Other);
    EXPECT_FALSE(c.expectedListed);
}

TEST(McGurkCoding, AudioAnswersAndVoicingConfusions)
{
    const Tuple& t = tuple(gridTable(), "bee-gee-dee");
    for (const char* answer : {"bee", "B", "b."}) {
        EXPECT_EQ(codeAnswer(t, answer).any, AnyCode::Audio) << answer;
        EXPECT_EQ(codeAnswer(t, answer).expected, ExpectedCode::Audio) << answer;
    }
    // "pee" for audio "bee": audio heard with its voicing lost — audio in the
    // any scheme, not the expected audio word.
    EXPECT_EQ(codeAnswer(t, "pee").any, AnyCode::Audio);
    EXPECT_EQ(codeAnswer(t, "pee").expected, ExpectedCode::Other);
}

TEST(McGurkCoding, UnlistedAnswerIsMcGurkInTheAnySchemeAndFlagged)
{
    const Coding c = codeAnswer(tuple(gridTable(), "bee-gee-dee"), "zebra");
    EXPECT_EQ(c.any, AnyCode::McGurk);
    EXPECT_FALSE(c.anyListed);
    EXPECT_EQ(c.expected, ExpectedCode::Other);
    EXPECT_THROW(codeAnswer(tuple(gridTable(), "bee-gee-dee"), " . "), InvalidArgument);  // a skip is not coded
}

TEST(McGurkCoding, ThesisTablesTwelveTwoAndTwelveThree)
{
    const TupleTable& table = thesisTable();
    // Table 12.3: "fent" accepted for bent-vest-vent (voicing ignored, after Dodd).
    EXPECT_EQ(codeAnswer(tuple(table, "bent-vest-vent"), "Fent").expected, ExpectedCode::McGurk);
    EXPECT_EQ(codeAnswer(tuple(table, "bent-vest-vent"), "bint").any, AnyCode::Audio);
    // "meal": audio in Table 12.2, other in Table 12.3.
    EXPECT_EQ(codeAnswer(tuple(table, "mail-deal-nail"), "meal").any, AnyCode::Audio);
    EXPECT_EQ(codeAnswer(tuple(table, "mail-deal-nail"), "meal").expected, ExpectedCode::Other);
    // "fish" for beige-gaze-daige: McGurk (a different word) / other.
    EXPECT_EQ(codeAnswer(tuple(table, "beige-gaze-daige"), "fish").any, AnyCode::McGurk);
    EXPECT_TRUE(codeAnswer(tuple(table, "beige-gaze-daige"), "fish").anyListed);
    EXPECT_EQ(codeAnswer(tuple(table, "beige-gaze-daige"), "fish").expected, ExpectedCode::Other);
    EXPECT_EQ(codeAnswer(tuple(table, "mock-dock-knock"), "Knock").expected, ExpectedCode::McGurk);
}

// ---- tuple tables ----------------------------------------------------------

TEST(McGurkTuples, ShippedTablesHoldTheThesisAndGridTuples)
{
    const TupleTable& thesis = thesisTable();
    int trials = 0, practice = 0;
    for (const Tuple& t : thesis.tuples) (t.practice ? practice : trials)++;
    EXPECT_EQ(trials, 10);
    EXPECT_EQ(practice, 2);
    const Tuple& beige = tuple(thesis, "beige-gaze-daige");
    EXPECT_EQ(beige.audio, "beige");
    EXPECT_EQ(beige.video, "gaze");
    EXPECT_EQ(beige.mcgurk, "daige");
    EXPECT_TRUE(tuple(thesis, "might-die-night").practice);
    EXPECT_TRUE(tuple(thesis, "boat-goat-dote").practice);

    const TupleTable& grid = gridTable();
    EXPECT_EQ(tuple(grid, "bee-gee-dee").mcgurk, "dee");
    EXPECT_EQ(tuple(grid, "pee-kay-tee").video, "kay");
    EXPECT_EQ(tuple(grid, "pee-kay-tee").mcgurk, "tee");
    EXPECT_EQ(tuple(grid, "bee-vee-vee").mcgurk, "vee");
    practice = 0;
    for (const Tuple& t : grid.tuples) {
        practice += t.practice ? 1 : 0;
        EXPECT_FALSE(t.source.empty()) << t.id << " has no source";
        // Every word is a spoken letter name: GRID's letter slot.
        for (const std::string& w : {t.audio, t.video, t.mcgurk})
            EXPECT_TRUE(w == "bee" || w == "dee" || w == "gee" || w == "pee" || w == "tee" || w == "kay" || w == "vee" ||
                        w == "em" || w == "en")
                << w;
    }
    EXPECT_EQ(practice, 2);
}

TEST(McGurkTuples, IdDefaultsToTheThreeWordsAndListsHoldTheirWord)
{
    const TupleTable t = parseTuples("audio\tvideo\tmcgurk\nBa\tGa\tDa\n", "mini.tsv");
    ASSERT_EQ(t.tuples.size(), 1u);
    EXPECT_EQ(t.tuples[0].id, "ba-ga-da");
    EXPECT_EQ(t.tuples[0].anyAudio, std::vector<std::string>{"ba"});
    EXPECT_EQ(t.tuples[0].expectedMcgurk, std::vector<std::string>{"da"});
    EXPECT_EQ(codeAnswer(t.tuples[0], "da").expected, ExpectedCode::McGurk);
}

TEST(McGurkTuples, ErrorsNameFileAndLine)
{
    EXPECT_EQ(formatErrorOf([] { parseTuples("# c\naudio\tvideo\n", "t.tsv"); }).rfind("t.tsv:2: ", 0), 0u);
    EXPECT_EQ(formatErrorOf([] { parseTuples("audio\tvideo\tmcgurk\tcolour\n", "t.tsv"); }).rfind("t.tsv:1: unknown column", 0), 0u);
    const std::string both = formatErrorOf([] {
        parseTuples("audio\tvideo\tmcgurk\tany_audio\tany_mcgurk\nba\tga\tda\n\nbee\tgee\tdee\tpee\tpee\n", "t.tsv");
    });
    EXPECT_EQ(both.rfind("t.tsv:4: ", 0), 0u) << both;
    EXPECT_NE(both.find("\"pee\""), std::string::npos) << both;
    const std::string dup = formatErrorOf([] { parseTuples("audio\tvideo\tmcgurk\nba\tga\tda\nba\tga\tda\n", "t.tsv"); });
    EXPECT_EQ(dup.rfind("t.tsv:3: ", 0), 0u) << dup;
    EXPECT_NE(dup.find("line 2"), std::string::npos) << dup;
    EXPECT_EQ(formatErrorOf([] { parseTuples("audio\tvideo\tmcgurk\trole\nba\tga\tda\tmaybe\n", "t.tsv"); }).rfind("t.tsv:2: ", 0), 0u);
    EXPECT_THROW(loadTuples("/nonexistent/tuples.tsv"), IoError);
}

// ---- manifest and order ----------------------------------------------------

Manifest smallManifest()
{
    Manifest m;
    m.title = "unit";
    m.tuples = "grid-letters.tsv";
    m.stimuli.push_back({"p1", Block::McGurk, "bee-tee-dee", VideoType::Real, "361x289", "clips/p1.mp4", true, ""});
    const char* tuples[] = {"bee-gee-dee", "pee-kay-tee", "bee-vee-vee"};
    int k = 0;
    for (const char* t : tuples)
        for (VideoType type : {VideoType::Real, VideoType::Synthetic})
            for (const char* size : {"72x75", "720x576"}) {
                const std::string id = "s" + std::to_string(++k);
                m.stimuli.push_back({id, Block::McGurk, t, type, size, "clips/" + id + ".mp4", false, ""});
            }
    m.stimuli.push_back({"t1", Block::Turing, "", VideoType::Synthetic, "720x576", "clips/t1.mp4", false, "bin blue at f two now"});
    return m;
}

TEST(McGurkManifest, RoundTripsThroughJsonAndScript)
{
    const Manifest m = smallManifest();
    const std::string json = manifestJson(m);
    const Manifest back = parseManifest(json, "manifest.json");
    ASSERT_EQ(back.stimuli.size(), m.stimuli.size());
    EXPECT_EQ(back.title, "unit");
    for (size_t i = 0; i < m.stimuli.size(); ++i) {
        EXPECT_EQ(back.stimuli[i].id, m.stimuli[i].id);
        EXPECT_EQ(back.stimuli[i].tuple, m.stimuli[i].tuple);
        EXPECT_EQ(back.stimuli[i].type, m.stimuli[i].type);
        EXPECT_EQ(back.stimuli[i].size, m.stimuli[i].size);
        EXPECT_EQ(back.stimuli[i].file, m.stimuli[i].file);
        EXPECT_EQ(back.stimuli[i].practice, m.stimuli[i].practice);
        EXPECT_EQ(back.stimuli[i].block, m.stimuli[i].block);
    }
    // One stimulus per line, 8 lines around them.
    EXPECT_EQ(std::count(json.begin(), json.end(), '\n'), long(m.stimuli.size()) + 8);
    const std::string script = manifestScript(m);
    EXPECT_NE(script.find("window.HIERFACE_MCGURK_MANIFEST = {"), std::string::npos);
    EXPECT_EQ(script.substr(script.size() - 3), "};\n");
    EXPECT_NO_THROW(checkManifest(m, gridTable()));
}

TEST(McGurkManifest, ErrorsNameTheLineOfTheBadValue)
{
    std::string json = manifestJson(smallManifest());
    // Stimulus i sits on line 7 + i (6 lines before it): p1 on 7, s1 on 8, s2 on 9.
    std::string bad = json;
    bad.replace(bad.find("\"720x576\",\"file\":\"clips/s2.mp4\""), 9, "\"720by5\"");
    EXPECT_EQ(formatErrorOf([&] { parseManifest(bad, "m.json"); }).rfind("m.json:9: \"size\"", 0), 0u)
        << formatErrorOf([&] { parseManifest(bad, "m.json"); });
    bad = json;
    bad.replace(bad.find("clips/s1.mp4"), 12, "../s1.mp4");
    EXPECT_EQ(formatErrorOf([&] { parseManifest(bad, "m.json"); }).rfind("m.json:8: ", 0), 0u);
    bad = json;
    bad.replace(bad.find("\"id\":\"s2\""), 9, "\"id\":\"s1\"");
    EXPECT_EQ(formatErrorOf([&] { parseManifest(bad, "m.json"); }).rfind("m.json:9: stimulus id \"s1\" is used twice", 0), 0u);
    EXPECT_EQ(formatErrorOf([] { parseManifest("{\"format\": \"x\"}", "m.json"); }).rfind("m.json:1: \"format\"", 0), 0u);
}

TEST(McGurkManifest, CheckRefusesPracticeTuplesInTrialsAndUnknownTuples)
{
    Manifest m = smallManifest();
    m.stimuli[1].tuple = "em-gee-en";  // a practice tuple as a trial
    EXPECT_THROW(checkManifest(m, gridTable()), DataError);
    m = smallManifest();
    m.stimuli[0].tuple = "bee-gee-dee";  // a trial tuple as practice
    EXPECT_THROW(checkManifest(m, gridTable()), DataError);
    m = smallManifest();
    m.stimuli[2].tuple = "ba-ga-da";
    EXPECT_THROW(checkManifest(m, gridTable()), DataError);
}

TEST(McGurkOrder, SeedIsFnv1aAndOrderIsAReproduciblePermutation)
{
    // FNV-1a of "a" is 0xe40c292c; orderSeed hashes "<id>/<block>". Python:
    //   h = 2166136261; for c in b"p01/trials": h = ((h ^ c) * 16777619) & 0xffffffff
    EXPECT_EQ(orderSeed("p01", "trials"), 74178556u);
    // Python, same xorshift32 (13, 17, 5) and j = (x * (i + 1)) >> 32:
    EXPECT_EQ(seededOrder(74178556u, 10), (std::vector<int>{4, 8, 3, 1, 0, 9, 7, 2, 6, 5}));
    std::vector<int> o = seededOrder(orderSeed("someone", "trials"), 60);
    EXPECT_EQ(o, seededOrder(orderSeed("someone", "trials"), 60));
    EXPECT_NE(o, seededOrder(orderSeed("someone else", "trials"), 60));
    std::sort(o.begin(), o.end());
    for (int i = 0; i < 60; ++i) EXPECT_EQ(o[size_t(i)], i);
    EXPECT_TRUE(seededOrder(1, 0).empty());
}

// ---- results ---------------------------------------------------------------

struct FakeTrial {
    std::string stimulus, tuple, type, size, answer;
    int replays = 0;
    bool skipped = false;
};

// A result file as the runner writes it: JSON.stringify(results, null, 2)
// would put every field on its own line; here each trial is one line, so a
// trial's line is 8 + its position.
std::string resultsJson(const std::string& participant, const std::vector<FakeTrial>& trials, const std::string& turing = "")
{
    std::string out = "{\n  \"format\": \"hierface-mcgurk-results\",\n  \"version\": 1,\n  \"participant\": \"" + participant +
                      "\",\n  \"seed\": " + std::to_string(orderSeed(participant, "trials")) +
                      ",\n  \"started\": \"2024-01-01T10:00:00Z\",\n  \"practice\": [],\n  \"trials\": [\n";
    for (size_t i = 0; i < trials.size(); ++i) {
        const FakeTrial& t = trials[i];
        out += "    {\"index\": " + std::to_string(i) + ", \"stimulus\": \"" + t.stimulus + "\", \"tuple\": \"" + t.tuple +
               "\", \"type\": \"" + t.type + "\", \"size\": \"" + t.size + "\", \"answer\": \"" + t.answer +
               "\", \"skipped\": " + (t.skipped ? "true" : "false") + ", \"replays\": " + std::to_string(t.replays) + "}" +
               (i + 1 < trials.size() ? ",\n" : "\n");
    }
    out += "  ],\n  \"turing\": [" + turing + "],\n";
    out += "  \"questions\": {\"noticed\": \"the sound did not always match\", \"computer_generated\": \"no\", \"replay_used\": \"yes\"}\n}\n";
    return out;
}

TEST(McGurkResults, ParsesTrialsSkipsAndQuestions)
{
    const Results r = parseResults(resultsJson("p1", {{"s1", "bee-gee-dee", "real", "72x75", "dee", 1},
                                                      {"s2", "bee-gee-dee", "synthetic", "72x75", "", 0},
                                                      {"s3", "pee-kay-tee", "real", "72x75", "x", 0, true}}),
                                   "p1.json");
    EXPECT_EQ(r.participant, "p1");
    EXPECT_EQ(r.seed, orderSeed("p1", "trials"));
    ASSERT_EQ(r.trials.size(), 3u);
    EXPECT_EQ(r.trials[0].answer, "dee");
    EXPECT_EQ(r.trials[0].replays, 1);
    EXPECT_EQ(r.trials[0].line, 9);
    EXPECT_FALSE(r.trials[0].skipped);
    EXPECT_TRUE(r.trials[1].skipped);  // empty answer
    EXPECT_TRUE(r.trials[2].skipped);  // marked skipped
    EXPECT_EQ(r.trials[1].type, VideoType::Synthetic);
    EXPECT_EQ(r.closing.computerGenerated, "no");
    EXPECT_EQ(r.closing.replayUsed, "yes");
}

TEST(McGurkResults, MalformedFilesNameFileAndLine)
{
    const std::string good = resultsJson("p1", {{"s1", "bee-gee-dee", "real", "72x75", "dee"},
                                                {"s2", "bee-gee-dee", "synthetic", "72x75", "dee"},
                                                {"s3", "pee-kay-tee", "real", "72x75", "tee"}});
    // Invalid JSON: a missing comma after trial 2 (line 10); nlohmann stops at
    // the next token, on line 11.
    std::string bad = good;
    bad.erase(bad.find("},\n    {\"index\": 2") + 1, 1);
    std::string msg = formatErrorOf([&] { parseResults(bad, "res/p1.json"); });
    EXPECT_EQ(msg.rfind("res/p1.json:11: not valid JSON", 0), 0u) << msg;
    // A truncated file (a crash mid-download): the end of the text.
    bad = good.substr(0, good.find("\"index\": 1"));
    msg = formatErrorOf([&] { parseResults(bad, "p1.json"); });
    EXPECT_EQ(msg.rfind("p1.json:10: not valid JSON", 0), 0u) << msg;
    // Wrong type: replays "two" on trial 2's line.
    bad = good;
    bad.replace(bad.find("\"replays\": 0", bad.find("\"s2\"")), 12, "\"replays\": \"two\"");
    msg = formatErrorOf([&] { parseResults(bad, "p1.json"); });
    EXPECT_EQ(msg.rfind("p1.json:10: \"replays\" must be a whole number", 0), 0u) << msg;
    // Missing field: named at its object's line.
    bad = good;
    bad.replace(bad.find("\"tuple\": \"pee-kay-tee\", "), 24, "");
    msg = formatErrorOf([&] { parseResults(bad, "p1.json"); });
    EXPECT_EQ(msg.rfind("p1.json:11: missing \"tuple\"", 0), 0u) << msg;
    // The same stimulus twice.
    bad = good;
    bad.replace(bad.find("\"s3\""), 4, "\"s1\"");
    msg = formatErrorOf([&] { parseResults(bad, "p1.json"); });
    EXPECT_EQ(msg.rfind("p1.json:11: stimulus \"s1\" was already answered", 0), 0u) << msg;
    // Not a result file at all.
    msg = formatErrorOf([] { parseResults("{\n\"format\": \"hierface-mcgurk-manifest\"}", "m.json"); });
    EXPECT_EQ(msg.rfind("m.json:2: \"format\"", 0), 0u) << msg;
    msg = formatErrorOf([] { parseResults("[1, 2]", "a.json"); });
    EXPECT_EQ(msg.rfind("a.json:1: expected an object", 0), 0u) << msg;
}

TEST(McGurkResults, UnknownTupleIsAnErrorAtItsLine)
{
    const Results r = parseResults(resultsJson("p1", {{"s1", "bee-gee-dee", "real", "72x75", "dee"},
                                                      {"s2", "ba-ga-da", "real", "72x75", "da"}}),
                                   "p1.json");
    const std::string msg = formatErrorOf([&] { analyse(gridTable(), {r}); });
    EXPECT_EQ(msg.rfind("p1.json:10: tuple \"ba-ga-da\"", 0), 0u) << msg;
}

// ---- analysis --------------------------------------------------------------

// Participant answers over 2 tuples × 2 types × 2 sizes. Answers chosen so
// the rates are known: see the counts in the test.
std::vector<FakeTrial> trialsFor(const std::vector<std::string>& answers)
{
    std::vector<FakeTrial> out;
    size_t k = 0;
    for (const char* t : {"bee-gee-dee", "pee-kay-tee"})
        for (const char* type : {"real", "synthetic"})
            for (const char* size : {"720x576", "72x75"}) {
                FakeTrial f{"", t, type, size, answers[k], int(k % 2), false};
                f.stimulus = std::string(t) + "/" + type + "/" + size;
                out.push_back(f);
                ++k;
            }
    return out;
}

TEST(McGurkAnalysis, RatesByTypeAndSizePerTupleAndParticipant)
{
    // Order per tuple: real large, real small, synthetic large, synthetic small.
    const Results a = parseResults(resultsJson("a", trialsFor({"dee", "bee", "thee", "bee",   //
                                                               "tee", "tee", "pee", ""})),
                                   "a.json");
    const Results b = parseResults(resultsJson("b", trialsFor({"d", "dee", "bee", "bee",  //
                                                               "t", "pee", "kay", "pee"})),
                                   "b.json");
    const Analysis an = analyse(gridTable(), {a, b});
    ASSERT_EQ(an.sizes, (std::vector<std::string>{"72x75", "720x576"}));  // by area, not by name
    ASSERT_EQ(an.cells.size(), 4u);
    EXPECT_EQ(an.skipped, 1);
    // real 72x75: a: bee(A) tee(M); b: dee(M) pee(A) -> any 2/4, expected 2/4
    const CellRow& realSmall = an.cells[0];
    EXPECT_EQ(realSmall.type, VideoType::Real);
    EXPECT_EQ(realSmall.size, "72x75");
    EXPECT_EQ(realSmall.counts.any.clips, 4);
    EXPECT_EQ(realSmall.counts.any.mcgurk, 2);
    EXPECT_DOUBLE_EQ(realSmall.counts.any.mcgurkRate(), 0.5);
    EXPECT_EQ(realSmall.counts.expected.mcgurk, 2);
    // real 720x576: a: dee(M) tee(M); b: d(M) t(M) -> 4/4 in both schemes
    EXPECT_DOUBLE_EQ(an.cells[1].counts.any.mcgurkRate(), 1.0);
    EXPECT_DOUBLE_EQ(an.cells[1].counts.expected.mcgurkRate(), 1.0);
    // synthetic 720x576: a: thee (any McGurk, expected other), pee (audio);
    // b: bee (audio), kay (the video letter: any McGurk, expected other)
    const Counts& synthLargeAny = an.cells[3].counts.any;
    const Counts& synthLargeExp = an.cells[3].counts.expected;
    EXPECT_EQ(synthLargeAny.mcgurk, 2);
    EXPECT_EQ(synthLargeAny.audio, 2);
    EXPECT_EQ(synthLargeExp.mcgurk, 0);
    EXPECT_EQ(synthLargeExp.audio, 2);
    EXPECT_EQ(synthLargeExp.other, 2);
    EXPECT_EQ(synthLargeExp.unlisted, 2);
    // synthetic 72x75: a: bee(A) skipped; b: bee(A) pee(A)
    EXPECT_EQ(an.cells[2].counts.any.clips, 4);
    EXPECT_EQ(an.cells[2].counts.any.skipped, 1);
    EXPECT_EQ(an.cells[2].counts.any.answered(), 3);
    EXPECT_DOUBLE_EQ(an.cells[2].counts.any.mcgurkRate(), 0.0);

    // Per tuple: bee-gee-dee real 720x576 = a dee, b d -> 2 of 2.
    const auto row = std::find_if(an.tuples.begin(), an.tuples.end(), [](const TupleRow& r) {
        return r.tuple == "bee-gee-dee" && r.type == VideoType::Real && r.size == "720x576";
    });
    ASSERT_NE(row, an.tuples.end());
    EXPECT_EQ(row->counts.any.mcgurk, 2);
    EXPECT_EQ(an.tuples.size(), 8u);
    EXPECT_EQ(an.tuples.front().tuple, "bee-gee-dee");  // table order

    // Per participant: a's real clips dee, bee, tee, tee -> 3 McGurk of 4.
    ASSERT_EQ(an.participants.size(), 2u);
    EXPECT_EQ(an.participants[0].real.any.mcgurk, 3);
    EXPECT_EQ(an.participants[0].synthetic.any.mcgurk, 1);   // thee
    EXPECT_EQ(an.participants[0].synthetic.any.skipped, 1);
    EXPECT_EQ(an.participants[0].replays, 4);  // every odd trial replayed once
    EXPECT_EQ(an.participants[1].synthetic.expected.other, 1);  // kay
    EXPECT_EQ(an.participants[0].closing.noticed, "the sound did not always match");
    EXPECT_TRUE(an.unlisted.empty());
    // Two participants with every cell answered: the ANOVA runs on both schemes.
    EXPECT_TRUE(an.anovaAny.computed);
    EXPECT_TRUE(an.anovaExpected.computed);
    EXPECT_TRUE(an.anovaAny.excluded.empty());
    EXPECT_TRUE(an.turing.empty());
}

TEST(McGurkAnalysis, ParticipantWithAnEmptyCellIsLeftOutOfTheAnova)
{
    std::vector<Results> all;
    for (const char* p : {"a", "b", "c"})
        all.push_back(parseResults(resultsJson(p, trialsFor({"dee", "bee", "dee", "bee", "tee", "pee", "tee", "pee"})), std::string(p) + ".json"));
    // d skipped both small synthetic clips.
    all.push_back(parseResults(resultsJson("d", trialsFor({"dee", "bee", "dee", "", "tee", "pee", "tee", ""})), "d.json"));
    const Analysis an = analyse(gridTable(), all);
    EXPECT_EQ(an.skipped, 2);
    EXPECT_EQ(an.anovaAny.excluded, std::vector<std::string>{"d"});
    EXPECT_TRUE(an.anovaAny.computed);
    EXPECT_EQ(an.anovaAny.anova.subjects, 3);
}

TEST(McGurkAnalysis, UnlistedAnswersAreCollectedForReview)
{
    std::vector<std::string> answers(8, "dee");
    answers[0] = "Zebra";
    answers[1] = "zebra!";
    const Analysis an = analyse(gridTable(), {parseResults(resultsJson("a", trialsFor(answers)), "a.json")});
    ASSERT_EQ(an.unlisted.size(), 1u);  // "dee" is listed for pee-kay-tee (voicing ignored)
    EXPECT_EQ(an.unlisted[0].tuple, "bee-gee-dee");
    EXPECT_EQ(an.unlisted[0].answer, "zebra");
    EXPECT_EQ(an.unlisted[0].count, 2);
}

TEST(McGurkAnalysis, ManifestCountsMissingTrialsAndChecksOrder)
{
    Manifest m = smallManifest();
    std::vector<std::string> trials;
    for (const Stimulus& s : m.stimuli)
        if (s.block == Block::McGurk && !s.practice) trials.push_back(s.id);
    const auto stimulusOf = [&](const std::string& id) {
        return *std::find_if(m.stimuli.begin(), m.stimuli.end(), [&](const Stimulus& s) { return s.id == id; });
    };
    // The seeded order, cut short after 9 of 12 trials.
    const std::vector<int> order = seededOrder(orderSeed("p7", "trials"), int(trials.size()));
    std::vector<FakeTrial> shown;
    for (size_t k = 0; k < 9; ++k) {
        const Stimulus s = stimulusOf(trials[size_t(order[k])]);
        shown.push_back({s.id, s.tuple, toString(s.type), s.size, "dee"});
    }
    Results r = parseResults(resultsJson("p7", shown), "p7.json");
    Analysis an = analyse(gridTable(), {r}, &m);
    EXPECT_EQ(an.participants[0].missing, 3);
    EXPECT_TRUE(an.participants[0].orderMatches);
    std::swap(shown[0], shown[1]);
    r = parseResults(resultsJson("p7", shown), "p7.json");
    an = analyse(gridTable(), {r}, &m);
    EXPECT_FALSE(an.participants[0].orderMatches);
}

TEST(McGurkAnalysis, TuringBlockDetectionAgainstChancePerSize)
{
    // 10 synthetic + 10 real judgements at 720x576: 8 + 6 correct; 2 at
    // 72x75: 1 correct, 1 skipped.
    std::string turing;
    int k = 0;
    const auto add = [&](const char* type, const char* size, const char* answer, int confidence) {
        turing += std::string(k ? ",\n" : "\n") + "{\"index\": " + std::to_string(k) + ", \"stimulus\": \"t" + std::to_string(k) +
                  "\", \"type\": \"" + type + "\", \"size\": \"" + size + "\", \"answer\": " + answer +
                  ", \"confidence\": " + (confidence ? std::to_string(confidence) : "null") + "}";
        ++k;
    };
    for (int i = 0; i < 10; ++i) add("synthetic", "720x576", i < 8 ? "\"computer\"" : "\"real\"", 4);
    for (int i = 0; i < 10; ++i) add("real", "720x576", i < 6 ? "\"real\"" : "\"computer\"", 2);
    add("real", "72x75", "\"real\"", 0);
    add("synthetic", "72x75", "null", 0);
    const Results r = parseResults(resultsJson("p", trialsFor(std::vector<std::string>(8, "dee")), turing), "p.json");
    const Analysis an = analyse(gridTable(), {r});
    ASSERT_EQ(an.turing.size(), 3u);
    EXPECT_EQ(an.turing[0].size, "72x75");
    EXPECT_EQ(an.turing[0].answered, 1);
    EXPECT_EQ(an.turing[0].skipped, 1);
    EXPECT_TRUE(std::isnan(an.turing[0].meanConfidence));
    const TuringRow& large = an.turing[1];
    EXPECT_EQ(large.size, "720x576");
    EXPECT_EQ(large.answered, 20);
    EXPECT_EQ(large.correct, 14);
    EXPECT_EQ(large.synthCalledComputer, 8);
    EXPECT_EQ(large.realCalledComputer, 4);
    EXPECT_DOUBLE_EQ(large.meanConfidence, 3.0);
    // SciPy: binomtest(14, 20).pvalue = 0.11531829833984375
    EXPECT_NEAR(large.test.pTwoSided, 0.11531829833984375, 1e-12);
    EXPECT_NEAR(large.test.pGreater, 0.057659149169921875, 1e-12);
    EXPECT_EQ(an.turing[2].size, "all");
    EXPECT_EQ(an.turing[2].correct, 15);
    EXPECT_EQ(an.turing[2].answered, 21);
}

}  // namespace
}  // namespace hf::eval::mcgurk

namespace hf::eval {
namespace {

// ---- statistics ------------------------------------------------------------

// McGurk responses out of 10 per cell: subject × type (real, synthetic) ×
// size (small, medium, large).
const std::vector<std::vector<std::vector<double>>> kAnovaData = {
    {{4, 7, 8}, {3, 3, 4}},  {{5, 8, 9}, {2, 4, 3}}, {{3, 6, 6}, {3, 2, 4}},
    {{6, 9, 10}, {4, 5, 5}}, {{2, 5, 7}, {1, 2, 2}}, {{5, 6, 8}, {3, 4, 3}},
};

TEST(RmAnova, MatchesStatsmodelsAnovaRM)
{
    // statsmodels 0.13.5, scipy 1.10:
    //   AnovaRM(df, 'y', 'subject', within=['type', 'size']).fit().anova_table
    //   type       F = 98.45454545454547  (1, 5)   p = 0.00017745043015125782
    //   size       F = 65.00000000000003  (2, 10)  p = 1.8593443208187024e-06
    //   type:size  F = 15.000000000000007 (2, 10)  p = 0.0009765624999999984
    const RmAnova2 r = rmAnova2(kAnovaData);
    EXPECT_EQ(r.subjects, 6);
    EXPECT_NEAR(r.a.f, 98.45454545454547, 1e-9);
    EXPECT_EQ(r.a.df, 1);
    EXPECT_EQ(r.a.dfError, 5);
    EXPECT_NEAR(r.a.p, 0.00017745043015125782, 1e-15);
    EXPECT_NEAR(r.b.f, 65.0, 1e-9);
    EXPECT_EQ(r.b.df, 2);
    EXPECT_EQ(r.b.dfError, 10);
    EXPECT_NEAR(r.b.p, std::pow(14.0, -5), 1e-17);  // (1 + 2·65/10)^(-10/2)
    EXPECT_NEAR(r.ab.f, 15.0, 1e-9);
    EXPECT_EQ(r.ab.dfError, 10);
    EXPECT_NEAR(r.ab.p, 1.0 / 1024, 1e-15);  // (1 + 2·15/10)^(-5)
    // By hand: type means 114/18 and 57/18, grand mean 171/36 = 4.75, so
    // SS_type = 18 · 2 · (19/12)² = 90.25.
    EXPECT_NEAR(r.grandMean, 4.75, 1e-12);
    EXPECT_NEAR(r.a.ss, 90.25, 1e-9);
    EXPECT_GT(r.a.partialEta2, 0.95);
}

TEST(RmAnova, GreenhouseGeisserMatchesBoxsFormula)
{
    // numpy 1.24, Box's double-centred covariance S* of the k levels:
    //   eps = trace(S*)^2 / ((k - 1) * sum(S*^2))
    //   size (subject means over type):          0.842105263157894
    //   type × size (real − synthetic per size): 0.5697674418604652
    const RmAnova2 r = rmAnova2(kAnovaData);
    EXPECT_DOUBLE_EQ(r.a.epsilonGG, 1.0);
    EXPECT_NEAR(r.b.epsilonGG, 0.842105263157894, 1e-12);
    EXPECT_NEAR(r.ab.epsilonGG, 0.5697674418604652, 1e-12);
}

TEST(RmAnova, DegenerateAndInvalidInput)
{
    // No error variance and no effect: F undefined.
    const std::vector<std::vector<std::vector<double>>> flat(3, {{1, 1}, {1, 1}});
    const RmAnova2 r = rmAnova2(flat);
    EXPECT_TRUE(std::isnan(r.a.f));
    EXPECT_TRUE(std::isnan(r.a.p));
    // An effect with no error variance at all: every subject the same.
    const std::vector<std::vector<std::vector<double>>> exact(3, {{1, 2}, {3, 4}});
    const RmAnova2 e = rmAnova2(exact);
    EXPECT_TRUE(std::isinf(e.a.f));
    EXPECT_EQ(e.a.p, 0.0);
    EXPECT_THROW(rmAnova2({{{1, 2}, {3, 4}}}), InvalidArgument);  // one subject
    EXPECT_THROW(rmAnova2({{{1, 2}}, {{3, 4}}}), InvalidArgument);  // one level of A
    EXPECT_THROW(rmAnova2({{{1, 2}, {3, 4}}, {{1, 2}, {3}}}), InvalidArgument);
    EXPECT_THROW(rmAnova2({{{1, 2}, {3, 4}}, {{1, 2}, {3, std::nan("")}}}), InvalidArgument);
}

TEST(BinomialTest, MatchesRAndScipy)
{
    // binom.test(7, 10)$p.value = 0.34375 (= 352/1024)
    EXPECT_NEAR(binomialTest(7, 10).pTwoSided, 0.34375, 1e-14);
    // binom.test(9, 10)$p.value = 0.02148438 (= 22/1024)
    EXPECT_NEAR(binomialTest(9, 10).pTwoSided, 22.0 / 1024, 1e-14);
    // R's ?binom.test example: binom.test(682, 925, p = 0.75), p-value = 0.3825;
    // SciPy binomtest(682, 925, 0.75).pvalue = 0.38249155957485176
    EXPECT_NEAR(binomialTest(682, 925, 0.75).pTwoSided, 0.38249155957485176, 1e-10);
    // binomtest(3, 30, 0.25).pvalue = 0.059042966603656336 (asymmetric tails)
    EXPECT_NEAR(binomialTest(3, 30, 0.25).pTwoSided, 0.059042966603656336, 1e-12);
    // binomtest(14, 20, alternative='greater').pvalue = 0.057659149169921875
    const BinomialTest t = binomialTest(14, 20);
    EXPECT_NEAR(t.pGreater, 0.057659149169921875, 1e-14);
    EXPECT_NEAR(t.pLess, 1 - 0.057659149169921875 + 38760.0 / 1048576, 1e-14);  // P(X <= 14) = 1 − P(X ≥ 14) + P(X = 14)
    EXPECT_DOUBLE_EQ(t.rate, 0.7);
    EXPECT_DOUBLE_EQ(binomialTest(5, 10).pTwoSided, 1.0);
    EXPECT_DOUBLE_EQ(binomialTest(0, 0).pTwoSided, 1.0);
    EXPECT_THROW(binomialTest(11, 10), InvalidArgument);
    EXPECT_THROW(binomialTest(1, 10, 1.5), InvalidArgument);
}

}  // namespace
}  // namespace hf::eval
