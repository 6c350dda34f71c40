// `hierface judge` run as a user would: on a two-clip synthetic corpus
// (same clip, its exact truth landmarks, the other clip), landmark files in
// place of videos, -o and --pairs, clear errors; and on GRID when present
// (a clip against its x264 re-encode and against another sentence).
#include "hierface/core/paths.hpp"
#include "json_fields.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace fsys = std::filesystem;

namespace {

using Result = hf::test::ToolResult;

Result run(const std::string& args, const std::string& dir)
{
    return hf::test::runTool(args, dir);
}

// The value of a numeric JSON field of the first line; NaN for null or absent.
double field(const std::string& json, const std::string& name)
{
    return hf::test::jsonField(json, name);
}

std::vector<std::string> lines(const std::string& text)
{
    std::vector<std::string> out;
    size_t from = 0;
    for (size_t nl; (nl = text.find('\n', from)) != std::string::npos; from = nl + 1) out.push_back(text.substr(from, nl - from));
    if (from < text.size()) out.push_back(text.substr(from));
    return out;
}

class JudgeTool : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        dir_ = hf::test::scratchDir("tool-judge");
        const Result r = run("synthetic " + dir_ + "/corpus --clips 2 --seed 5", dir_);
        ASSERT_EQ(r.status, 0) << r.err;
        for (const auto& e : fsys::directory_iterator(dir_ + "/corpus/video"))
            if (e.path().extension() == ".mpg") ids_.push_back(e.path().stem().string());
        std::sort(ids_.begin(), ids_.end());
        ASSERT_EQ(ids_.size(), 2u);
    }
    static std::string video(int i) { return dir_ + "/corpus/video/" + ids_[i] + ".mpg"; }
    static std::string truth(int i) { return dir_ + "/corpus/truth/" + ids_[i] + ".landmarks"; }
    static std::string dir_;
    static std::vector<std::string> ids_;
};
std::string JudgeTool::dir_;
std::vector<std::string> JudgeTool::ids_;

