// landmarktrack: meta output on synthetic-speaker frames (dlib, against the
// exact ground truth), scaling through videoconvert ! videoscale, face-lost
// pass-through, bad paths at READY→PAUSED, odd strides, GRAY8 and
// landmark-file input/output. Tests named *LandmarkFile* do not use dlib and
// also run under valgrind (suite 'valgrind').
#include "hierface/core/landmark_file.hpp"
#include "hierface/gst/frame_wrap.hpp"
#include "hierface/gst/landmarks_meta.h"
#include "hierface/gst/media_reader.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/synthetic/speaker.hpp"
#include "hierface/track/dsm_tracker.hpp"
#include "hierface/track/landmark_tracker.hpp"
#include "test_support.hpp"

#include <gst/check/gstharness.h>
#include <gst/video/video.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <string>

namespace {

using hf::Landmarks;

std::vector<float> toneBursts(int rate, double seconds)
{
    std::vector<float> a(static_cast<size_t>(rate * seconds), 0.0f);
    for (size_t i = static_cast<size_t>(0.3 * rate); i < static_cast<size_t>(0.9 * rate); ++i)
        a[i] = static_cast<float>(0.3 * std::sin(2.0 * M_PI * 220.0 * i / rate));
    return a;
}

struct Speaker {
    explicit Speaker(int width = 360, int height = 288) : speaker(21, options(width, height))
    {
        clip = speaker.makeClipFromAudio("bbaf2n", toneBursts(16000, 1.2), 16000, {{0, 30000, "sil"}}, 4);
    }
    static hf::synthetic::SpeakerOptions options(int w, int h)
    {
        hf::synthetic::SpeakerOptions o;
        o.render.width = w;
        o.render.height = h;
        return o;
    }
    cv::Mat frame(int k)
    {
        cv::Mat f;
        speaker.renderFrame(clip, k, f);
        return f;
    }
    const Landmarks& truth(int k) const { return clip.frames[k].landmarks; }
    hf::synthetic::SyntheticSpeaker speaker;
    hf::synthetic::SyntheticClip clip;
};

const char* formatName(GstVideoFormat f) { return gst_video_format_to_string(f); }

// A buffer of `format` holding the BGR image, rows at the format's padded
// stride (the stride-correctness the element must honour).
GstBuffer* makeBuffer(const cv::Mat& bgr, GstVideoFormat format, GstClockTime pts)
{
    GstVideoInfo info;
    gst_video_info_set_format(&info, format, bgr.cols, bgr.rows);
    GstBuffer* buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info), nullptr);
    GstVideoFrame frame;
    EXPECT_TRUE(gst_video_frame_map(&frame, &info, buf, GST_MAP_WRITE));
    cv::Mat view = hf::gst::wrapFrame(&frame);
    EXPECT_EQ(view.step[0], static_cast<size_t>(GST_VIDEO_INFO_PLANE_STRIDE(&info, 0)));
    switch (format) {
    case GST_VIDEO_FORMAT_BGR: bgr.copyTo(view); break;
    case GST_VIDEO_FORMAT_RGB: cv::cvtColor(bgr, view, cv::COLOR_BGR2RGB); break;
    case GST_VIDEO_FORMAT_BGRx: cv::cvtColor(bgr, view, cv::COLOR_BGR2BGRA); break;
    case GST_VIDEO_FORMAT_GRAY8: cv::cvtColor(bgr, view, cv::COLOR_BGR2GRAY); break;
    default: ADD_FAILURE() << "unsupported test format";
    }
    gst_video_frame_unmap(&frame);
    GST_BUFFER_PTS(buf) = pts;
    GST_BUFFER_DURATION(buf) = GST_SECOND / 25;
    return buf;
}

std::string caps(GstVideoFormat f, int w, int h)
{
    return std::string("video/x-raw,format=") + formatName(f) + ",width=" + std::to_string(w) +
           ",height=" + std::to_string(h) + ",framerate=25/1";
}

