// Launch lines of the rendering elements run to EOS: an expression video
// from keyframes (pipelines/expressions.sh and its gst-launch line) and a
// synthetic face composited onto tracked footage — a GRID clip when GRID is
// present, else a synthetic clip. The model is a small model 1 built from a
// synthetic corpus with the `hierface` tool (ground-truth landmarks).
#include "hierface/gst/media_reader.hpp"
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

struct Fixture {
    std::string dir, model, error;
};

const Fixture& fixture()
{
    static const Fixture f = [] {
        Fixture r;
        r.dir = hf::test::scratchDir("render-lines");
        auto res = hf::test::runTool("synthetic " + r.dir + "/corpus --clips 3", r.dir);
        if (res.status == 0)
            res = hf::test::runTool("build " + r.dir + "/corpus -o " + r.dir + "/m.hface --layout model1 --landmarks " + r.dir +
                                        "/corpus/truth",
                                    r.dir);
        if (res.status != 0)
            r.error = "making the test model failed: " + res.err;
        else
            r.model = r.dir + "/m.hface";
        return r;
    }();
    return f;
}

std::string sourceRoot()
{
    const char* root = std::getenv("HIERFACE_SOURCE_ROOT");
    return root ? root : ".";
}

// Buffers that reached the element named "out" (-1 on error / no EOS in 120 s).
long runCounting(const std::string& line)
{
    GError* err = nullptr;
    GstElement* pipe = gst_parse_launch(line.c_str(), &err);
    if (!pipe) {
        ADD_FAILURE() << (err ? err->message : "parse error") << ": " << line;
        g_clear_error(&err);
        return -1;
    }
    long count = 0;
    GstElement* out = gst_bin_get_by_name(GST_BIN(pipe), "out");
    GstPad* pad = gst_element_get_static_pad(out, "sink");
    gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER,
        [](GstPad*, GstPadProbeInfo*, gpointer n) {
            ++*static_cast<long*>(n);
            return GST_PAD_PROBE_OK;
        },
        &count, nullptr);
    gst_object_unref(pad);
    gst_object_unref(out);
    gst_element_set_state(pipe, GST_STATE_PLAYING);
    GstBus* bus = gst_element_get_bus(pipe);
    GstMessage* m = gst_bus_timed_pop_filtered(bus, 120 * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    long result = count;
    if (!m) {
        ADD_FAILURE() << "no EOS within 120 s: " << line;
        result = -1;
    } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
        GError* e = nullptr;
        gst_message_parse_error(m, &e, nullptr);
        ADD_FAILURE() << e->message << ": " << line;
        g_error_free(e);
        result = -1;
    }
    if (m) gst_message_unref(m);
    gst_object_unref(bus);
    gst_element_set_state(pipe, GST_STATE_NULL);
    gst_object_unref(pipe);
    return result;
}

std::string expressions()
{
    return sourceRoot() + "/data/keyframes/expressions.json";
}

TEST(RenderLine, KeyframesToFaceVideo)
{
    const Fixture& f = fixture();
    ASSERT_TRUE(f.error.empty()) << f.error;
    // 3 s of keyframes at 50 Hz rendered at 25 and 30 fps.
    const std::string src = "keyframesrc model=" + f.model + " keyframes=" + expressions() + " blink=true duration=3 ! hierrecon model=" +
                            f.model;
    EXPECT_EQ(runCounting(src + " ! video/x-raw,framerate=25/1 ! videoconvert ! fakesink name=out"), 75);
    EXPECT_EQ(runCounting(src + " ! video/x-raw,framerate=30/1 ! videoconvert ! fakesink name=out"), 90);
}

TEST(RenderLine, ExpressionsScriptWritesAPlayableVideo)
{
    if (std::system("command -v gst-launch-1.0 >/dev/null 2>&1") != 0) GTEST_SKIP() << "gst-launch-1.0 missing";
    const Fixture& f = fixture();
    ASSERT_TRUE(f.error.empty()) << f.error;
    const std::string out = f.dir + "/expressions.mp4";
    std::filesystem::remove(out);
    const std::string cmd = sourceRoot() + "/pipelines/expressions.sh " + f.model + " " + expressions() + " " + out + " >/dev/null";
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
    const Fixture& f = fixture();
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
    EXPECT_EQ(composeOnto(clip, f.model, "landmark-file=" + truth), frames);
}

TEST(RenderLine, FaceOntoGridFootage)
{
    HF_REQUIRE_GRID();
    const Fixture& f = fixture();
    ASSERT_TRUE(f.error.empty()) << f.error;
    const std::string clip = hf::test::gridDir() + "/video/bbaf2n.mpg";
    if (!std::filesystem::exists(clip)) GTEST_SKIP() << clip << " not in this GRID copy";
    EXPECT_EQ(composeOnto(clip, f.model, "method=dlib"), 75);
}

}  // namespace