TEST_F(JudgeTool, SameClipTruthAndOtherClip)
{
    // Three pairs in one run: each video is tracked once.
    const Result r = run("judge " + video(0) + " " + video(0) + " " + truth(0) + " " + video(0) + " " + video(0) + " " +
                             video(1),
                         dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto out = lines(r.out);
    ASSERT_EQ(out.size(), 3u) << r.out;
    for (const auto& l : out) {
        EXPECT_EQ(l.front(), '{');
        EXPECT_EQ(l.back(), '}');
        EXPECT_GT(field(l, "frames"), 20) << l;
        EXPECT_GT(field(l, "eye_px"), 20) << l;
    }
    EXPECT_EQ(hf::test::firstJsonLine(out[0])["truth"], video(0)) << out[0];
    EXPECT_GT(field(out[0], "r0"), 0.99) << out[0];
    EXPECT_LT(field(out[0], "lmd"), 0.003) << out[0];
    EXPECT_EQ(field(out[0], "lag"), 0) << out[0];
    EXPECT_EQ(field(out[0], "valid"), field(out[0], "frames")) << out[0];
    // The same video on both sides: the pictures agree exactly; the
    // corpus's alignment (align/<id>.align) gives still stretches.
    EXPECT_DOUBLE_EQ(field(out[0], "sharp_mouth"), 1.0) << out[0];
    EXPECT_DOUBLE_EQ(field(out[0], "sharp_face"), 1.0) << out[0];
    EXPECT_DOUBLE_EQ(field(out[0], "flicker"), 1.0) << out[0];
    EXPECT_GT(field(out[0], "still_pairs"), 3) << out[0];
    // A landmark file has no pictures.
    EXPECT_TRUE(std::isnan(field(out[1], "sharp_mouth"))) << out[1];

    // dlib on the rendered video against the exact landmarks it was drawn
    // from: the opening follows closely (seen 0.997); the LMD carries dlib's
    // own idea of where the lip corners are (seen 0.016), not noise.
    EXPECT_GT(field(out[1], "r0"), 0.98) << out[1];
    EXPECT_LT(field(out[1], "lmd"), 0.025) << out[1];
    EXPECT_EQ(field(out[1], "lag"), 0) << out[1];

    // Another sentence: its mouth moves differently (seen r0 0.75, LMD 0.023;
    // GRID-like sentences share their rhythm, so r0 stays well above 0).
    EXPECT_LT(field(out[2], "r0"), 0.9) << out[2];
    EXPECT_LT(field(out[2], "r0"), field(out[1], "r0") - 0.15) << out[2];
    EXPECT_GT(field(out[2], "lmd"), 0.01) << out[2];
    EXPECT_NE(r.err.find("judge: 3 pairs in"), std::string::npos) << r.err;
}

TEST_F(JudgeTool, LandmarkFilesOutputFileAndPairsList)
{
    // The truth file on both sides: no video is decoded, the result is exact.
    const std::string out = dir_ + "/out.jsonl";
    Result r = run("judge a.mpg b.mpg --landmarks-truth " + truth(0) + " --landmarks-synth " + truth(0) + " -o " + out,
                   dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    const std::string json = hf::readTextFile(out);
    EXPECT_EQ(json.find("{\"truth\":\"a.mpg\",\"synth\":\"b.mpg\","), 0u) << "the documented field order: " << json;
    EXPECT_DOUBLE_EQ(field(json, "r0"), 1.0) << json;
    EXPECT_DOUBLE_EQ(field(json, "lmd"), 0.0) << json;

    // A pairs list, relative to its own folder, with a comment.
    hf::writeTextAtomically(dir_ + "/corpus/pairs.txt", "# truth synth\ntruth/" + ids_[0] + ".landmarks truth/" +
                                                            ids_[1] + ".landmarks\n\n");
    r = run("judge --pairs " + dir_ + "/corpus/pairs.txt", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    ASSERT_EQ(lines(r.out).size(), 1u) << r.out;
    EXPECT_LT(field(r.out, "r0"), 0.9) << r.out;
    EXPECT_GT(field(r.out, "lmd"), 0.01) << r.out;

    // --max-lag changes the search range (a lag is never beyond it).
    r = run("judge " + truth(0) + " " + truth(1) + " --max-lag 0", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(field(r.out, "lag"), 0);
    EXPECT_DOUBLE_EQ(field(r.out, "r_lag"), field(r.out, "r0"));
}

TEST_F(JudgeTool, ClearErrors)
{
    Result r = run("judge " + dir_ + "/missing.mpg " + video(0), dir_);
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(lines(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find("missing.mpg: no such file."), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());

    // Not a video.
    hf::writeTextAtomically(dir_ + "/junk.mpg", "this is not a video\n");
    r = run("judge " + truth(0) + " " + dir_ + "/junk.mpg", dir_);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("junk.mpg"), std::string::npos) << r.err;

    // A video without a face: a blank clip written by gst-launch.
    const std::string blank = dir_ + "/blank.mp4";
    const std::string cmd = "gst-launch-1.0 -q videotestsrc pattern=black num-buffers=10 ! "
                            "video/x-raw,width=360,height=288,framerate=25/1 ! videoconvert ! x264enc ! mp4mux ! "
                            "filesink location=" + blank + " >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    r = run("judge " + truth(0) + " " + blank, dir_);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("blank.mp4: no face was found in any of its 10 frames."), std::string::npos) << r.err;

    // One bad pair does not lose the good one.
    r = run("judge " + truth(0) + " " + truth(0) + " " + truth(0) + " " + dir_ + "/missing.mpg", dir_);
    EXPECT_EQ(r.status, 1);
    EXPECT_EQ(lines(r.out).size(), 1u) << r.out;
    EXPECT_NE(r.err.find("1 failed"), std::string::npos) << r.err;

    r = run("judge " + truth(0), dir_);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("pairs"), std::string::npos) << r.err;
    r = run("judge " + truth(0) + " " + truth(1) + " --max-lag -1", dir_);
    EXPECT_EQ(r.status, 2) << r.err;
    r = run("judge a b c d --landmarks-truth " + truth(0), dir_);
    EXPECT_EQ(r.status, 2) << r.err;
}

TEST(JudgeGrid, ReencodeScoresHighOtherSentenceLow)
{
    HF_REQUIRE_GRID();
    const std::string dir = hf::test::scratchDir("tool-judge-grid");
    const std::string clip = hf::test::gridDir() + "/video/bbaf2n.mpg";
    const std::string other = hf::test::gridDir() + "/video/swwv7s.mpg";
    const std::string reenc = dir + "/bbaf2n.mp4";
    // ignore-scr: the same contiguous 75 frames our reader sees (docs/platform.md).
    const std::string cmd = "gst-launch-1.0 -q filesrc location=" + clip +
                            " ! mpegpsdemux ignore-scr=true ! mpegvideoparse ! avdec_mpeg2video ! videoconvert ! "
                            "x264enc pass=qual quantizer=23 ! mp4mux ! filesink location=" + reenc + " >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const Result r = run("judge " + clip + " " + reenc + " " + clip + " " + other, dir);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto out = lines(r.out);
    ASSERT_EQ(out.size(), 2u) << r.out;
    EXPECT_EQ(field(out[0], "frames"), 75) << out[0];
    EXPECT_EQ(field(out[0], "valid"), 75) << out[0];
    EXPECT_GE(field(out[0], "r0"), 0.85) << out[0];
    EXPECT_LT(field(out[0], "lmd"), 0.015) << out[0];
    EXPECT_EQ(field(out[0], "lag"), 0) << out[0];
    EXPECT_LT(field(out[1], "r0"), field(out[0], "r0") - 0.3) << out[1];
    EXPECT_GT(field(out[1], "lmd"), 1.5 * field(out[0], "lmd")) << out[1];
}

}  // namespace
