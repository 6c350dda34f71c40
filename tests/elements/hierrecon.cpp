// The hierrecon element under GstHarness: output caps (canvas size, width/
// height, downstream's rate and its change mid-stream), refused parameter layouts, exact timestamps
// at 30000/1001 fps end to end, interpolation and bit-equality with
// hf::render::Reconstructor, NaN/clamping, GAP, keyframes added to the
// stream, bad files, the landmarks meta, the EOS tail and flushing.
//
// The model is a tiny model-1 model built once per run from a 3-clip
// synthetic corpus with the `hierface` tool (ground-truth landmarks, no dlib).
#include "hierface/gst/landmarks_meta.h"
#include "hierface/gst/params_caps.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/render/reconstructor.hpp"
#include "hierface/animation/keyframe_target.hpp"
#include "tool_model.hpp"

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <memory>

namespace {

class GstEnv : public ::testing::Environment {
public:
    void SetUp() override { gst_init(nullptr, nullptr); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new GstEnv);

const hf::test::LoadedToolModel& model()
{
    return hf::test::loadedToolModel("hierrecon-model");
}

#define REQUIRE_MODEL() HF_REQUIRE_TOOL_MODEL(model())

std::string writeFile(const std::string& name, const std::string& text)
{
    return hf::test::writeScratchFile("hierrecon", name, text);
}

hf::gst::ParamsFormat format(const std::vector<std::string>& nodes, int rateNum = 50, bool withId = true)
{
    hf::gst::ParamsFormat f;
    for (const auto& n : nodes) f.nodes.push_back({n, model().target(n).modes});
    f.rateNum = rateNum;
    if (withId) f.modelId = model().id;
    return f;
}

// value s.d. of mode `mode` of `node` into a stream frame of format f.
void setSd(std::vector<float>& v, const hf::gst::ParamsFormat& f, const std::string& node, int mode, double sd)
{
    v[size_t(f.offset(node) + mode)] = float(sd * model().target(node).standardDeviations[mode]);
}

// The model's params for a stream frame (nodes absent: empty = mean).
std::vector<Eigen::VectorXd> modelParams(const hf::gst::ParamsFormat& f, const std::vector<float>& v)
{
    std::vector<Eigen::VectorXd> c(model().model->nodes.size());
    for (const auto& n : f.nodes) {
        Eigen::VectorXd x(n.dims);
        for (int i = 0; i < n.dims; ++i) x[i] = double(v[size_t(f.offset(n.name) + i)]);
        c[size_t(model().model->find(n.name))] = x;
    }
    return c;
}

hf::render::FaceRender direct(const std::vector<Eigen::VectorXd>& c)
{
    hf::render::Reconstructor r(model().model);
    hf::render::FaceRender out;
    r.render(c, out);
    return out;
}

// The RGBA pixels of an output buffer (caps of `pad`).
cv::Mat pixels(GstBuffer* b, GstPad* pad)
{
    GstCaps* caps = gst_pad_get_current_caps(pad);
    GstVideoInfo info;
    EXPECT_TRUE(caps && gst_video_info_from_caps(&info, caps));
    if (caps) gst_caps_unref(caps);
    GstVideoFrame f;
    if (!gst_video_frame_map(&f, &info, b, GST_MAP_READ)) return {};
    cv::Mat view(info.height, info.width, CV_8UC4, GST_VIDEO_FRAME_PLANE_DATA(&f, 0), GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0));
    cv::Mat copy = view.clone();
    gst_video_frame_unmap(&f);
    return copy;
}

bool identical(const cv::Mat& a, const cv::Mat& b)
{
    return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

struct Recon {
    GstHarness* h;
    GstBus* bus;
    explicit Recon(const std::string& props, const std::string& sinkCaps = "")
        : h(gst_harness_new_parse(("hierrecon model=" + model().path + " " + props).c_str())),
          bus(gst_bus_new())
    {
        gst_element_set_bus(h->element, bus);
        if (!sinkCaps.empty()) gst_harness_set_sink_caps_str(h, sinkCaps.c_str());
        gst_harness_play(h);
    }
    ~Recon()
    {
        // Queued messages hold the element, which holds the bus: drop them.
        gst_bus_set_flushing(bus, TRUE);
        gst_harness_teardown(h);
        gst_object_unref(bus);
    }
    GstElement* element() { return gst_harness_find_element(h, "hierrecon"); }  // caller unrefs
    void start(const hf::gst::ParamsFormat& f) { gst_harness_set_src_caps(h, hf::gst::makeParamsCaps(f)); }
    GstFlowReturn push(GstClockTime pts, const std::vector<float>& v, bool gap = false,
                       GstClockTime duration = GST_SECOND / 50)
    {
        GstBuffer* b = gst_buffer_new_allocate(nullptr, v.size() * sizeof(float), nullptr);
        gst_buffer_fill(b, 0, v.data(), v.size() * sizeof(float));
        GST_BUFFER_PTS(b) = pts;
        GST_BUFFER_DURATION(b) = duration;
        if (gap) GST_BUFFER_FLAG_SET(b, GST_BUFFER_FLAG_GAP);
        return gst_harness_push(h, b);
    }
    void eos() { gst_harness_push_event(h, gst_event_new_eos()); }
    std::vector<GstBuffer*> pullAll()
    {
        std::vector<GstBuffer*> out;
        while (GstBuffer* b = gst_harness_try_pull(h)) out.push_back(b);
        return out;
    }
    // Text of the first message of `type` on the bus ("" if none).
    std::string message(GstMessageType type)
    {
        GstMessage* m = gst_bus_pop_filtered(bus, type);
        if (!m) return "";
        GError* e = nullptr;
        gchar* dbg = nullptr;
        if (type == GST_MESSAGE_ERROR)
            gst_message_parse_error(m, &e, &dbg);
        else
            gst_message_parse_warning(m, &e, &dbg);
        std::string text = e->message;
        g_error_free(e);
        g_free(dbg);
        gst_message_unref(m);
        return text;
    }
    guint64 counter(const char* name)
    {
        GstElement* e = element();
        guint64 v = 0;
        g_object_get(e, name, &v, nullptr);
        gst_object_unref(e);
        return v;
    }
    cv::Mat image(GstBuffer* b) { return pixels(b, h->sinkpad); }
};

void unrefAll(std::vector<GstBuffer*>& bufs)
{
    for (GstBuffer* b : bufs) gst_buffer_unref(b);
    bufs.clear();
}

hf::Landmarks landmarksOf(GstBuffer* b)
{
    hf::Landmarks p = hf::Landmarks::Constant(std::numeric_limits<double>::quiet_NaN());
    HfLandmarksMeta* m = hf_buffer_get_landmarks_meta(b);
    if (m && m->n_points == hf::kNumLandmarks)
        for (int i = 0; i < hf::kNumLandmarks; ++i) p.row(i) << m->points[2 * i], m->points[2 * i + 1];
    return p;
}

GstClockTime frameTime(guint64 k, int n, int d) { return gst_util_uint64_scale(k, GST_SECOND * guint64(d), guint64(n)); }

// ---- caps ----------------------------------------------------------------

TEST(HierRecon, OutputIsRgbaAtTheCanvasSizeAnd25FpsByDefault)
{
    REQUIRE_MODEL();
    Recon t("");
    const auto f = format({"mouth"});
    t.start(f);
    const std::vector<float> zero(size_t(f.dims()), 0.0f);
    EXPECT_EQ(t.push(0, zero), GST_FLOW_OK);
    EXPECT_EQ(t.push(GST_SECOND / 50, zero), GST_FLOW_OK);
    auto out = t.pullAll();
    ASSERT_EQ(out.size(), 1u);  // t = 0 only; 40 ms waits for the frame after it
    GstCaps* caps = gst_pad_get_current_caps(t.h->sinkpad);
    ASSERT_NE(caps, nullptr);
    GstVideoInfo info;
    ASSERT_TRUE(gst_video_info_from_caps(&info, caps));
    gst_caps_unref(caps);
    const cv::Size canvas = hf::render::Reconstructor(model().model).canvasSize();
    EXPECT_EQ(GST_VIDEO_INFO_FORMAT(&info), GST_VIDEO_FORMAT_RGBA);
    EXPECT_EQ(info.width, canvas.width);
    EXPECT_EQ(info.height, canvas.height);
    EXPECT_EQ(info.fps_n, 25);
    EXPECT_EQ(info.fps_d, 1);
    EXPECT_EQ(GST_BUFFER_PTS(out[0]), 0u);
    EXPECT_EQ(GST_BUFFER_DURATION(out[0]), GST_SECOND / 25);
    // Latency: one parameter frame.
    EXPECT_EQ(gst_harness_query_latency(t.h), GST_SECOND / 50);
    unrefAll(out);
}

TEST(HierRecon, WidthAndHeightScaleTheFrameAndTheLandmarks)
{
    REQUIRE_MODEL();
    const auto f = format({"mouth"});
    const std::vector<float> zero(size_t(f.dims()), 0.0f);
    const hf::render::FaceRender ref = direct(modelParams(f, zero));
    const cv::Size canvas = ref.rgba.size();
    struct Case {
        std::string props;
        int w, h;
    };
    const int propH = int(std::lround(canvas.height * 100.0 / canvas.width));
    for (const Case& c : {Case{"width=64 height=48", 64, 48}, Case{"width=100", 100, propH}}) {
        Recon t(c.props);
        t.start(f);
        t.push(0, zero);
        t.eos();
        auto out = t.pullAll();
        ASSERT_FALSE(out.empty()) << c.props;
        const cv::Mat img = t.image(out[0]);
        EXPECT_EQ(img.cols, c.w) << c.props;
        EXPECT_EQ(img.rows, c.h) << c.props;
        const hf::Landmarks p = landmarksOf(out[0]);
        const double sx = double(c.w) / canvas.width, sy = double(c.h) / canvas.height;
        for (int i = 0; i < hf::kNumLandmarks; ++i) {
            EXPECT_NEAR(p(i, 0), (ref.shape(i, 0) + 0.5) * sx - 0.5, 1e-3) << c.props << " point " << i;
            EXPECT_NEAR(p(i, 1), (ref.shape(i, 1) + 0.5) * sy - 0.5, 1e-3) << c.props << " point " << i;
        }
        // The scaled face is the canvas face resized: mean colours agree.
        cv::Mat small;
        cv::resize(ref.rgba, small, img.size(), 0, 0, cv::INTER_AREA);
        EXPECT_LT(cv::norm(small, img, cv::NORM_L1) / double(img.total() * 4), 3.0) << c.props;
        unrefAll(out);
    }
}

TEST(HierRecon, OutputRateFollowsDownstream)
{
    REQUIRE_MODEL();
    const auto f = format({"mouth"});
    const std::vector<float> zero(size_t(f.dims()), 0.0f);
    for (auto [n, d] : {std::pair{30, 1}, std::pair{50, 1}, std::pair{30000, 1001}}) {
        Recon t("", "video/x-raw,framerate=" + std::to_string(n) + "/" + std::to_string(d));
        t.start(f);
        for (int i = 0; i < 50; ++i) t.push(frameTime(guint64(i), 50, 1), zero);
        t.eos();
        auto out = t.pullAll();
        GstCaps* caps = gst_pad_get_current_caps(t.h->sinkpad);
        ASSERT_NE(caps, nullptr);
        GstVideoInfo info;
        ASSERT_TRUE(gst_video_info_from_caps(&info, caps));
        gst_caps_unref(caps);
        EXPECT_EQ(info.fps_n, n);
        EXPECT_EQ(info.fps_d, d);
        // One second of parameters: frames t_k < 1 s.
        EXPECT_EQ(out.size(), size_t(std::ceil(double(n) / d))) << n << "/" << d;
        for (size_t k = 0; k < out.size(); ++k) EXPECT_EQ(GST_BUFFER_PTS(out[k]), frameTime(k, n, d));
        unrefAll(out);
    }
}

// Pushes stream-start and `caps`; returns the flow of a buffer pushed after them.
GstFlowReturn pushWithCaps(Recon& t, GstCaps* caps, int floats)
{
    gst_harness_push_event(t.h, gst_event_new_stream_start("params"));
    gst_harness_push_event(t.h, gst_event_new_caps(caps));  // sticky: stored even when refused
    gst_caps_unref(caps);
    GstSegment seg;
    gst_segment_init(&seg, GST_FORMAT_TIME);
    gst_harness_push_event(t.h, gst_event_new_segment(&seg));
    return t.push(0, std::vector<float>(size_t(floats), 0.0f));
}

// Downstream changes its mind mid-stream (new sink caps + RECONFIGURE): the
// element moves to the new rate from the next frame's time, without a gap
// or a repeated timestamp; while the current caps stay acceptable a
// RECONFIGURE changes nothing.
TEST(HierRecon, RenegotiatesTheRateWhenDownstreamAsks)
{
    REQUIRE_MODEL();
    const auto f = format({"mouth"});
    const std::vector<float> zero(size_t(f.dims()), 0.0f);
    Recon t("", "video/x-raw,framerate=25/1");
    t.start(f);
    for (int i = 0; i < 50; ++i) t.push(frameTime(guint64(i), 50, 1), zero);  // 0 .. 0.98 s
    auto first = t.pullAll();
    ASSERT_EQ(first.size(), 25u);  // t_k <= 0.98 s at 25 fps
    // Still acceptable: nothing changes.
    gst_harness_push_upstream_event(t.h, gst_event_new_reconfigure());
    for (int i = 50; i < 75; ++i) t.push(frameTime(guint64(i), 50, 1), zero);  // .. 1.48 s
    auto more = t.pullAll();
    ASSERT_EQ(more.size(), 13u);  // 1.00 .. 1.48 s
    for (size_t k = 0; k < more.size(); ++k) EXPECT_EQ(GST_BUFFER_PTS(more[k]), frameTime(25 + k, 25, 1));
    // Now 50 fps.
    gst_harness_set_sink_caps_str(t.h, "video/x-raw,framerate=50/1");
    gst_harness_push_upstream_event(t.h, gst_event_new_reconfigure());
    for (int i = 75; i < 100; ++i) t.push(frameTime(guint64(i), 50, 1), zero);  // .. 1.98 s
    t.eos();
    auto after = t.pullAll();
    GstCaps* caps = gst_pad_get_current_caps(t.h->sinkpad);
    GstVideoInfo info;
    ASSERT_TRUE(caps && gst_video_info_from_caps(&info, caps));
    gst_caps_unref(caps);
    EXPECT_EQ(info.fps_n, 50);
    // The next frame was due at 1.52 s: from there every 20 ms up to the end (2.0 s).
    ASSERT_EQ(after.size(), 24u);
    for (size_t k = 0; k < after.size(); ++k) {
        EXPECT_EQ(GST_BUFFER_PTS(after[k]), frameTime(38, 25, 1) + frameTime(k, 50, 1)) << k;
        EXPECT_EQ(GST_BUFFER_DURATION(after[k]), GST_SECOND / 50) << k;
    }
    unrefAll(first);
    unrefAll(more);
    unrefAll(after);
}

TEST(HierRecon, MismatchedParametersAreNotNegotiatedWithANamedError)
{
    REQUIRE_MODEL();
    const int mouth = model().target("mouth").modes;
    {
        Recon t("");
        hf::gst::ParamsFormat f = format({"mouth"});
        f.nodes[0].dims = mouth + 1;
        EXPECT_EQ(pushWithCaps(t, hf::gst::makeParamsCaps(f), mouth + 1), GST_FLOW_NOT_NEGOTIATED);
        const std::string e = t.message(GST_MESSAGE_ERROR);
        EXPECT_NE(e.find("\"mouth\""), std::string::npos) << e;
        EXPECT_NE(e.find(std::to_string(mouth + 1) + " parameters"), std::string::npos) << e;
        EXPECT_NE(e.find(std::to_string(mouth) + " modes"), std::string::npos) << e;
    }
    {
        Recon t("");
        hf::gst::ParamsFormat f = format({"mouth"});
        f.nodes.push_back({"nose", 4});
        EXPECT_EQ(pushWithCaps(t, hf::gst::makeParamsCaps(f), f.dims()), GST_FLOW_NOT_NEGOTIATED);
        const std::string e = t.message(GST_MESSAGE_ERROR);
        EXPECT_NE(e.find("\"nose\" is not in the model"), std::string::npos) << e;
    }
    {
        Recon t("");
        hf::gst::ParamsFormat f = format({"mouth"});
        f.modelId = "0123456789abcdef";
        EXPECT_EQ(pushWithCaps(t, hf::gst::makeParamsCaps(f), f.dims()), GST_FLOW_NOT_NEGOTIATED);
        const std::string e = t.message(GST_MESSAGE_ERROR);
        EXPECT_NE(e.find("0123456789abcdef"), std::string::npos) << e;
        EXPECT_NE(e.find(model().id), std::string::npos) << e;
    }
    {
        // Without model-id the layout alone decides: accepted.
        Recon t("");
        t.start(format({"mouth"}, 50, false));
        EXPECT_EQ(t.push(0, std::vector<float>(size_t(mouth), 0.0f)), GST_FLOW_OK);
        EXPECT_EQ(t.message(GST_MESSAGE_ERROR), "");
    }
}

// ---- timing ------------------------------------------------------------

// Twenty seconds of 50 Hz parameters (changing every 2 s) at 30000/1001
// fps through the element end to end: every PTS is exactly k·1001/30000 s,
// durations tile, the count is 20·30000/1001 ± 1. (ParamsTimeline's own
// tests run ten minutes at 25, 30 and 30000/1001 fps.)
TEST(HierRecon, OutputTimestampsAreExactAtTheNtscRate)
{
    REQUIRE_MODEL();
    const int n = 30000, d = 1001, seconds = 20;
    Recon t("width=16 height=16", "video/x-raw,framerate=" + std::to_string(n) + "/" + std::to_string(d));
    const auto f = format({"mouth"});
    t.start(f);
    std::vector<float> v(size_t(f.dims()), 0.0f);
    guint64 k = 0;
    int bad = 0;
    auto check = [&] {
        while (GstBuffer* b = gst_harness_try_pull(t.h)) {
            const GstClockTime expect = frameTime(k, n, d);
            if (GST_BUFFER_PTS(b) != expect || GST_BUFFER_DURATION(b) != frameTime(k + 1, n, d) - expect) {
                if (++bad < 5) ADD_FAILURE() << "frame " << k << ": PTS " << GST_BUFFER_PTS(b) << ", expected " << expect;
            }
            ++k;
            gst_buffer_unref(b);
        }
    };
    for (int i = 0; i < seconds * 50; ++i) {
        if (i % 100 == 0) setSd(v, f, "mouth", 0, double((i / 100) % 3) - 1.0);
        ASSERT_EQ(t.push(frameTime(guint64(i), 50, 1), v), GST_FLOW_OK);
        if (i % 100 == 0) check();
    }
    t.eos();
    check();
    EXPECT_EQ(bad, 0);
    EXPECT_NEAR(double(k), double(seconds) * n / d, 1.0);
    // The last frame starts before the parameters end and the next would not.
    EXPECT_LT(frameTime(k - 1, n, d), guint64(seconds) * GST_SECOND);
    EXPECT_GE(frameTime(k, n, d), guint64(seconds) * GST_SECOND);
}

TEST(HierRecon, InterpolatesBetweenParameterFramesAndMatchesTheReconstructor)
{
    REQUIRE_MODEL();
    Recon t("", "video/x-raw,framerate=100/1");
    const auto f = format({"mouth"});
    t.start(f);
    std::vector<float> a(size_t(f.dims()), 0.0f), b = a, half = a;
    setSd(b, f, "mouth", 0, 2.0);
    half[size_t(f.offset("mouth"))] = 0.5f * b[size_t(f.offset("mouth"))];
    t.push(0, a);
    t.push(GST_SECOND / 50, b);
    t.eos();
    auto out = t.pullAll();
    ASSERT_EQ(out.size(), 4u);  // 0, 10, 20, 30 ms (the tail up to 40 ms)
    const cv::Mat m0 = t.image(out[0]), m1 = t.image(out[1]), m2 = t.image(out[2]);
    EXPECT_FALSE(identical(m1, m0));
    EXPECT_FALSE(identical(m1, m2));
    EXPECT_TRUE(identical(m0, direct(modelParams(f, a)).rgba));
    EXPECT_TRUE(identical(m2, direct(modelParams(f, b)).rgba));  // exactly at a parameter frame's PTS
    EXPECT_TRUE(identical(m1, direct(modelParams(f, half)).rgba));  // halfway: the mean of the two
    EXPECT_TRUE(identical(t.image(out[3]), m2));                 // held after the last frame
    const hf::render::FaceRender r2 = direct(modelParams(f, b));
    EXPECT_LT((landmarksOf(out[2]) - r2.shape).cwiseAbs().maxCoeff(), 1e-3);
    unrefAll(out);
}

// ---- bad values ------------------------------------------------------------

TEST(HierRecon, NonFiniteValuesRepeatTheLastValidOnesWithOneWarning)
{
    REQUIRE_MODEL();
    Recon t("", "video/x-raw,framerate=50/1");
    const auto f = format({"mouth"});
    t.start(f);
    std::vector<float> a(size_t(f.dims()), 0.0f);
    setSd(a, f, "mouth", 0, 1.0);
    std::vector<float> nan = a;
    nan[0] = std::numeric_limits<float>::quiet_NaN();
    nan[1] = std::numeric_limits<float>::infinity();
    t.push(0, a);
    t.push(GST_SECOND / 50, nan);
    t.push(2 * GST_SECOND / 50, nan);
    t.eos();
    auto out = t.pullAll();
    ASSERT_EQ(out.size(), 3u);
    const std::string w = t.message(GST_MESSAGE_WARNING);
    EXPECT_NE(w.find("Non-finite"), std::string::npos) << w;
    EXPECT_EQ(t.message(GST_MESSAGE_WARNING), "") << "one warning per stream";
    EXPECT_EQ(t.counter("non-finite-values"), 4u);
    const cv::Mat m0 = t.image(out[0]);
    EXPECT_TRUE(identical(t.image(out[1]), m0));
    EXPECT_TRUE(identical(t.image(out[2]), m0));
    EXPECT_TRUE(landmarksOf(out[2]).allFinite());
    unrefAll(out);
}

TEST(HierRecon, ValuesAreClampedToThreeStandardDeviations)
{
    REQUIRE_MODEL();
    Recon t("", "video/x-raw,framerate=50/1");
    const auto f = format({"mouth"});
    t.start(f);
    std::vector<float> big(size_t(f.dims()), 0.0f), three = big;
    setSd(big, f, "mouth", 0, 10.0);
    setSd(three, f, "mouth", 0, 3.0);
    t.push(0, big);
    t.eos();
    auto out = t.pullAll();
    ASSERT_EQ(out.size(), 1u);
    EXPECT_TRUE(identical(t.image(out[0]), direct(modelParams(f, three)).rgba));
    EXPECT_EQ(t.counter("clamped-values"), 1u);
    unrefAll(out);
}

TEST(HierRecon, GapBuffersRepeatTheLastValidFrame)
{
    REQUIRE_MODEL();
    Recon t("", "video/x-raw,framerate=50/1");
    const auto f = format({"mouth"});
    t.start(f);
    std::vector<float> zero(size_t(f.dims()), 0.0f), a = zero, junk = zero;
    setSd(a, f, "mouth", 0, 2.0);
    setSd(junk, f, "mouth", 0, -2.0);  // a GAP buffer's values must not be used
    t.push(0, zero, true);            // GAP before any valid frame: the mean
    t.push(GST_SECOND / 50, a);
    t.push(2 * GST_SECOND / 50, junk, true);
    t.eos();
    auto out = t.pullAll();
    ASSERT_EQ(out.size(), 3u);
    EXPECT_TRUE(identical(t.image(out[0]), direct(modelParams(f, zero)).rgba));
    const cv::Mat m1 = t.image(out[1]);
    EXPECT_TRUE(identical(m1, direct(modelParams(f, a)).rgba));
    EXPECT_TRUE(identical(t.image(out[2]), m1));
    unrefAll(out);
}

// ---- keyframes -------------------------------------------------------------

const std::string kBlinkAt0 = R"({
  "format": "hierface-keyframes",
  "version": 1,
  "presets": [ { "preset": "blink", "time": 0.0 } ]
})";

