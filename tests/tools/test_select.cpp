// `hierface select` run as a user would on a 3-clip synthetic speaker's
// model: one table row per (model, energy, k), a held-out clip that is not
// among the fit ones, progress per fit, a page with every fit's figures and
// a PNG plot that decodes (reports/select.py, skipped without matplotlib
// unless CI=true), and bad input failing with one sentence.
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace fsys = std::filesystem;

namespace {

using hf::test::runTool;

const hf::test::ToolModel& model()
{
    static const hf::test::ToolModel m = hf::test::buildToolModel("tool-select", "model2", 3);
    return m;
}

std::vector<std::map<std::string, std::string>> readCsv(const std::string& path)
{
    std::ifstream in(path);
    std::string line;
    std::vector<std::string> header;
    std::vector<std::map<std::string, std::string>> rows;
    while (std::getline(in, line)) {
        std::vector<std::string> fields;
        std::stringstream s(line);
        std::string f;
        while (std::getline(s, f, ',')) fields.push_back(f);
        if (header.empty()) {
            header = fields;
            continue;
        }
        std::map<std::string, std::string> row;
        for (size_t i = 0; i < header.size() && i < fields.size(); ++i) row[header[i]] = fields[i];
        rows.push_back(row);
    }
    return rows;
}

}  // namespace

TEST(Select, WritesTheTableAndPlotOverKAndEnergy)
{
    ASSERT_TRUE(model().error.empty()) << model().error;
    const std::string out = model().dir + "/select";
    const auto r = runTool("select " + model().path + " -o " + out +
                               " --states 1,3,6 --energies 0.6,0.95 --restarts 2 --iterations 8 --holdout-every 3",
                           model().dir);
    if (hf::test::havePythonModule("matplotlib")) {
        ASSERT_EQ(r.status, 0) << r.err;  // else the report's page fails, after its data
    }
    for (int k = 1; k <= 12; ++k)
        EXPECT_NE(r.err.find("select: [" + std::to_string(k) + "/12]"), std::string::npos) << "fit " << k << ": " << r.err;
    EXPECT_NE(r.out.find("2 fit sentences, 1 held out"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("restart 2/2"), std::string::npos) << r.err;

    const auto rows = readCsv(out + "/select.csv");
    ASSERT_EQ(rows.size(), 12u);
    std::map<std::string, int> dimsOf;
    for (const auto& row : rows) {
        const double train = std::stod(row.at("train_nll")), worst = std::stod(row.at("worst_restart_train_nll")),
                     held = std::stod(row.at("heldout_nll"));
        EXPECT_TRUE(std::isfinite(train) && std::isfinite(held)) << row.at("model") << " k " << row.at("k");
        EXPECT_GE(worst, train - 1e-9);  // the best restart is reported
        if (dimsOf.count(row.at("energy"))) {
            EXPECT_EQ(dimsOf[row.at("energy")], std::stoi(row.at("dims")));
        }
        dimsOf[row.at("energy")] = std::stoi(row.at("dims"));
    }
    EXPECT_LT(dimsOf.at("0.6"), dimsOf.at("0.95"));  // more energy, more modes
    // More components fit the fit frames better (GMM, k 1 → 6, either energy).
    for (const char* e : {"0.6", "0.95"}) {
        double k1 = 0, k6 = 0;
        for (const auto& row : rows) {
            if (row.at("model") != "gmm" || row.at("energy") != e) continue;
            if (row.at("k") == "1") k1 = std::stod(row.at("train_nll"));
            if (row.at("k") == "6") k6 = std::stod(row.at("train_nll"));
        }
        EXPECT_LT(k6, k1) << "energy " << e;
    }

    std::ifstream md(out + "/select.md");
    const std::string text((std::istreambuf_iterator<char>(md)), {});
    EXPECT_NE(text.find("held out (the clips at positions N, 2N, ... of the model's training list, N = 3: "),
              std::string::npos) << text;
    EXPECT_NE(text.find("plateau k"), std::string::npos) << text;
    std::ifstream js(out + "/select.json");
    const std::string json((std::istreambuf_iterator<char>(js)), {});
    EXPECT_NE(json.find("\"plateau_k\""), std::string::npos) << json;

    HF_REQUIRE_PYTHON_MODULE("matplotlib");
    std::ifstream page(out + "/index.html");
    const std::string html((std::istreambuf_iterator<char>(page)), {});
    EXPECT_NE(html.find("src=\"select.png\""), std::string::npos);
    // Every fit's held-out figure, as select.md has it (4 decimals).
    for (const auto& row : rows) {
        char held[32];
        std::snprintf(held, sizeof held, "%.4f", std::stod(row.at("heldout_nll")));
        EXPECT_NE(html.find(std::string("<td class=\"num\">") + held + "</td>"), std::string::npos) << held;
    }
    const cv::Mat png = cv::imread(out + "/select.png");
    ASSERT_FALSE(png.empty());
    EXPECT_LE(png.cols, 1200) << "fits the page";
    cv::Mat blue;
    cv::extractChannel(png, blue, 0);
    EXPECT_GT(cv::countNonZero(blue < 128), 2000) << "a blank plot";
    // Two panels (HMM and GMM): taller than the plot of one model.
    const std::string one = model().dir + "/select-gmm";
    ASSERT_EQ(runTool("select " + model().path + " -o " + one + " --models gmm --states 1,3 --energies 0.6 --restarts 1 "
                      "--iterations 4 --holdout-every 3", model().dir).status, 0);
    const cv::Mat single = cv::imread(one + "/select.png");
    ASSERT_FALSE(single.empty());
    EXPECT_GT(png.rows, single.rows + single.rows / 2);
    EXPECT_EQ(png.cols, single.cols);
}

TEST(Select, BadInputFailsWithOneSentence)
{
    ASSERT_TRUE(model().error.empty()) << model().error;
    const std::string out = model().dir + "/bad-select";
    const std::string base = "select " + model().path + " -o " + out;
    struct Case {
        std::string args, named;
    };
    for (const Case& c : std::vector<Case>{{base + " --states 0,4", "--states"},
                                           {base + " --energies 0.5,1.5", "--energies"},
                                           {base + " --models hmm,lda", "lda"},
                                           {base + " --holdout-every 1", "--holdout-every"},
                                           {base + " --holdout-every 4", "too few"},
                                           {base + " --states 100000 --holdout-every 3", "fewer than k"},
                                           {"select " + model().dir + "/none.hface -o " + out, "none.hface"},
                                           {"select " + model().path, "-o DIR"}}) {
        const auto r = runTool(c.args, model().dir);
        EXPECT_NE(r.status, 0) << c.args;
        EXPECT_NE(r.err.find(c.named), std::string::npos) << c.args << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    EXPECT_FALSE(fsys::exists(out + "/select.csv"));
}
