// Launch lines of the rendering elements run to EOS: an expression video
// from keyframes (pipelines/expressions.sh and its gst-launch line) and a
// synthetic face composited onto tracked footage — a GRID clip when GRID is
// present, else a synthetic clip. The model is a small model 1 built from a
// synthetic corpus with the `hierface` tool (ground-truth landmarks).
#include "hierface/core/landmark_scheme.hpp"
#include "hierface/gst/landmarks_meta.h"
#include "hierface/gst/media_reader.hpp"
#include "launch_runner.hpp"
#include "test_support.hpp"

#include <gst/gst.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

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

// Least mean change (grey levels) of a composited mouth box against the
// background: a frame passed through unchanged differs by 0; measured 14.0
// (synthetic footage, the face of the speaker the model was built from) and
// 25.8 (GRID bbaf2n).
constexpr double kMinMouthChange = 5.0;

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

// A BGR frame of the buffer at `pad` (copied) and its landmarks meta.
struct SeenFrame {
    cv::Mat bgr;
    std::string method;  // of its HfLandmarksMeta, "" without one
    hf::Landmarks points = hf::Landmarks::Zero();
};

hf::test::BufferSeen collectFrames(std::vector<SeenFrame>& frames)
{
    return [&frames](GstPad* pad, GstBuffer* buf) {
        GstCaps* caps = gst_pad_get_current_caps(pad);
        GstVideoInfo info;
        const bool ok = caps && gst_video_info_from_caps(&info, caps) && GST_VIDEO_INFO_FORMAT(&info) == GST_VIDEO_FORMAT_BGR;
        if (caps) gst_caps_unref(caps);
        ASSERT_TRUE(ok) << "the line must end in BGR video";
        GstVideoFrame f;
        ASSERT_TRUE(gst_video_frame_map(&f, &info, buf, GST_MAP_READ));
        SeenFrame seen;
        seen.bgr = cv::Mat(GST_VIDEO_INFO_HEIGHT(&info), GST_VIDEO_INFO_WIDTH(&info), CV_8UC3,
                           GST_VIDEO_FRAME_PLANE_DATA(&f, 0), size_t(GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0)))
                       .clone();
        gst_video_frame_unmap(&f);
        if (const HfLandmarksMeta* m = hf_buffer_get_landmarks_meta(buf)) {
            seen.method = g_quark_to_string(m->method);
            for (guint i = 0; i < m->n_points && i < guint(hf::kNumLandmarks); ++i)
                seen.points.row(i) << m->points[2 * i], m->points[2 * i + 1];
        }
        frames.push_back(std::move(seen));
    };
}

// The clip's video frames as BGR.
std::vector<SeenFrame> backgroundFrames(const std::string& clip)
{
    std::vector<SeenFrame> frames;
    hf::test::runLine("clipsrc location=" + clip + " name=c c.video ! videoconvert ! video/x-raw,format=BGR ! fakesink name=out",
                      120, collectFrames(frames), {});
    return frames;
}

struct Composed {
    long frames = -1;              // output frames
    guint64 passedThrough = ~0ull; // bgcompose's counter at EOS
    long withFittedShape = 0;      // frames whose meta is bgcompose's fitted face shape
    double meanMouthChange = 0;    // mean |output - background| in the mouth box (grey levels, BGR mean)
    double leastMouthChange = 0;   // the same for the frame that changed least
};

// Face from keyframes pasted onto tracked footage (dlib, or the clip's
// landmark file) through bgcompose (face-eos=hold keeps the last face), and
// how much the output differs from the footage inside the composited
// mouth's bounding box (iBUG points 48-67 of the fitted shape).
Composed composeOnto(const std::string& clip, const std::string& model, const std::string& track)
{
    const std::string line = "clipsrc location=" + clip + " name=c c.video ! videoconvert ! video/x-raw,format=BGR ! landmarktrack " +
                             track + " ! bgcompose name=mix face-eos=hold ! fakesink name=out "
                             "keyframesrc model=" + model + " keyframes=" + expressions() + " duration=1 ! hierrecon model=" +
                             model + " ! mix.face";
    Composed c;
    std::vector<SeenFrame> out;
    c.frames = hf::test::runLine(line, 120, collectFrames(out), [&c](GstElement* pipe) {
        GstElement* mix = gst_bin_get_by_name(GST_BIN(pipe), "mix");
        g_object_get(mix, "passed-through", &c.passedThrough, nullptr);
        gst_object_unref(mix);
    });
    const std::vector<SeenFrame> bg = backgroundFrames(clip);
    EXPECT_EQ(bg.size(), out.size()) << "the output has one frame per background frame";
    c.leastMouthChange = 1e9;
    for (size_t k = 0; k < out.size() && k < bg.size(); ++k) {
        if (out[k].method != "bgcompose") continue;
        ++c.withFittedShape;
        std::vector<cv::Point2f> mouth;
        for (int i = 48; i < hf::kNumLandmarks; ++i)
            mouth.emplace_back(float(out[k].points(i, 0)), float(out[k].points(i, 1)));
        const cv::Rect box = cv::boundingRect(mouth) & cv::Rect(0, 0, bg[k].bgr.cols, bg[k].bgr.rows);
        cv::Mat diff;
        cv::absdiff(out[k].bgr(box), bg[k].bgr(box), diff);
        const cv::Scalar m = cv::mean(diff);
        const double change = box.area() > 0 ? (m[0] + m[1] + m[2]) / 3 : 0.0;
        c.meanMouthChange += change;
        c.leastMouthChange = std::min(c.leastMouthChange, change);
    }
    if (c.withFittedShape > 0) c.meanMouthChange /= double(c.withFittedShape);
    std::printf("composed %ld frames (%ld with the fitted shape, %llu passed through): mouth box changed by %.2f "
                "grey levels on average, %.2f at least\n",
                c.frames, c.withFittedShape, static_cast<unsigned long long>(c.passedThrough), c.meanMouthChange,
                c.leastMouthChange);
    return c;
}

// Every background frame comes out with the face composited into it.
void expectComposited(const Composed& c, long backgroundFrames)
{
    EXPECT_EQ(c.frames, backgroundFrames);
    EXPECT_EQ(c.passedThrough, 0u) << "bgcompose passed background frames through unchanged";
    EXPECT_EQ(c.withFittedShape, backgroundFrames) << "frames without bgcompose's fitted face shape";
    EXPECT_GT(c.leastMouthChange, kMinMouthChange) << "a frame's mouth box is (nearly) the background's";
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
    expectComposited(composeOnto(clip, f.path, "landmark-file=" + truth), frames);
}

TEST(RenderLine, FaceOntoGridFootage)
{
    HF_REQUIRE_GRID();
    const hf::test::ToolModel& f = fixture();
    ASSERT_TRUE(f.error.empty()) << f.error;
    const std::string clip = hf::test::gridDir() + "/video/bbaf2n.mpg";
    HF_REQUIRE_FILE(clip);
    expectComposited(composeOnto(clip, f.path, "method=dlib"), 75);
}

}  // namespace