Landmarks metaPoints(const HfLandmarksMeta* m)
{
    Landmarks p;
    for (int i = 0; i < hf::kNumLandmarks; ++i) p.row(i) << m->points[2 * i], m->points[2 * i + 1];
    return p;
}

double meanError(const Landmarks& a, const Landmarks& b, int first = 0, int last = 67)
{
    double s = 0;
    for (int i = first; i <= last; ++i) s += (a.row(i) - b.row(i)).norm();
    return s / (last - first + 1);
}

// The harness element's bus, so warnings can be counted.
GstBus* attachBus(GstHarness* h)
{
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(h->element, bus);
    return bus;
}

// Drops pending messages (they hold references to their sources) and the bus.
void releaseBus(GstElement* e, GstBus* bus)
{
    gst_bus_set_flushing(bus, TRUE);
    gst_element_set_bus(e, nullptr);
    gst_object_unref(bus);
}

int countMessages(GstBus* bus, GstMessageType type)
{
    int n = 0;
    while (GstMessage* m = gst_bus_pop_filtered(bus, type)) {
        ++n;
        gst_message_unref(m);
    }
    return n;
}

class LandmarkTrack : public ::testing::Test {
protected:
    void SetUp() override { hf::gst::ensureInit(); }
};

// Pushes one frame through `h` (caps set by the caller) and checks the
// dlib landmarks against the synthetic truth.
void expectDlibLandmarks(GstHarness* h, Speaker& s, GstVideoFormat format, int k)
{
    GstBuffer* out = gst_harness_push_and_pull(h, makeBuffer(s.frame(k), format, k * GST_SECOND / 25));
    ASSERT_NE(out, nullptr);
    HfLandmarksMeta* m = hf_buffer_get_landmarks_meta(out);
    ASSERT_NE(m, nullptr) << formatName(format);
    EXPECT_EQ(m->n_points, 68u);
    EXPECT_STREQ(g_quark_to_string(m->method), "dlib");
    EXPECT_STREQ(g_quark_to_string(m->scheme), "ibug68");
    EXPECT_GT(m->confidence, 0.5f);
    const Landmarks p = metaPoints(m);
    // dlib's brow and jaw conventions differ from the renderer's by a few
    // px (bench_dlib reports them); the inner face must agree closely.
    EXPECT_LT(meanError(p, s.truth(k), 48, 67), 3.5) << "mouth, " << formatName(format);
    EXPECT_LT(meanError(p, s.truth(k), 27, 47), 5.0) << "nose+eyes, " << formatName(format);
    EXPECT_LT(meanError(p, s.truth(k)), 7.0) << "all, " << formatName(format);
    GstVideoRegionOfInterestMeta* roi = gst_buffer_get_video_region_of_interest_meta_id(out, 0);
    ASSERT_NE(roi, nullptr);
    EXPECT_STREQ(g_quark_to_string(roi->roi_type), "face");
    const double mx = s.truth(k).col(0).mean(), my = s.truth(k).col(1).mean();
    EXPECT_TRUE(mx > roi->x && mx < roi->x + roi->w && my > roi->y && my < roi->y + roi->h);
    EXPECT_NE(gst_video_region_of_interest_meta_get_param(roi, "landmarktrack"), nullptr);
    gst_buffer_unref(out);
}

TEST_F(LandmarkTrack, DlibMetaOnSyntheticSpeaker)
{
    Speaker s;
    GstHarness* h = gst_harness_new_parse("landmarktrack detect-interval=5");
    gst_harness_set_src_caps_str(h, caps(GST_VIDEO_FORMAT_BGR, 360, 288).c_str());
    for (int k = 0; k < 8; ++k) expectDlibLandmarks(h, s, GST_VIDEO_FORMAT_BGR, k);
    gst_harness_teardown(h);
}

