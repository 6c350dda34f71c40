// Launch lines of the rendering elements run to EOS: an expression video
// from keyframes (pipelines/expressions.sh and its gst-launch line) and a
// synthetic face composited onto tracked footage — a GRID clip when GRID is
// present, else a synthetic clip. The model is a small model 1 built from a
// synthetic corpus with the `hierface` tool (ground-truth landmarks).
#include "hierface/gst/media_reader.hpp"
#include "launch_runner.hpp"
#include "test_support.hpp"

#include <gst/gst.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

namespace {

class GstEnv : public ::testing::Environment {
public:
    void SetUp() override { hf::gst::ensureInit(); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new GstEnv);

// The model and its corpus (dir/corpus), made once.
const hf::test::ToolModel& fixture()
{
    static const hf::test::ToolModel f = hf::test::buildToolModel("render-lines", "model1");
    return f;
}

std::string sourceRoot()
{
    const char* root = std::getenv("HIERFACE_SOURCE_ROOT");
    return root ? root : ".";
}

long runCounting(const std::string& line)
{
    return hf::test::runCounting(line, 120);
}

std::string expressions()
{
    return sourceRoot() + "/data/keyframes/expressions.json";
}

TEST(RenderLine, KeyframesToFaceVideo)
{
    const hf::test::ToolModel& f = fixture();
    ASSERT_TRUE(f.error.empty()) << f.error;
    // 3 s of keyframes at 50 Hz rendered at 25 and 30 fps.
    const std::string src = "keyframesrc model=" + f.path + " keyframes=" + expressions() + " blink=true duration=3 ! hierrecon model=" +
                            f.path;
    EXPECT_EQ(runCounting(src + " ! video/x-raw,framerate=25/1 ! videoconvert ! fakesink name=out"), 75);
    EXPECT_EQ(runCounting(src + " ! video/x-raw,framerate=30/1 ! videoconvert ! fakesink name=out"), 90);
}

TEST(RenderLine, ExpressionsScriptWritesAPlayableVideo)
{
    HF_REQUIRE_PROGRAM("gst-launch-1.0");
    const hf::test::ToolModel& f = fixture();
    ASSERT_TRUE(f.error.empty()) << f.error;
    const std::string out = f.dir + "/expressions.mp4";
    std::filesystem::remove(out);
    const std::string cmd = sourceRoot() + "/pipelines/expressions.sh " + f.path + " " + expressions() + " " + out + " >/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    hf::gst::VideoReader reader(out);
    cv::Mat frame;
    double pts = 0;
    long frames = 0;
    while (reader.next(frame, pts)) ++frames;
    EXPECT_GT(frames, 25);  // the file's keyframes span seconds, at >= 25 fps
}

// Face from keyframes pasted onto tracked footage (dlib, or the clip's
// landmark file) through bgcompose; every
// background frame comes out (face-eos=hold keeps the last face).
long composeOnto(const std::string& clip, const std::string& model, const std::string& track)
{
    const std::string line = "clipsrc location=" + clip + " name=c c.video ! videoconvert ! landmarktrack " + track +
                             " ! bgcompose name=mix face-eos=hold ! videoconvert ! fakesink name=out "
                             "keyframesrc model=" + model + " keyframes=" + expressions() + " duration=1 ! hierrecon model=" +
                             model + " ! mix.face";
    return runCounting(line);
}

TEST(RenderLine, FaceOntoSyntheticFootage)
{
    const hf::test::ToolModel& f = fixture();
    ASSERT_TRUE(f.error.empty()) << f.error;
    std::string clip;
    for (const auto& e : std::filesystem::directory_iterator(f.dir + "/corpus/video")) clip = e.path().string();
    ASSERT_FALSE(clip.empty());
    const std::string truth = f.dir + "/corpus/truth/" + std::filesystem::path(clip).stem().string() + ".landmarks";
    hf::gst::VideoReader reader(clip);
    cv::Mat frame;
    double pts = 0;
    long frames = 0;
    while (reader.next(frame, pts)) ++frames;
    EXPECT_EQ(composeOnto(clip, f.path, "landmark-file=" + truth), frames);
}

TEST(RenderLine, FaceOntoGridFootage)
{
    HF_REQUIRE_GRID();
    const hf::test::ToolModel& f = fixture();
    ASSERT_TRUE(f.error.empty()) << f.error;
    const std::string clip = hf::test::gridDir() + "/video/bbaf2n.mpg";
    HF_REQUIRE_FILE(clip);
    EXPECT_EQ(composeOnto(clip, f.path, "method=dlib"), 75);
}

}  // namespace
