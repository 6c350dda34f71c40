// `hierface modes` and `hierface analyse` run as a user would, on a model 1
// built from a small synthetic corpus with exact landmarks: the mode grids
// have one row per mode and one column per step, change across the steps
// and show the node's mean rendering at 0; analyse finds the synthetic
// speaker's blinks (closing over 3 frames, reopening over 7) with those
// durations, and its page (reports/analyse.py, skipped without matplotlib
// unless CI=true) shows the printed figures and links every plot; bad input
// fails with one sentence.
#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

namespace fsys = std::filesystem;

namespace {

using hf::test::runTool;

std::string readAll(const std::string& path)
{
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

int lineCount(const std::string& s)
{
    return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

// Not a blank canvas: at least `n` strongly coloured pixels (plot lines).
int colouredPixels(const cv::Mat& img)
{
    cv::Mat hsv;
    cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
    std::vector<cv::Mat> ch;
    cv::split(hsv, ch);
    return cv::countNonZero(ch[1] > 100);
}

std::vector<std::string> pngsIn(const std::string& dir)
{
    std::vector<std::string> out;
    for (const auto& e : fsys::directory_iterator(dir))
        if (e.path().extension() == ".png") out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
}

class ModesTool : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        dir_ = hf::test::scratchDir("tool-modes");
        auto r = runTool("synthetic " + dir_ + "/corpus --clips 4 --seed 3", dir_);
        if (r.status != 0) {
            setupError_ = "synthetic failed: " + r.err;
            return;
        }
        r = runTool("build " + dir_ + "/corpus --no-synth -o " + dir_ + "/m1.hface --layout model1 --landmarks " + dir_ + "/corpus/truth", dir_);
        if (r.status != 0) setupError_ = "build failed: " + r.err;
    }
    void SetUp() override { ASSERT_TRUE(setupError_.empty()) << setupError_; }
    static std::string model() { return dir_ + "/m1.hface"; }

    static std::string dir_, setupError_;
};
std::string ModesTool::dir_, ModesTool::setupError_;

struct GridGeometry {
    int modes = 0, steps = 0;
    cv::Size cell, pitch;
    cv::Point origin;
};

// The geometry `hierface modes` reports for `node` on stdout.
bool parseGeometry(const std::string& out, const std::string& node, GridGeometry& g)
{
    const std::regex re("node " + node + ": (\\d+) modes x (\\d+) steps, cells (\\d+)x(\\d+) px from \\((\\d+),(\\d+)\\), pitch (\\d+)x(\\d+)");
    std::smatch m;
    if (!std::regex_search(out, m, re)) return false;
    g.modes = std::stoi(m[1]);
    g.steps = std::stoi(m[2]);
    g.cell = {std::stoi(m[3]), std::stoi(m[4])};
    g.origin = {std::stoi(m[5]), std::stoi(m[6])};
    g.pitch = {std::stoi(m[7]), std::stoi(m[8])};
    return true;
}

cv::Mat cellOf(const cv::Mat& img, const GridGeometry& g, int mode, int step)
{
    return img(cv::Rect(g.origin.x + step * g.pitch.width, g.origin.y + mode * g.pitch.height, g.cell.width, g.cell.height));
}

TEST_F(ModesTool, GridsHaveARowPerModeAndAColumnPerStepAndShowTheMeanAtZero)
{
    const std::string out = dir_ + "/modes";
    const auto r = runTool("modes " + model() + " -o " + out, dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    const hf::model::SpeakerModel m = hf::model::SpeakerModel::load(model());
    ASSERT_EQ(m.nodes.size(), 7u);
    const std::string html = readAll(out + "/index.html");
    for (const auto& n : m.nodes) {
        SCOPED_TRACE(n.name);
        const std::string png = out + "/" + n.name + ".png";
        ASSERT_TRUE(fsys::exists(png));
        EXPECT_NE(html.find("src=\"" + n.name + ".png\""), std::string::npos);
        GridGeometry g;
        ASSERT_TRUE(parseGeometry(r.out, n.name, g)) << r.out;
        const int k = std::min(3, n.appearance.modes());
        EXPECT_EQ(g.modes, k);
        EXPECT_EQ(g.steps, 7);
        const cv::Mat img = cv::imread(png, cv::IMREAD_COLOR);
        ASSERT_FALSE(img.empty());
        EXPECT_EQ(img.cols, g.origin.x + 7 * g.pitch.width);
        EXPECT_EQ(img.rows, g.origin.y + k * g.pitch.height);
        // The canvas holds the whole frame, upscaled x2.
        EXPECT_GE(g.cell.width, 2 * n.frameSize.width);
        EXPECT_GE(g.cell.height, 2 * n.frameSize.height);

        // Column 3 is c = 0 in every row: the node's mean, pixel for pixel
        // where the model has texture (eroded: border pixels blend with grey).
        cv::Mat patch, mask, big, bigMask;
        patch = n.renderShapeFree(Eigen::VectorXd::Zero(n.appearance.modes()));
        cv::erode(n.warp->mask(), mask, cv::Mat());
        cv::resize(patch, big, {}, 2, 2, cv::INTER_NEAREST);
        cv::resize(mask, bigMask, {}, 2, 2, cv::INTER_NEAREST);
        const cv::Mat mean0 = cellOf(img, g, 0, 3);
        cv::Mat cellF, bigF, maskF, score;
        mean0.convertTo(cellF, CV_32FC3);
        big.convertTo(bigF, CV_32FC3);
        cv::Mat m3[] = {bigMask, bigMask, bigMask};
        cv::merge(m3, 3, maskF);
        maskF.convertTo(maskF, CV_32FC3, 1.0 / 255);
        cv::matchTemplate(cellF, bigF, score, cv::TM_SQDIFF, maskF);
        cv::Point at;
        cv::minMaxLoc(score, nullptr, nullptr, &at);
        cv::Mat diff;
        cv::absdiff(mean0(cv::Rect(at, big.size())), big, diff);
        std::vector<cv::Mat> ch;
        cv::split(diff, ch);
        const cv::Mat worstChannel = cv::max(cv::max(ch[0], ch[1]), ch[2]);
        double worst = 0;
        cv::minMaxLoc(worstChannel, nullptr, &worst, nullptr, nullptr, bigMask);
        EXPECT_LE(worst, 2.0) << "the 0 column is not the mean rendering (best match at " << at << ")";

        for (int mode = 0; mode < k; ++mode) {
            SCOPED_TRACE("mode " + std::to_string(mode));
            EXPECT_EQ(cv::norm(cellOf(img, g, mode, 3), mean0, cv::NORM_INF), 0.0) << "c = 0 differs between rows";
            const double change = cv::norm(cellOf(img, g, mode, 0), cellOf(img, g, mode, 6), cv::NORM_L1) /
                                  (3.0 * g.cell.area());
            std::printf("  %s mode %d: mean |(-3 sd) - (+3 sd)| = %.2f grey levels\n", n.name.c_str(), mode, change);
            EXPECT_GT(change, 1.0) << "the -3 and +3 s.d. cells hardly differ";
            // Each side of the mean moves away from it.
            EXPECT_GT(cv::norm(cellOf(img, g, mode, 2), mean0, cv::NORM_L1), 0.0);
            EXPECT_GT(cv::norm(cellOf(img, g, mode, 4), mean0, cv::NORM_L1), 0.0);
        }
    }
    for (const auto& png : pngsIn(out)) EXPECT_NE(html.find("src=\"" + png + "\""), std::string::npos) << png;
    // The summary names the meanings found at build time.
    EXPECT_NE(html.find("eye-open"), std::string::npos);
    EXPECT_NE(html.find("mouth-open"), std::string::npos);
}

TEST_F(ModesTool, OneNodeAndCustomSteps)
{
    const std::string out = dir_ + "/modes-one";
    const auto r = runTool("modes " + model() + " --node mouth --modes 2 --steps -2,0,2 -o " + out, dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(pngsIn(out), std::vector<std::string>{"mouth.png"});
    GridGeometry g;
    ASSERT_TRUE(parseGeometry(r.out, "mouth", g)) << r.out;
    EXPECT_EQ(g.modes, 2);
    EXPECT_EQ(g.steps, 3);
    const cv::Mat img = cv::imread(out + "/mouth.png", cv::IMREAD_COLOR);
    EXPECT_EQ(img.cols, g.origin.x + 3 * g.pitch.width);
    EXPECT_EQ(img.rows, g.origin.y + 2 * g.pitch.height);
    const std::string html = readAll(out + "/index.html");
    EXPECT_NE(html.find("src=\"mouth.png\""), std::string::npos);
    EXPECT_EQ(html.find("eye_l.png"), std::string::npos);
}

TEST_F(ModesTool, AnalyseFindsTheSyntheticBlinksWithTheirDurations)
{
    const std::string out = dir_ + "/analyse";
    const auto r = runTool("analyse " + model() + " -o " + out, dir_);
    const bool haveMatplotlib = hf::test::havePythonModule("matplotlib");
    if (haveMatplotlib) {
        ASSERT_EQ(r.status, 0) << r.err;
    }
    std::printf("%s", r.out.c_str());
    const hf::model::SpeakerModel m = hf::model::SpeakerModel::load(model());

    // The truth: every blink of the synthetic speaker reaches full closure
    // (1.0) on exactly one frame, 3 frames after it starts closing.
    int trueBlinks = 0;
    for (const auto& e : fsys::directory_iterator(dir_ + "/corpus/truth")) {
        if (e.path().string().find(".params.csv") == std::string::npos) continue;
        std::ifstream in(e.path());
        std::string line;
        std::getline(in, line);
        while (std::getline(in, line)) {
            std::stringstream s(line);
            std::string field;
            for (int col = 0; col <= 6 && std::getline(s, field, ','); ++col)
                if (col == 6 && std::stod(field) > 0.999) ++trueBlinks;
        }
    }
    ASSERT_GE(trueBlinks, 2) << "the synthetic corpus should blink";

    const auto json = nlohmann::json::parse(readAll(out + "/analyse.json"));
    std::map<std::string, std::string> printed;  // node -> its printed onset and offset medians
    for (const char* node : {"eye_l", "eye_r"}) {
        SCOPED_TRACE(node);
        const std::regex re(std::string("blinks ") + node +
                            " .*: (\\d+) detected \\((\\d+) complete\\).*onset median ([0-9.]+) frames .*offset median ([0-9.]+) frames");
        std::smatch sm;
        ASSERT_TRUE(std::regex_search(r.out, sm, re)) << r.out;
        const int detected = std::stoi(sm[1]), complete = std::stoi(sm[2]);
        const double onset = std::stod(sm[3]), offset = std::stod(sm[4]);
        EXPECT_NEAR(detected, trueBlinks, 1) << "true blinks " << trueBlinks;
        EXPECT_GE(complete, 2);
        EXPECT_NEAR(onset, 3.0, 2.0);
        EXPECT_NEAR(offset, 7.0, 2.0);
        EXPECT_LT(onset, offset) << "eyes close faster than they open";
        printed[node] = std::string(sm[3]) + " " + std::string(sm[4]);
        // The report's data holds the printed figures and 4 clips' eye-open series with their blinks.
        for (const auto& n : json["nodes"]) {
            if (n["name"] != node) continue;
            EXPECT_EQ(n["blinks"]["detected"].get<int>(), detected);
            EXPECT_DOUBLE_EQ(n["blinks"]["onset_median"].get<double>(), onset);
            ASSERT_EQ(n["blinks"]["clips"].size(), 4u);
            int drawn = 0;
            for (const auto& c : n["blinks"]["clips"]) {
                EXPECT_EQ(c["t_s"].size(), c["eye_open_sd"].size());
                drawn += static_cast<int>(c["blinks"].size());
            }
            EXPECT_GE(drawn, 4) << "the clips with most blinks are shown";
        }
    }
    ASSERT_EQ(json["nodes"].size(), m.nodes.size());
    const std::string csv = readAll(out + "/blinks.csv");
    EXPECT_EQ(csv.rfind("node,clip,start_frame", 0), 0u);
    EXPECT_GE(lineCount(csv), 1 + 2 * 2);

    HF_REQUIRE_PYTHON_MODULE("matplotlib");
    const std::string html = readAll(out + "/index.html");
    for (const auto& [node, medians] : printed) {
        // The page's blink table shows the printed medians ("3.0 ... 7.0").
        const std::string onset = medians.substr(0, medians.find(' ')), offset = medians.substr(medians.find(' ') + 1);
        const std::regex row("<td>" + node + "</td>.*<td class=\"num\">" + onset + "</td>.*<td class=\"num\">" + offset + "</td>");
        EXPECT_TRUE(std::regex_search(html, row)) << node << " " << medians;
        const cv::Mat blinks = cv::imread(out + "/" + node + "-blinks.png", cv::IMREAD_COLOR);
        const cv::Mat modes = cv::imread(out + "/" + node + "-modes.png", cv::IMREAD_COLOR);
        ASSERT_FALSE(blinks.empty());
        EXPECT_LE(blinks.cols, 1200) << "fits the page";
        EXPECT_EQ(blinks.rows, modes.rows) << "one panel per clip, 4 clips in both";
        EXPECT_GT(colouredPixels(blinks), 2000);
        EXPECT_FALSE(cv::imread(out + "/" + node + "-durations.png").empty());
    }
    for (const auto& n : m.nodes) {
        const cv::Mat traj = cv::imread(out + "/" + n.name + "-modes.png", cv::IMREAD_COLOR);
        ASSERT_FALSE(traj.empty()) << n.name;
        EXPECT_GT(traj.rows, traj.cols / 2) << n.name << ": 4 panels, one per clip";
        EXPECT_GT(colouredPixels(traj), 2000) << n.name;  // the lines are drawn in colour
    }
    for (const auto& png : pngsIn(out)) EXPECT_NE(html.find("src=\"" + png + "\""), std::string::npos) << png;
}

TEST_F(ModesTool, AnalyseOneNodeOverChosenClips)
{
    const hf::model::SpeakerModel m = hf::model::SpeakerModel::load(model());
    const std::string out = dir_ + "/analyse-one";
    const auto r = runTool("analyse " + model() + " --node mouth --modes 2 --clips " + m.corpus.clipIds[1] + "," +
                               m.corpus.clipIds[2] + " -o " + out, dir_);
    EXPECT_EQ(r.out.find("blinks"), std::string::npos) << "the mouth has no eye-open mode";
    const auto json = nlohmann::json::parse(readAll(out + "/analyse.json"));
    ASSERT_EQ(json["nodes"].size(), 1u);
    const auto& mouth = json["nodes"][0];
    EXPECT_EQ(mouth["name"], "mouth");
    EXPECT_EQ(mouth["modes"].size(), 2u);
    ASSERT_EQ(mouth["clips"].size(), 2u);
    EXPECT_EQ(mouth["clips"][0]["id"], m.corpus.clipIds[1]);
    EXPECT_EQ(mouth["clips"][1]["c_sd"].size(), 2u);
    EXPECT_FALSE(mouth.contains("blinks"));

    HF_REQUIRE_PYTHON_MODULE("matplotlib");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(pngsIn(out), std::vector<std::string>{"mouth-modes.png"});
    // Two clips' panels: shorter than the default four.
    const std::string four = dir_ + "/analyse-one-4";
    ASSERT_EQ(runTool("analyse " + model() + " --node mouth --modes 2 -o " + four, dir_).status, 0);
    EXPECT_LT(cv::imread(out + "/mouth-modes.png").rows, cv::imread(four + "/mouth-modes.png").rows);
}

TEST_F(ModesTool, BadInputFailsWithOneSentence)
{
    const std::string ro = dir_ + "/readonly";
    fsys::create_directories(ro);
    fsys::permissions(ro, fsys::perms::owner_read | fsys::perms::owner_exec | fsys::perms::group_read | fsys::perms::others_read);
    // A model file without an appearance part.
    {
        auto w = hf::io::ModelWriter::create(dir_ + "/empty.hface");
        w.writeVector("/speech/x", Eigen::VectorXd::Zero(3));
        w.commit();
    }
    struct Case {
        std::string args, mention;
    };
    const std::vector<Case> cases = {
        {"modes " + model() + " --node nosuch -o " + dir_ + "/bad", "eye_l"},
        {"analyse " + model() + " --node nosuch -o " + dir_ + "/bad", "nosuch"},
        {"analyse " + model() + " --clips nosuch -o " + dir_ + "/bad", "nosuch"},
        {"modes " + model() + " -o " + ro, "readonly"},
        {"analyse " + model() + " -o " + ro, "readonly"},
        {"modes " + dir_ + "/empty.hface -o " + dir_ + "/bad", "/nodes"},
        {"analyse " + dir_ + "/empty.hface -o " + dir_ + "/bad", "/nodes"},
        {"modes " + dir_ + "/nowhere.hface -o " + dir_ + "/bad", "nowhere.hface"},
        {"modes " + model() + " --steps 1,x -o " + dir_ + "/bad", "--steps"},
        {"modes " + model(), "-o DIR"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.args);
        const auto r = runTool(c.args, dir_);
        EXPECT_NE(r.status, 0);
        EXPECT_EQ(lineCount(r.err), 1) << r.err;
        EXPECT_NE(r.err.find(c.mention), std::string::npos) << r.err;
    }
    EXPECT_FALSE(fsys::exists(dir_ + "/bad/index.html")) << "a failed run wrote an index";
    EXPECT_TRUE(pngsIn(ro).empty());
}

}  // namespace