TEST_F(LandmarkTrack, OddWidthAndGrayAreStrideCorrect)
{
    Speaker s(361, 289);
    for (GstVideoFormat f : {GST_VIDEO_FORMAT_RGB, GST_VIDEO_FORMAT_GRAY8, GST_VIDEO_FORMAT_BGRx}) {
        GstHarness* h = gst_harness_new("landmarktrack");
        gst_harness_set_src_caps_str(h, caps(f, 361, 289).c_str());
        expectDlibLandmarks(h, s, f, 3);
        gst_harness_teardown(h);
    }
}

TEST_F(LandmarkTrack, DrawChangesOnlyPixelsNearTheLandmarks)
{
    Speaker s;
    const cv::Mat bgr = s.frame(2);
    GstHarness* h = gst_harness_new_parse("landmarktrack draw=true");
    gst_harness_set_src_caps_str(h, caps(GST_VIDEO_FORMAT_BGR, 360, 288).c_str());
    GstBuffer* out = gst_harness_push_and_pull(h, makeBuffer(bgr, GST_VIDEO_FORMAT_BGR, 0));
    GstMapInfo map;
    ASSERT_TRUE(gst_buffer_map(out, &map, GST_MAP_READ));
    const cv::Mat drawn(288, 360, CV_8UC3, map.data, GST_ROUND_UP_4(360 * 3));
    cv::Mat diff;
    cv::absdiff(drawn, bgr, diff);
    cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::countNonZero(diff), 200);
    const Landmarks p = metaPoints(hf_buffer_get_landmarks_meta(out));
    const cv::Rect2d box(p.col(0).minCoeff() - 4, p.col(1).minCoeff() - 4, p.col(0).maxCoeff() - p.col(0).minCoeff() + 8,
                         p.col(1).maxCoeff() - p.col(1).minCoeff() + 8);
    diff(cv::Rect(box) & cv::Rect(0, 0, 360, 288)).setTo(0);
    EXPECT_EQ(cv::countNonZero(diff), 0) << "drawing outside the face";
    gst_buffer_unmap(out, &map);
    gst_buffer_unref(out);
    gst_harness_teardown(h);
}

TEST_F(LandmarkTrack, DlibPointsSurviveVideoconvertVideoscale)
{
    Speaker s;
    GstHarness* plain = gst_harness_new("landmarktrack");
    gst_harness_set_src_caps_str(plain, caps(GST_VIDEO_FORMAT_BGR, 360, 288).c_str());
    GstHarness* scaled = gst_harness_new_parse(
        "landmarktrack ! videoconvert ! videoscale ! capsfilter caps=video/x-raw,format=I420,width=720,height=432");
    gst_harness_set_src_caps_str(scaled, caps(GST_VIDEO_FORMAT_BGR, 360, 288).c_str());
    const cv::Mat f = s.frame(5);
    GstBuffer* a = gst_harness_push_and_pull(plain, makeBuffer(f, GST_VIDEO_FORMAT_BGR, 0));
    GstBuffer* b = gst_harness_push_and_pull(scaled, makeBuffer(f, GST_VIDEO_FORMAT_BGR, 0));
    ASSERT_NE(hf_buffer_get_landmarks_meta(a), nullptr);
    ASSERT_NE(hf_buffer_get_landmarks_meta(b), nullptr) << "meta dropped by videoconvert/videoscale";
    const Landmarks pa = metaPoints(hf_buffer_get_landmarks_meta(a));
    const Landmarks pb = metaPoints(hf_buffer_get_landmarks_meta(b));
    for (int i = 0; i < 68; ++i) {
        EXPECT_NEAR(pb(i, 0), (pa(i, 0) + 0.5) * 2.0 - 0.5, 1e-3);
        EXPECT_NEAR(pb(i, 1), (pa(i, 1) + 0.5) * 1.5 - 0.5, 1e-3);
    }
    EXPECT_LT(meanError(pb, (s.truth(5).array() + 0.5).matrix() * Eigen::Vector2d(2.0, 1.5).asDiagonal() -
                                Landmarks::Constant(0.5), 48, 67), 2 * 3.5);
    gst_buffer_unref(a);
    gst_buffer_unref(b);
    gst_harness_teardown(plain);
    gst_harness_teardown(scaled);
}

