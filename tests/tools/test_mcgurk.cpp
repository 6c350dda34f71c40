// `hierface mcgurk` run as a user would. stimuli: on a synthetic speaker's
// corpus (its exact word alignments and landmarks) and a small model with
// /synth, every clip of a tuple table built from the corpus's words is made
// at the three sizes (odd sides padded to even) with sound, the manifest
// passes the library's checks and the folder holds the web runner; missing
// words fail before any work with one sentence naming them all; a model
// without /synth fails clearly. analyse: result files written here give
// known rates in analysis.json and the CSV, and the report's index.html and
// PNGs (skipped without matplotlib unless CI=true); a broken file is named
// with its line. serve: the folder is served on localhost. GRID: the
// default grid-letters table from GRID s1 (skips without GRID unless CI=true;
// about a minute, the synthetic speaker's model re-dubbing GRID footage).
#include "hierface/core/paths.hpp"
#include "hierface/eval/mcgurk.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/track/landmark_tracker.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fsys = std::filesystem;
using namespace hf::eval::mcgurk;
using hf::test::runTool;

namespace {

const hf::test::ToolModel& model()
{
    static const hf::test::ToolModel m = hf::test::buildSynthToolModel("mcgurk-model", "model2");
    return m;
}

#define REQUIRE_MODEL() ASSERT_TRUE(model().error.empty()) << model().error

const std::string kHeader = "id\taudio\tvideo\tmcgurk\trole\tany_audio\tany_mcgurk\texpected_audio\texpected_mcgurk\tsource\n";

std::string tupleRow(const std::string& audio, const std::string& video, const std::string& mcgurk, bool practice)
{
    return audio + "-" + video + "-" + mcgurk + "\t" + audio + "\t" + video + "\t" + mcgurk + "\t" +
           (practice ? "practice" : "trial") + "\t" + audio + "\t" + mcgurk + "\t" + audio + "\t" + mcgurk + "\ttest\n";
}

// Two trial and two practice tuples on words the synthetic corpus says.
std::string corpusTuples()
{
    std::vector<std::string> words;
    for (const auto& e : fsys::directory_iterator(model().dir + "/corpus/align")) {
        std::istringstream in(hf::readTextFile(e.path().string()));
        long a = 0, b = 0;
        for (std::string w; in >> a >> b >> w;)
            if (w != "sil" && w != "sp" && std::find(words.begin(), words.end(), w) == words.end()) words.push_back(w);
    }
    EXPECT_GE(words.size(), 8u);
    if (words.size() < 8) return "";
    return kHeader + tupleRow(words[0], words[1], "fusa", false) + tupleRow(words[2], words[3], "fusb", false) +
           tupleRow(words[4], words[5], "fusc", true) + tupleRow(words[6], words[7], "fusd", true);
}

struct Stimuli {
    std::string dir, error;
};

const Stimuli& stimuli()
{
    static const Stimuli s = [] {
        Stimuli r;
        if (!model().error.empty()) return r;
        const std::string tuples = hf::test::writeScratchFile("mcgurk", "corpus-tuples.tsv", corpusTuples());
        r.dir = hf::test::scratchDir("mcgurk-stimuli") + "/stim";
        const auto t = runTool("mcgurk stimuli --model " + model().path + " --corpus " + model().dir + "/corpus --tuples " +
                                   tuples + " --landmarks " + model().dir + "/corpus/truth --turing -o " + r.dir,
                               hf::test::scratchDir("mcgurk-stimuli-run"));
        if (t.status != 0) r.error = "hierface mcgurk stimuli failed: " + t.err + t.out;
        return r;
    }();
    return s;
}

// Every stimulus of the folder's manifest: a file of its size (rounded up
// to even) with sound; returns the manifest.
Manifest checkFolder(const std::string& dir, const std::string& tuplesName)
{
    const Manifest m = loadManifest(dir + "/manifest.json");
    EXPECT_NO_THROW(checkManifest(m, loadTuples(dir + "/" + tuplesName)));
    for (const char* f : {"index.html", "mcgurk.js", "mcgurk.css", "manifest.js"})
        EXPECT_TRUE(fsys::is_regular_file(dir + "/" + f)) << f;
    EXPECT_EQ(hf::readTextFile(dir + "/manifest.js"), manifestScript(m));
    for (const Stimulus& s : m.stimuli) {
        const std::string file = dir + "/" + s.file;
        EXPECT_TRUE(fsys::is_regular_file(file)) << file;
        if (!fsys::is_regular_file(file)) continue;
        const hf::gst::ClipInfo info = hf::gst::probeClip(file);
        const int w = std::stoi(s.size), h = std::stoi(s.size.substr(s.size.find('x') + 1));
        EXPECT_EQ(info.width, w + w % 2) << file;
        EXPECT_EQ(info.height, h + h % 2) << file;
        EXPECT_TRUE(info.hasAudio) << file;
        EXPECT_GT(info.duration, 0.3) << file;
    }
    return m;
}

TEST(McGurkStimuli, MakesEveryClipAtTheThreeSizesWithAManifestTheLibraryAccepts)
{
    REQUIRE_MODEL();
    ASSERT_TRUE(stimuli().error.empty()) << stimuli().error;
    const Manifest m = checkFolder(stimuli().dir, "corpus-tuples.tsv");
    std::map<std::string, int> count;  // block/practice -> clips
    std::set<std::string> sizes;
    for (const Stimulus& s : m.stimuli) {
        ++count[std::string(toString(s.block)) + (s.practice ? "/practice" : "")];
        if (s.block == Block::McGurk && !s.practice) sizes.insert(s.size);
    }
    EXPECT_EQ(count["mcgurk"], 2 * 2 * 3);  // 2 trial tuples x real, synthetic x 3 sizes
    EXPECT_EQ(count["mcgurk/practice"], 2);
    EXPECT_EQ(sizes, (std::set<std::string>{"72x75", "361x289", "720x576"}));
    EXPECT_EQ(count["turing"] % 2, 0);
    EXPECT_GE(count["turing"], 2);
}

TEST(McGurkStimuli, MissingWordsFailAtOnceNamingThemAll)
{
    REQUIRE_MODEL();
    const std::string tuples = hf::test::writeScratchFile(
        "mcgurk", "missing.tsv", kHeader + tupleRow("zebra", "quokka", "fusa", false) + tupleRow("bin", "wombat", "x", true));
    const std::string dir = hf::test::scratchDir("mcgurk-missing");
    const auto r = runTool("mcgurk stimuli --model " + model().path + " --corpus " + model().dir + "/corpus --tuples " +
                               tuples + " -o " + dir + "/stim",
                           dir);
    EXPECT_EQ(r.status, 1);
    for (const char* w : {"'quokka' (zebra-quokka-fusa)", "'zebra' (zebra-quokka-fusa)", "'wombat' (bin-wombat-x)"})
        EXPECT_NE(r.err.find(w), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fsys::exists(dir + "/stim"));
}

TEST(McGurkStimuli, AModelWithoutSynthIsAClearError)
{
    const auto m = hf::test::buildToolModel("mcgurk-nosynth", "model2", 2);
    ASSERT_TRUE(m.error.empty()) << m.error;
    std::string word;
    {
        std::istringstream in(hf::readTextFile(m.dir + "/corpus/align/" +
                                               fsys::directory_iterator(m.dir + "/corpus/align")->path().filename().string()));
        long a = 0, b = 0;
        in >> a >> b >> word >> a >> b >> word;  // the first word after the leading silence
    }
    const std::string ok = hf::test::writeScratchFile("mcgurk", "nosynth-ok.tsv", kHeader + tupleRow(word, word, "f", false));
    const auto r = runTool("mcgurk stimuli --model " + m.path + " --corpus " + m.dir + "/corpus --tuples " + ok + " -o " +
                               m.dir + "/stim",
                           m.dir);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("/synth"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    const auto missing = runTool("mcgurk stimuli --model " + m.dir + "/absent.hface --corpus " + m.dir + "/corpus --tuples " +
                                     ok + " -o " + m.dir + "/stim",
                                 m.dir);
    EXPECT_EQ(missing.status, 1);
    EXPECT_NE(missing.err.find("absent.hface"), std::string::npos) << missing.err;
}

// ---- analyse ---------------------------------------------------------------

const std::string kTable = kHeader + "bee-gee-dee\tbee\tgee\tdee\ttrial\tbee,b\tdee\tbee,b\tdee\tx\n" +
                           "em-en-en\tem\ten\ten\ttrial\tem,m\ten\tem,m\ten\tx\n";

// One participant's results: every tuple x type x size once, answering
// `real` on real clips and `synthetic` on synthetic ones.
std::string resultsJson(const std::string& participant, const std::string& real, const std::string& synthetic)
{
    nlohmann::ordered_json j{{"format", "hierface-mcgurk-results"}, {"version", 1}, {"participant", participant},
                             {"seed", orderSeed(participant, "trials")}};
    nlohmann::ordered_json trials = nlohmann::ordered_json::array();
    int k = 0;
    for (const char* tuple : {"bee-gee-dee", "em-en-en"})
        for (const char* type : {"real", "synthetic"})
            for (const char* size : {"72x75", "361x289", "720x576"})
                trials.push_back({{"index", k++}, {"stimulus", std::string(tuple) + "/" + type + "/" + size},
                                  {"tuple", tuple}, {"type", type}, {"size", size},
                                  {"answer", std::string(type) == "real" ? real : synthetic}, {"replays", 0}});
    j["trials"] = trials;
    return j.dump(2);
}

TEST(McGurkAnalyse, WritesTheKnownRatesAndTheReport)
{
    const std::string dir = hf::test::scratchDir("mcgurk-analyse");
    const std::string table = dir + "/t.tsv";
    hf::writeTextAtomically(table, kTable);
    // p1 hears the McGurk word on real clips ("dee" is McGurk for bee-gee-dee,
    // an unlisted answer for em-en-en) and the audio word on synthetic ones
    // ("bee" audio for the first tuple, "bee" unlisted = McGurk in the any scheme for the second).
    hf::writeTextAtomically(dir + "/p1.json", resultsJson("p1", "dee", "bee"));
    hf::writeTextAtomically(dir + "/p2.json", resultsJson("p2", "dee", "dee"));
    const auto r = runTool("mcgurk analyse " + dir + "/p1.json " + dir + "/p2.json --tuples " + table + " -o " + dir + "/out", dir);
    const bool haveMatplotlib = hf::test::havePythonModule("matplotlib");
    if (haveMatplotlib) {
        EXPECT_EQ(r.status, 0) << r.err;
    }
    const auto j = nlohmann::json::parse(hf::readTextFile(dir + "/out/analysis.json"));
    EXPECT_EQ(j["format"], "hierface-mcgurk-analysis");
    EXPECT_EQ(j["sizes"], (nlohmann::json{"72x75", "361x289", "720x576"}));
    for (const auto& c : j["cells"]) {
        EXPECT_EQ(c["any"]["clips"], 4);  // 2 tuples x 2 participants
        // real: every answer is "dee" -> McGurk in both tuples (any scheme);
        // synthetic: p1's "bee" is audio for bee-gee-dee only.
        EXPECT_DOUBLE_EQ(c["any"]["rate"].get<double>(), c["type"] == "real" ? 1.0 : 0.75) << c;
    }
    for (const auto& p : j["participants"])
        EXPECT_DOUBLE_EQ(p["synthetic"]["any"]["rate"].get<double>(), p["participant"] == "p1" ? 0.5 : 1.0);
    const std::string csv = hf::readTextFile(dir + "/out/tuples.csv");
    EXPECT_NE(csv.find("bee-gee-dee,synthetic,72x75,2,0,2,1,1,0.5000,"), std::string::npos) << csv;
    EXPECT_NE(hf::readTextFile(dir + "/out/participants.csv").find("p1,synthetic,6,0,6,3,3,0.5000,"), std::string::npos);

    HF_REQUIRE_PYTHON_MODULE("matplotlib");
    const std::string html = hf::readTextFile(dir + "/out/index.html");
    for (const char* png : {"by_size_any.png", "by_size_expected.png", "by_tuple_any.png", "by_tuple_expected.png",
                            "by_participant_any.png", "by_participant_expected.png"}) {
        EXPECT_NE(html.find(png), std::string::npos) << png;
        const std::string bytes = hf::readTextFile(dir + "/out/" + png);
        EXPECT_EQ(bytes.substr(0, 4), "\x89PNG") << png;
    }
    EXPECT_NE(html.find("white-space: nowrap"), std::string::npos);
}

TEST(McGurkAnalyse, ABrokenResultFileIsNamedWithItsLine)
{
    const std::string dir = hf::test::scratchDir("mcgurk-analyse-bad");
    hf::writeTextAtomically(dir + "/t.tsv", kTable);
    std::string text = resultsJson("p1", "dee", "bee");
    text.resize(text.size() / 2);  // a download cut short
    hf::writeTextAtomically(dir + "/cut.json", text);
    const auto r = runTool("mcgurk analyse " + dir + "/cut.json --tuples " + dir + "/t.tsv -o " + dir + "/out", dir);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find(dir + "/cut.json:"), std::string::npos) << r.err;
    EXPECT_FALSE(fsys::exists(dir + "/out/analysis.json"));
}

// ---- serve -----------------------------------------------------------------

TEST(McGurkServe, ServesTheFolderOnLocalhost)
{
    const std::string dir = hf::test::scratchDir("mcgurk-serve");
    const auto bad = runTool("mcgurk serve " + dir, dir);
    EXPECT_EQ(bad.status, 1);
    EXPECT_NE(bad.err.find("not a stimuli folder"), std::string::npos) << bad.err;
    hf::writeTextAtomically(dir + "/index.html", "<p>hello mcgurk</p>");
    hf::writeTextAtomically(dir + "/manifest.js", "window.HIERFACE_MCGURK_MANIFEST = {};");
    const int port = 20000 + int(getpid() % 20000);
    const std::string cmd = hf::test::toolPath() + " mcgurk serve " + dir + " --port " + std::to_string(port) + " > " + dir +
                            "/serve.out 2>&1 & pid=$!; for i in $(seq 50); do /usr/bin/python3 -c \"import urllib.request,sys;"
                            "sys.stdout.write(urllib.request.urlopen('http://127.0.0.1:" + std::to_string(port) +
                            "/index.html').read().decode())\" > " + dir + "/page.txt 2>/dev/null && break; sleep 0.2; done; "
                            "kill $pid; wait $pid";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
    EXPECT_EQ(hf::readTextFile(dir + "/page.txt"), "<p>hello mcgurk</p>");
    EXPECT_NE(hf::readTextFile(dir + "/serve.out").find("http://127.0.0.1:" + std::to_string(port) + "/index.html"),
              std::string::npos);
}

// ---- GRID ------------------------------------------------------------------

TEST(McGurkGrid, MakesTheGridLetterStimuliFromGridS1)
{
    HF_REQUIRE_GRID();
    HF_REQUIRE_FILE(hf::track::kDefaultPredictorPath);
    REQUIRE_MODEL();
    // The synthetic speaker's model re-dubs GRID's footage: the wrong face
    // (the fit warnings say so), but every step a GRID model takes.
    const std::string dir = hf::test::scratchDir("mcgurk-grid");
    const auto r = runTool("mcgurk stimuli --model " + model().path + " --corpus " + hf::test::gridDir() + " -o " + dir + "/stim", dir);
    ASSERT_EQ(r.status, 0) << r.err;
    const Manifest m = checkFolder(dir + "/stim", "grid-letters.tsv");
    EXPECT_EQ(m.stimuli.size(), 6u * 2 * 3 + 2);  // 6 trial tuples x 2 types x 3 sizes + 2 practice
    EXPECT_NE(r.out.find("word 'bee': "), std::string::npos) << r.out;
}

}  // namespace
