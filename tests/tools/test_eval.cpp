// `hierface eval --folds N` run as a user would on a 6-clip synthetic
// speaker: sentence-disjoint folds of the training list, a report per fold
// and a pooled one whose per-sentence figures are exactly the folds' put
// together, the model file left as it was (/synth is retrained in memory),
// the data of each report's figures, the page (reports/eval.py, skipped
// without matplotlib unless CI=true) showing summary.json's figures and
// linking every sentence's plot, and bad fold settings failing with one
// sentence.
#include "hierface/io/model_file.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

namespace fsys = std::filesystem;

namespace {

using hf::test::runTool;

const hf::test::ToolModel& model()
{
    static const hf::test::ToolModel m = hf::test::buildToolModel("tool-eval", "model2", 6);
    return m;
}

nlohmann::json readJson(const std::string& path)
{
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

std::string trainList()
{
    const std::string path = model().dir + "/train.txt";
    std::ofstream out(path);
    for (const auto& clip : hf::test::toolModelClips(model())) out << fsys::path(clip).stem().string() << "\n";
    return path;
}

std::string readAll(const std::string& path)
{
    std::ifstream in(path);
    return std::string((std::istreambuf_iterator<char>(in)), {});
}

// "0.023 ± 0.004": a table cell of the page, as summary.json has the figure.
std::string meanSd(const nlohmann::json& config, const std::string& metric)
{
    const auto& mean = config["mean"][metric];
    const auto& sd = config["sd"][metric];
    if (mean.is_null()) return "\u2013";
    char b[64];
    std::snprintf(b, sizeof b, "%.3f \u00b1 ", mean.get<double>());
    if (sd.is_null()) return b + std::string("\u2013");
    std::snprintf(b + std::strlen(b), sizeof b - std::strlen(b), "%.3f", sd.get<double>());
    return b;
}

// The report in `dir`: trajectories.json has every sentence of summary.json
// with the truth's and each configuration's first modes; the page shows
// every configuration's figures and links each sentence's plot.
void expectReport(const std::string& dir)
{
    SCOPED_TRACE(dir);
    const auto summary = readJson(dir + "/summary.json");
    const auto traj = readJson(dir + "/trajectories.json");
    ASSERT_EQ(traj["sentences"].size(), summary["sentences"].size());
    EXPECT_EQ(traj["configs"].size(), summary["configs"].size());
    for (size_t i = 0; i < traj["sentences"].size(); ++i) {
        const auto& s = traj["sentences"][i];
        EXPECT_EQ(s["id"], summary["sentences"][i]);
        ASSERT_FALSE(s["truth_c"].empty());
        EXPECT_LE(s["truth_c"].size(), 3u);
        for (const auto& c : s["configs"]) {
            ASSERT_EQ(c["c"].size(), s["truth_c"].size()) << c["name"];
            EXPECT_EQ(c["c"][0].size(), s["truth_c"][0].size()) << c["name"] << ": one value per video frame";
            EXPECT_EQ(c["opening_frames"].size(), c["opening_synth_px"].size()) << c["name"];
        }
    }
    if (!hf::test::havePythonModule("matplotlib")) return;  // the callers require it
    const std::string html = readAll(dir + "/index.html");
    for (const auto& [name, config] : summary["configs"].items()) {
        for (const auto& [metric, value] : config["mean"].items()) {
            const std::string cell = "<td class=\"num\">" + meanSd(config, metric) + "</td>";
            EXPECT_NE(html.find(cell), std::string::npos) << name << " " << metric << ": " << cell;
        }
    }
    EXPECT_EQ(html.find("judge r0"), std::string::npos) << "eval has no judge figures";
    for (const auto& id : summary["sentences"]) {
        const std::string png = "plots/" + id.get<std::string>() + ".png";
        EXPECT_NE(html.find("src=\"" + png + "\""), std::string::npos) << png;
        const std::string bytes = readAll(dir + "/" + png);
        EXPECT_EQ(bytes.substr(0, 4), "\x89PNG") << png;
        EXPECT_GT(bytes.size(), 20000u) << png << ": four panels of lines";
    }
}

std::string evalArgs(const std::string& report)
{
    const std::string corpus = model().dir + "/corpus";
    return "eval --corpus " + corpus + " --train " + trainList() + " --model " + model().path + " --landmarks " + corpus +
           "/truth --report " + report + " --states 4 --clusters 4 --restarts 1 --iterations 3";
}

}  // namespace

TEST(EvalFolds, ReportsEachFoldAndThePooledFigures)
{
    ASSERT_TRUE(model().error.empty()) << model().error;
    const std::string report = model().dir + "/cv";
    const auto r = runTool(evalArgs(report) + " --folds 2", model().dir);
    const bool haveMatplotlib = hf::test::havePythonModule("matplotlib");
    if (haveMatplotlib) {
        ASSERT_EQ(r.status, 0) << r.err;
    } else {
        EXPECT_NE(r.err.find("matplotlib"), std::string::npos) << r.err;  // after every fold's data
    }
    EXPECT_NE(r.err.find("fold 1/2: 3 training sentences, 3 test sentences"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("fold 2/2: 3 training sentences, 3 test sentences"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("hmcm: restart 1 iteration 3"), std::string::npos) << "retrained per fold: " << r.err;
    EXPECT_FALSE(hf::io::ModelReader(model().path).has("/synth")) << "the model file was changed";

    const auto pooled = readJson(report + "/summary.json");
    const auto f1 = readJson(report + "/fold-1/summary.json"), f2 = readJson(report + "/fold-2/summary.json");
    ASSERT_EQ(f1["sentences"].size(), 3u);
    ASSERT_EQ(f2["sentences"].size(), 3u);
    std::set<std::string> inFolds;
    for (const auto* f : {&f1, &f2})
        for (const auto& id : (*f)["sentences"]) EXPECT_TRUE(inFolds.insert(id.get<std::string>()).second) << id << " in two folds";
    ASSERT_EQ(pooled["sentences"].size(), 6u);
    for (const char* config : {"default", "hmcm-thesis", "sam", "knn", "loudness"}) {
        for (const char* metric : {"luminance_rms", "opening_r0"}) {
            auto expect = f1["configs"][config]["per_sentence"][metric];
            for (const auto& v : f2["configs"][config]["per_sentence"][metric]) expect.push_back(v);
            EXPECT_EQ(pooled["configs"][config]["per_sentence"][metric], expect) << config << " " << metric;
        }
    }
    std::ifstream md(report + "/folds.md");
    const std::string text((std::istreambuf_iterator<char>(md)), {});
    for (const char* s : {"| 1 | 3 | default |", "| 2 | 3 | knn |", "Pooled over the folds (6 sentences)",
                          "Not retrained: the appearance model and the speech PCA"})
        EXPECT_NE(text.find(s), std::string::npos) << s << "\n" << text;
    for (const std::string& dir : {report + "/fold-1", report + "/fold-2", report}) expectReport(dir);

    HF_REQUIRE_PYTHON_MODULE("matplotlib");
    EXPECT_TRUE(fsys::exists(report + "/fold-2/index.html"));
    EXPECT_TRUE(fsys::exists(report + "/scores.png"));
}

TEST(EvalFolds, BadFoldSettingsFailWithOneSentence)
{
    ASSERT_TRUE(model().error.empty()) << model().error;
    const std::string report = model().dir + "/bad-cv";
    struct Case {
        std::string extra, named;
    };
    for (const Case& c : std::vector<Case>{{" --folds 1", "--folds"},
                                           {" --folds 4", "two sentences per fold"},
                                           {" --folds 2 --test " + trainList(), "--test"},
                                           {" --folds 2 --keep-synth", "--keep-synth"},
                                           {"", "--test"}}) {
        const auto r = runTool(evalArgs(report) + c.extra, model().dir);
        EXPECT_NE(r.status, 0) << c.extra;
        EXPECT_NE(r.err.find(c.named), std::string::npos) << c.extra << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    EXPECT_FALSE(fsys::exists(report + "/summary.json"));
}