TEST_F(LandmarkTrack, LargestOfTwoFacesWins)
{
    Speaker s;
    const cv::Mat f = s.frame(3);
    cv::Mat canvas(288, 720, CV_8UC3, cv::Scalar(120, 100, 80)), small;
    cv::resize(f, small, cv::Size(), 0.7, 0.7, cv::INTER_AREA);
    small.copyTo(canvas(cv::Rect(0, 20, small.cols, small.rows)));
    f.copyTo(canvas(cv::Rect(360, 0, 360, 288)));
    GstHarness* h = gst_harness_new("landmarktrack");
    gst_harness_set_src_caps_str(h, caps(GST_VIDEO_FORMAT_BGR, 720, 288).c_str());
    GstBuffer* out = gst_harness_push_and_pull(h, makeBuffer(canvas, GST_VIDEO_FORMAT_BGR, 0));
    const HfLandmarksMeta* m = hf_buffer_get_landmarks_meta(out);
    ASSERT_NE(m, nullptr);
    Landmarks expected = s.truth(3);
    expected.col(0).array() += 360;
    GstVideoRegionOfInterestMeta* roi = gst_buffer_get_video_region_of_interest_meta_id(out, 0);
    EXPECT_LT(meanError(metaPoints(m), expected, 48, 67), 3.5)
        << "not the larger face: box " << roi->x << "," << roi->y << " " << roi->w << "x" << roi->h;
    gst_buffer_unref(out);
    gst_harness_teardown(h);
}

TEST_F(LandmarkTrack, FaceLostPassesBuffersWithOneWarning)
{
    GstHarness* h = gst_harness_new("landmarktrack");
    GstBus* bus = attachBus(h);
    gst_harness_set_src_caps_str(h, caps(GST_VIDEO_FORMAT_BGR, 360, 288).c_str());
    const cv::Mat blank(288, 360, CV_8UC3, cv::Scalar(90, 90, 90));
    for (int k = 0; k < 6; ++k) {
        GstBuffer* out = gst_harness_push_and_pull(h, makeBuffer(blank, GST_VIDEO_FORMAT_BGR, k * GST_SECOND / 25));
        ASSERT_NE(out, nullptr) << "buffer " << k << " was not passed on";
        EXPECT_EQ(hf_buffer_get_landmarks_meta(out), nullptr);
        EXPECT_EQ(gst_buffer_get_video_region_of_interest_meta(out), nullptr);
        gst_buffer_unref(out);
    }
    EXPECT_EQ(countMessages(bus, GST_MESSAGE_WARNING), 1);
    EXPECT_EQ(countMessages(bus, GST_MESSAGE_ERROR), 0);
    releaseBus(h->element, bus);
    gst_harness_teardown(h);
}

TEST_F(LandmarkTrack, TinyFramesHaveNoFaceAndNoCrash)
{
    for (auto [w, hgt] : {std::pair{1, 1}, std::pair{17, 13}}) {
        GstHarness* h = gst_harness_new("landmarktrack");
        gst_harness_set_src_caps_str(h, caps(GST_VIDEO_FORMAT_RGB, w, hgt).c_str());
        const cv::Mat f(hgt, w, CV_8UC3, cv::Scalar(10, 200, 30));
        GstBuffer* out = gst_harness_push_and_pull(h, makeBuffer(f, GST_VIDEO_FORMAT_RGB, 0));
        ASSERT_NE(out, nullptr);
        EXPECT_EQ(hf_buffer_get_landmarks_meta(out), nullptr);
        gst_buffer_unref(out);
        gst_harness_teardown(h);
    }
}