TEST(HierRecon, KeyframesAreAddedToTheStream)
{
    REQUIRE_MODEL();
    const auto f = format({"mouth", "eye_l"});
    const auto* ml = model().target("eye_l").meaning(hf::model::Feature::EyeOpen);
    const auto* mr = model().target("eye_r").meaning(hf::model::Feature::EyeOpen);
    ASSERT_TRUE(ml && mr) << "the model has no eye-open meanings";
    std::vector<float> v(size_t(f.dims()), 0.0f);
    setSd(v, f, "eye_l", ml->mode, ml->sign * 1.0);  // a slightly wide left eye from the stream
    auto run = [&](const std::string& props, std::vector<cv::Mat>& img, std::vector<hf::Landmarks>& lm) {
        Recon t(props, "video/x-raw,framerate=50/1");
        t.start(f);
        for (int i = 0; i < 60; ++i) t.push(frameTime(guint64(i), 50, 1), v);
        t.eos();
        auto out = t.pullAll();
        EXPECT_EQ(out.size(), 60u);
        for (GstBuffer* b : out) {
            img.push_back(t.image(b));
            lm.push_back(landmarksOf(b));
        }
        unrefAll(out);
    };
    std::vector<cv::Mat> plain, blink;
    std::vector<hf::Landmarks> plainLm, blinkLm;
    run("", plain, plainLm);
    run("keyframes=" + writeFile("blink0.json", kBlinkAt0), blink, blinkLm);
    ASSERT_EQ(plain.size(), 60u);
    ASSERT_EQ(blink.size(), 60u);
    // 0.12 s (frame 6): the eyes fully closed by the blink, added to the stream's wide left eye.
    EXPECT_FALSE(identical(plain[6], blink[6]));
    // The change is in the eyes: the box of the left eye's points differs.
    const hf::Landmarks& p6 = plainLm[6];
    cv::Rect eye(cv::Point(int(p6.middleRows(36, 6).col(0).minCoeff()), int(p6.middleRows(36, 6).col(1).minCoeff())),
                 cv::Point(int(p6.middleRows(36, 6).col(0).maxCoeff()) + 1, int(p6.middleRows(36, 6).col(1).maxCoeff()) + 1));
    eye &= cv::Rect(cv::Point(0, 0), plain[6].size());
    ASSERT_FALSE(eye.empty());
    EXPECT_GT(cv::norm(plain[6](eye), blink[6](eye), cv::NORM_L1) / double(eye.area()), 1.0) << "the left eye closes";
    std::vector<float> expectV = v;
    const auto& l = model().target("eye_l");
    const auto& r = model().target("eye_r");
    std::vector<Eigen::VectorXd> expect = modelParams(f, expectV);
    expect[size_t(model().model->find("eye_l"))][ml->mode] += -ml->sign * 3.0 * l.standardDeviations[ml->mode];
    Eigen::VectorXd er = Eigen::VectorXd::Zero(r.modes);
    er[mr->mode] = -mr->sign * 3.0 * r.standardDeviations[mr->mode];
    expect[size_t(model().model->find("eye_r"))] = er;
    const hf::render::FaceRender want = direct(expect);
    EXPECT_LT(cv::norm(want.rgba, blink[6], cv::NORM_INF), 2.0);
    EXPECT_LT((want.shape - blinkLm[6]).cwiseAbs().maxCoeff(), 1e-3);
    // After the blink (0.40 s) the keyframes add nothing.
    EXPECT_TRUE(identical(plain[50], blink[50]));
    EXPECT_TRUE(identical(plain[0], blink[0]));
}