// READY→PAUSED must fail with a RESOURCE error whose message names `path`.
void expectStartError(const std::string& props, const std::string& path)
{
    GstElement* e = gst_element_factory_make("landmarktrack", nullptr);
    ASSERT_NE(e, nullptr);
    gst_util_set_object_arg(G_OBJECT(e), props.c_str(), path.c_str());
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(e, bus);
    EXPECT_EQ(gst_element_set_state(e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE) << props << "=" << path;
    GstMessage* msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
    ASSERT_NE(msg, nullptr) << "no error message for " << props;
    GError* err = nullptr;
    gst_message_parse_error(msg, &err, nullptr);
    EXPECT_EQ(err->domain, GST_RESOURCE_ERROR);
    EXPECT_NE(std::string(err->message).find(path), std::string::npos) << err->message;
    g_error_free(err);
    gst_message_unref(msg);
    gst_element_set_state(e, GST_STATE_NULL);
    releaseBus(e, bus);
    gst_object_unref(e);
}

TEST_F(LandmarkTrack, BadPredictorFailsAtReadyToPaused)
{
    const std::string dir = hf::test::scratchDir("landmarktrack-bad-predictor");
    expectStartError("predictor", dir + "/missing.dat");
    std::ofstream(dir + "/corrupt.dat") << "this is not a shape predictor\n";
    expectStartError("predictor", dir + "/corrupt.dat");
}

TEST_F(LandmarkTrack, DsmWithoutTrackerModelFailsAtReadyToPaused)
{
    GstElement* e = gst_element_factory_make("landmarktrack", nullptr);
    gst_util_set_object_arg(G_OBJECT(e), "method", "dsm");
    gst_util_set_object_arg(G_OBJECT(e), "model", "/nonexistent/speaker.hface");
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(e, bus);
    EXPECT_EQ(gst_element_set_state(e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
    GstMessage* msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
    ASSERT_NE(msg, nullptr);
    GError* err = nullptr;
    gst_message_parse_error(msg, &err, nullptr);
    EXPECT_EQ(err->domain, GST_RESOURCE_ERROR);
    EXPECT_NE(std::string(err->message).find("/nonexistent/speaker.hface"), std::string::npos) << err->message;
    g_error_free(err);
    gst_message_unref(msg);
    gst_element_set_state(e, GST_STATE_NULL);
    releaseBus(e, bus);
    gst_object_unref(e);
}

// method=dsm with a speaker model whose /tracker was trained on exact
// synthetic labels of other frames of the same clip.
TEST_F(LandmarkTrack, DsmMethodUsesTheModelsTracker)
{
    Speaker s;
    std::vector<cv::Mat> grays;
    std::vector<Landmarks> shapes;
    for (int k = 0; k < static_cast<int>(s.clip.frames.size()); k += 3) {
        cv::Mat g;
        hf::track::toGray(s.frame(k), false, g);
        grays.push_back(g.clone());
        shapes.push_back(s.truth(k));
    }
    const std::string model = hf::test::scratchDir("landmarktrack-dsm") + "/speaker.hface";
    {
        hf::io::ModelWriter w = hf::io::ModelWriter::create(model);
        hf::track::DsmModel::train(grays, shapes, hf::track::DsmOptions{}).save(w);
        w.commit();
    }
    GstHarness* h = gst_harness_new_parse(("landmarktrack method=dsm model=" + model).c_str());
    gst_harness_set_src_caps_str(h, caps(GST_VIDEO_FORMAT_BGR, 360, 288).c_str());
    double mouth = 0;
    const int frames[] = {1, 2, 4, 5, 7};
    for (int k : frames) {
        GstBuffer* out = gst_harness_push_and_pull(h, makeBuffer(s.frame(k), GST_VIDEO_FORMAT_BGR, k * GST_SECOND / 25));
        const HfLandmarksMeta* m = hf_buffer_get_landmarks_meta(out);
        ASSERT_NE(m, nullptr) << "frame " << k;
        EXPECT_STREQ(g_quark_to_string(m->method), "dsm");
        mouth += meanError(metaPoints(m), s.truth(k), 48, 67);
        gst_buffer_unref(out);
    }
    EXPECT_LT(mouth / 5, 3.5) << "mean mouth error of the DSM tracker";
    gst_harness_teardown(h);
}

// A landmark file of 4 frames at 180×144 with distinct, known points.
hf::LandmarkTrack smallTrack()
{
    hf::LandmarkTrack t;
    t.clip = "known.mpg";
    t.width = 180;
    t.height = 144;
    for (int k = 0; k < 4; ++k) {
        hf::LandmarkFrame f;
        f.index = k;
        f.time = k * 0.04;
        if (k == 2) {
            t.frames.push_back(f);  // no face
            continue;
        }
        f.method = k == 3 ? "manual" : "dlib";
        f.confidence = 0.5 + 0.1 * k;
        for (int i = 0; i < 68; ++i) f.points.row(i) << 40 + i + 10 * k, 30 + 0.5 * i + k;
        t.frames.push_back(f);
    }
    return t;
}

TEST_F(LandmarkTrack, LandmarkFileMatchedByTimestampAndScaled)
{
    const std::string dir = hf::test::scratchDir("landmarktrack-file");
    const hf::LandmarkTrack t = smallTrack();
    hf::writeLandmarkFile(dir + "/known.landmarks", t);
    GstHarness* h = gst_harness_new_parse(("landmarktrack landmark-file=" + dir + "/known.landmarks").c_str());
    GstBus* bus = attachBus(h);
    gst_harness_set_src_caps_str(h, caps(GST_VIDEO_FORMAT_BGR, 360, 288).c_str());
    const cv::Mat blank(288, 360, CV_8UC3, cv::Scalar(0, 0, 0));
    // Out of order and a little off the nominal times: matching is by time.
    const struct {
        GstClockTime pts;
        int frame;  // expected file frame, -1 = none
    } cases[] = {{3 * GST_SECOND / 25 + GST_MSECOND, 3}, {GST_SECOND / 25 - 3 * GST_MSECOND, 1}, {0, 0},
                 {2 * GST_SECOND / 25, -1}, {GST_SECOND, -1}};
    for (const auto& c : cases) {
        GstBuffer* out = gst_harness_push_and_pull(h, makeBuffer(blank, GST_VIDEO_FORMAT_BGR, c.pts));
        const HfLandmarksMeta* m = hf_buffer_get_landmarks_meta(out);
        if (c.frame < 0) {
            EXPECT_EQ(m, nullptr) << "pts " << c.pts;
        } else {
            ASSERT_NE(m, nullptr) << "pts " << c.pts;
            const hf::LandmarkFrame& f = t.frames[c.frame];
            EXPECT_STREQ(g_quark_to_string(m->method), f.method.c_str());
            EXPECT_NEAR(m->confidence, f.confidence, 1e-4);
            for (int i = 0; i < 68; ++i) {
                EXPECT_NEAR(m->points[2 * i], (f.points(i, 0) + 0.5) * 2 - 0.5, 1e-3);
                EXPECT_NEAR(m->points[2 * i + 1], (f.points(i, 1) + 0.5) * 2 - 0.5, 1e-3);
            }
        }
        gst_buffer_unref(out);
    }
    EXPECT_EQ(countMessages(bus, GST_MESSAGE_WARNING), 1);
    releaseBus(h->element, bus);
    gst_harness_teardown(h);
}

TEST_F(LandmarkTrack, LandmarkFileBadPathsFailAtReadyToPaused)
{
    const std::string dir = hf::test::scratchDir("landmarktrack-bad-file");
    expectStartError("landmark-file", dir + "/missing.landmarks");
    std::ofstream(dir + "/corrupt.landmarks") << "hierface-landmarks 1\nscheme ibug68\nframes 3\n0 0 1 dlib 1 2\n";
    expectStartError("landmark-file", dir + "/corrupt.landmarks");
}

TEST_F(LandmarkTrack, LandmarkFilePointsScaleThroughVideoscale)
{
    const std::string dir = hf::test::scratchDir("landmarktrack-file-scale");
    const hf::LandmarkTrack t = smallTrack();
    hf::writeLandmarkFile(dir + "/known.landmarks", t);
    GstHarness* h = gst_harness_new_parse(("landmarktrack landmark-file=" + dir +
                                           "/known.landmarks ! videoconvert ! videoscale ! "
                                           "capsfilter caps=video/x-raw,format=I420,width=270,height=432")
                                              .c_str());
    gst_harness_set_src_caps_str(h, caps(GST_VIDEO_FORMAT_RGB, 180, 144).c_str());
    const cv::Mat blank(144, 180, CV_8UC3, cv::Scalar(0, 0, 0));
    GstBuffer* out = gst_harness_push_and_pull(h, makeBuffer(blank, GST_VIDEO_FORMAT_RGB, GST_SECOND / 25));
    const HfLandmarksMeta* m = hf_buffer_get_landmarks_meta(out);
    ASSERT_NE(m, nullptr) << "meta dropped by videoconvert/videoscale";
    for (int i = 0; i < 68; ++i) {
        EXPECT_NEAR(m->points[2 * i], (t.frames[1].points(i, 0) + 0.5) * 1.5 - 0.5, 1e-3);
        EXPECT_NEAR(m->points[2 * i + 1], (t.frames[1].points(i, 1) + 0.5) * 3.0 - 0.5, 1e-3);
    }
    gst_buffer_unref(out);
    gst_harness_teardown(h);
}

TEST_F(LandmarkTrack, LandmarkFileOutWrittenAtEosWithMessages)
{
    const std::string dir = hf::test::scratchDir("landmarktrack-out");
    const hf::LandmarkTrack t = smallTrack();
    hf::writeLandmarkFile(dir + "/in.landmarks", t);
    const std::string out = dir + "/out.landmarks";
    GstHarness* h = gst_harness_new_parse(
        ("landmarktrack post-messages=true landmark-file=" + dir + "/in.landmarks landmark-out=" + out).c_str());
    GstBus* bus = attachBus(h);
    gst_harness_set_src_caps_str(h, caps(GST_VIDEO_FORMAT_GRAY8, 180, 144).c_str());
    const cv::Mat blank(144, 180, CV_8UC3, cv::Scalar(0, 0, 0));
    for (int k = 0; k < 4; ++k) gst_buffer_unref(gst_harness_push_and_pull(h, makeBuffer(blank, GST_VIDEO_FORMAT_GRAY8, k * GST_SECOND / 25)));
    EXPECT_FALSE(std::ifstream(out).good()) << "written before EOS";
    ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_eos()));
    const hf::LandmarkTrack r = hf::readLandmarkFile(out);
    EXPECT_EQ(r.width, 180);
    EXPECT_EQ(r.height, 144);
    ASSERT_EQ(r.frames.size(), 4u);
    EXPECT_EQ(r.facesFound(), 3);
    for (int k = 0; k < 4; ++k) {
        EXPECT_EQ(r.frames[k].method, t.frames[k].method);
        EXPECT_NEAR(r.frames[k].time, t.frames[k].time, 1e-6);
        if (t.frames[k].hasFace()) {
            EXPECT_LT((r.frames[k].points - t.frames[k].points).cwiseAbs().maxCoeff(), 1e-3);
        }
    }
    int messages = 0, withPoints = 0;
    while (GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT)) {
        const GstStructure* s = gst_message_get_structure(m);
        if (gst_structure_has_name(s, "landmarktrack")) {
            ++messages;
            const GValue* pts = gst_structure_get_value(s, "points");
            if (pts) {
                ++withPoints;
                EXPECT_EQ(gst_value_array_get_size(pts), 136u);
            }
        }
        gst_message_unref(m);
    }
    EXPECT_EQ(messages, 4);
    EXPECT_EQ(withPoints, 3);
    releaseBus(h->element, bus);
    gst_harness_teardown(h);
}

}  // namespace