TEST(HierRecon, BadKeyframeFileIsAnErrorNamingTheLine)
{
    REQUIRE_MODEL();
    const std::string bad = writeFile("bad.json", R"({
  "format": "hierface-keyframes",
  "version": 1,
  "tracks": [ { "node": "mouth", "mode": 0, "keys": [
    [0, 0],
    [2, 1],
    [1, 0]
  ] } ]
})");
    GstElement* e = gst_element_factory_make("hierrecon", nullptr);
    ASSERT_NE(e, nullptr);
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(e, bus);
    auto errorOf = [&](const std::string& modelPath, const std::string& keyframes) {
        g_object_set(e, "model", modelPath.empty() ? nullptr : modelPath.c_str(), "keyframes",
                     keyframes.empty() ? nullptr : keyframes.c_str(), nullptr);
        EXPECT_EQ(gst_element_set_state(e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
        gst_element_set_state(e, GST_STATE_NULL);
        std::string text;
        if (GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
            GError* err = nullptr;
            gst_message_parse_error(m, &err, nullptr);
            text = err->message;
            g_error_free(err);
            gst_message_unref(m);
        }
        return text;
    };
    std::string msg = errorOf(model().path, bad);
    EXPECT_NE(msg.find("bad.json:7: tracks[0].keys[2]"), std::string::npos) << msg;
    msg = errorOf(model().path, "/nonexistent/k.json");
    EXPECT_NE(msg.find("/nonexistent/k.json"), std::string::npos) << msg;
    msg = errorOf("", "");
    EXPECT_NE(msg.find("model"), std::string::npos) << msg;
    msg = errorOf("/nonexistent/m.hface", "");
    EXPECT_NE(msg.find("/nonexistent/m.hface"), std::string::npos) << msg;
    const std::string corrupt = writeFile("corrupt.hface", "not a model at all\n");
    msg = errorOf(corrupt, "");
    EXPECT_NE(msg.find("corrupt.hface"), std::string::npos) << msg;
    gst_element_set_bus(e, nullptr);
    gst_object_unref(bus);
    gst_object_unref(e);
}

// ---- meta, EOS, flushing ---------------------------------------------------

TEST(HierRecon, EveryFrameCarriesTheLandmarksMeta)
{
    REQUIRE_MODEL();
    Recon t("keyframes=" + writeFile("blink0.json", kBlinkAt0));
    const auto f = format({"mouth"});
    t.start(f);
    std::vector<float> v(size_t(f.dims()), 0.0f);
    for (int i = 0; i < 25; ++i) {
        setSd(v, f, "mouth", 0, 2.0 * std::sin(i * 0.5));
        t.push(frameTime(guint64(i), 50, 1), v);
    }
    t.eos();
    auto out = t.pullAll();
    ASSERT_EQ(out.size(), 13u);  // 0..480 ms at 25 fps: t < 500 ms
    for (GstBuffer* b : out) {
        HfLandmarksMeta* m = hf_buffer_get_landmarks_meta(b);
        ASSERT_NE(m, nullptr);
        EXPECT_EQ(m->n_points, 68u);
        EXPECT_FLOAT_EQ(m->confidence, 1.0f);
        EXPECT_STREQ(g_quark_to_string(m->scheme), "ibug68");
        EXPECT_STREQ(g_quark_to_string(m->method), "synthetic");
        const cv::Mat img = t.image(b);
        for (guint i = 0; i < m->n_points; ++i) {
            const float x = m->points[2 * i], y = m->points[2 * i + 1];
            EXPECT_TRUE(x >= 0 && y >= 0 && x <= img.cols - 1 && y <= img.rows - 1) << i << ": " << x << "," << y;
        }
        // The face is opaque at the nose tip, transparent in the corner.
        EXPECT_EQ(img.at<cv::Vec4b>(int(std::lround(m->points[61])), int(std::lround(m->points[60])))[3], 255);
        EXPECT_EQ(img.at<cv::Vec4b>(0, 0)[3], 0);
    }
    unrefAll(out);
}

TEST(HierRecon, EosFlushesTheTail)
{
    REQUIRE_MODEL();
    Recon t("");  // 25 fps
    const auto f = format({"mouth"}, 10);
    t.start(f);
    const std::vector<float> zero(size_t(f.dims()), 0.0f);
    t.push(0, zero, false, GST_SECOND / 10);
    t.push(GST_SECOND / 10, zero, false, GST_SECOND / 10);
    auto before = t.pullAll();
    EXPECT_EQ(before.size(), 3u);  // 0, 40, 80 ms: up to the last PTS (100 ms)
    t.eos();
    auto tail = t.pullAll();
    ASSERT_EQ(tail.size(), 2u);  // 120, 160 ms: up to its end (200 ms)
    EXPECT_EQ(GST_BUFFER_PTS(tail[0]), 120 * GST_MSECOND);
    EXPECT_EQ(GST_BUFFER_PTS(tail[1]), 160 * GST_MSECOND);
    GstEvent* ev = nullptr;
    bool sawEos = false;
    while ((ev = gst_harness_try_pull_event(t.h))) {
        sawEos = sawEos || GST_EVENT_TYPE(ev) == GST_EVENT_EOS;
        gst_event_unref(ev);
    }
    EXPECT_TRUE(sawEos);
    unrefAll(before);
    unrefAll(tail);
}

TEST(HierRecon, FlushAndNewSegmentResetTheTimeline)
{
    REQUIRE_MODEL();
    Recon t("", "video/x-raw,framerate=50/1");
    const auto f = format({"mouth"});
    t.start(f);
    std::vector<float> a(size_t(f.dims()), 0.0f), b = a;
    setSd(a, f, "mouth", 0, -2.0);
    setSd(b, f, "mouth", 0, 2.0);
    for (int i = 0; i < 10; ++i) t.push(frameTime(guint64(i), 50, 1), a);
    auto first = t.pullAll();
    EXPECT_EQ(first.size(), 10u);
    // A flushing seek to 5.01 s: the new segment's frames start there, with
    // no interpolation towards the old stream.
    gst_harness_push_event(t.h, gst_event_new_flush_start());
    gst_harness_push_event(t.h, gst_event_new_flush_stop(TRUE));
    GstSegment seg;
    gst_segment_init(&seg, GST_FORMAT_TIME);
    seg.start = seg.time = seg.position = 5010 * GST_MSECOND;
    gst_harness_push_event(t.h, gst_event_new_segment(&seg));
    for (int i = 0; i < 5; ++i) t.push(5020 * GST_MSECOND + frameTime(guint64(i), 50, 1), b);
    t.eos();
    auto second = t.pullAll();
    // Output frames at 5.01 + k/50 s from the first at or after the first
    // parameter frame (5.02 s): 5.03 .. 5.11 s (the tail to 5.12 s).
    ASSERT_EQ(second.size(), 5u);
    EXPECT_EQ(GST_BUFFER_PTS(second[0]), 5030 * GST_MSECOND);
    EXPECT_TRUE(GST_BUFFER_FLAG_IS_SET(second[0], GST_BUFFER_FLAG_DISCONT));
    EXPECT_TRUE(identical(t.image(second[0]), direct(modelParams(f, b)).rgba));
    for (size_t k = 0; k < second.size(); ++k)
        EXPECT_EQ(GST_BUFFER_PTS(second[k]), 5010 * GST_MSECOND + frameTime(k + 1, 50, 1));
    unrefAll(first);
    unrefAll(second);
}

TEST(HierRecon, KeyframesrcPipelineRunsToEos)
{
    REQUIRE_MODEL();
    const std::string launch = "keyframesrc model=" + model().path + " keyframes=" +
                               writeFile("blink0.json", kBlinkAt0) + " ! hierrecon model=" + model().path +
                               " blink=true seed=3 ! video/x-raw,framerate=30/1 ! fakesink name=s sync=false";
    GError* err = nullptr;
    GstElement* pipe = gst_parse_launch(launch.c_str(), &err);
    ASSERT_NE(pipe, nullptr) << (err ? err->message : "");
    GstElement* sink = gst_bin_get_by_name(GST_BIN(pipe), "s");
    gst_element_set_state(pipe, GST_STATE_PLAYING);
    GstBus* bus = gst_element_get_bus(pipe);
    GstMessage* m = gst_bus_timed_pop_filtered(bus, 60 * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(GST_MESSAGE_TYPE(m), GST_MESSAGE_EOS);
    gst_message_unref(m);
    GstSample* last = nullptr;
    g_object_get(sink, "last-sample", &last, nullptr);
    ASSERT_NE(last, nullptr);
    // keyframesrc plays the last key (0.4 s) + 1 s: the last 30 fps frame before 1.4 s starts at 41/30 s.
    EXPECT_EQ(GST_BUFFER_PTS(gst_sample_get_buffer(last)), frameTime(41, 30, 1));
    gst_sample_unref(last);
    gst_object_unref(bus);
    gst_element_set_state(pipe, GST_STATE_NULL);
    gst_object_unref(sink);
    gst_object_unref(pipe);
}

// hierrecon's frames are what bgcompose's face pad expects: a second
// hierrecon (through videoconvert, which keeps the meta) is the background.
TEST(HierRecon, FeedsBgcompose)
{
    REQUIRE_MODEL();
    const std::string kf = writeFile("blink0.json", kBlinkAt0);
    const std::string src = "keyframesrc model=" + model().path + " keyframes=" + kf + " ! hierrecon model=" + model().path;
    const std::string launch = src + " ! c.face " + src + " width=320 height=360 ! videoconvert ! video/x-raw,format=BGRx ! " +
                               "c.background bgcompose name=c ! fakesink name=s sync=false";
    GError* err = nullptr;
    GstElement* pipe = gst_parse_launch(launch.c_str(), &err);
    ASSERT_NE(pipe, nullptr) << (err ? err->message : "");
    gst_element_set_state(pipe, GST_STATE_PLAYING);
    GstBus* bus = gst_element_get_bus(pipe);
    GstMessage* m = gst_bus_timed_pop_filtered(bus, 60 * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    ASSERT_NE(m, nullptr);
    if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
        GError* e = nullptr;
        gst_message_parse_error(m, &e, nullptr);
        ADD_FAILURE() << e->message;
        g_error_free(e);
    }
    gst_message_unref(m);
    GstElement* comp = gst_bin_get_by_name(GST_BIN(pipe), "c");
    GstElement* sink = gst_bin_get_by_name(GST_BIN(pipe), "s");
    guint64 passed = 1;
    g_object_get(comp, "passed-through", &passed, nullptr);
    EXPECT_EQ(passed, 0u) << "every background frame got the face";
    GstSample* last = nullptr;
    g_object_get(sink, "last-sample", &last, nullptr);
    ASSERT_NE(last, nullptr);
    HfLandmarksMeta* meta = hf_buffer_get_landmarks_meta(gst_sample_get_buffer(last));
    ASSERT_NE(meta, nullptr);
    EXPECT_STREQ(g_quark_to_string(meta->method), "bgcompose");
    gst_sample_unref(last);
    gst_object_unref(comp);
    gst_object_unref(sink);
    gst_object_unref(bus);
    gst_element_set_state(pipe, GST_STATE_NULL);
    gst_object_unref(pipe);
}

}  // namespace
