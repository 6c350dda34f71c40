// The bgcompose element in appsrc ×2 → bgcompose → appsink pipelines: output
// caps follow the background, frames without landmarks pass bit-identical,
// the face lands where its shape says, face-eos hold/stop, and the face frame
// chosen for each background frame by running time (25 fps background with
// 50 and 30 fps faces, 10 minutes, no drift); and the I420 plane helpers it
// uses (plugins/common i420_frame.hpp: strides, odd sizes, even alignment).
#include "hierface/core/error.hpp"
#include "hierface/gst/i420_frame.hpp"
#include "hierface/gst/landmarks_meta.h"
#include "hierface/synthetic/face_model.hpp"
#include "test_support.hpp"

#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <functional>
#include <string>
#include <thread>

namespace {

class GstEnv : public ::testing::Environment {
public:
    void SetUp() override { gst_init(nullptr, nullptr); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new GstEnv);

std::string videoCaps(const char* format, int w, int h, int fpsN, int fpsD = 1)
{
    return "video/x-raw,format=" + std::string(format) + ",width=" + std::to_string(w) + ",height=" +
           std::to_string(h) + ",framerate=" + std::to_string(fpsN) + "/" + std::to_string(fpsD);
}

// The synthetic mean face scaled into a w x h frame.
hf::Landmarks smallShape(int w, int h)
{
    const hf::Landmarks m = hf::synthetic::FaceModel().meanShape();
    const Eigen::RowVector2d c = m.colwise().mean();
    const double k = 0.5 * h / (m.col(1).maxCoeff() - m.col(1).minCoeff());
    hf::Landmarks s = (m.rowwise() - c) * k;
    s.rowwise() += Eigen::RowVector2d(0.5 * w, 0.55 * h);
    return s;
}

void addLandmarks(GstBuffer* b, const hf::Landmarks& p)
{
    gfloat xy[2 * hf::kNumLandmarks];
    for (int i = 0; i < hf::kNumLandmarks; ++i) xy[2 * i] = gfloat(p(i, 0)), xy[2 * i + 1] = gfloat(p(i, 1));
    hf_buffer_add_landmarks_meta(b, xy, hf::kNumLandmarks, 1.0f, "ibug68", "truth");
}

// A buffer of `caps` (a packed format of m's channel count, or I420 from a
// BGR m) holding m, rows at the format's stride.
GstBuffer* bufferFrom(const cv::Mat& m, const std::string& caps)
{
    GstCaps* c = gst_caps_from_string(caps.c_str());
    GstVideoInfo info;
    EXPECT_TRUE(gst_video_info_from_caps(&info, c));
    gst_caps_unref(c);
    GstBuffer* b = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info), nullptr);
    GstVideoFrame f;
    EXPECT_TRUE(gst_video_frame_map(&f, &info, b, GST_MAP_WRITE));
    if (GST_VIDEO_INFO_FORMAT(&info) == GST_VIDEO_FORMAT_I420) {
        cv::Mat yuv;
        cv::cvtColor(m, yuv, cv::COLOR_BGR2YUV_I420);
        const int w = m.cols, h = m.rows;
        for (int y = 0; y < h; ++y)
            memcpy(static_cast<guint8*>(GST_VIDEO_FRAME_PLANE_DATA(&f, 0)) + y * GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0),
                   yuv.ptr(y), size_t(w));
        for (int p = 1; p <= 2; ++p)
            for (int y = 0; y < h / 2; ++y)
                memcpy(static_cast<guint8*>(GST_VIDEO_FRAME_PLANE_DATA(&f, p)) + y * GST_VIDEO_FRAME_PLANE_STRIDE(&f, p),
                       yuv.ptr(h) + (p - 1) * (w / 2) * (h / 2) + y * (w / 2), size_t(w / 2));
    } else {
        for (int y = 0; y < m.rows; ++y)
            memcpy(static_cast<guint8*>(GST_VIDEO_FRAME_PLANE_DATA(&f, 0)) + y * GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0),
                   m.ptr(y), m.cols * m.elemSize());
    }
    gst_video_frame_unmap(&f);
    return b;
}

// Every plane's visible bytes of a mapped frame, row by row.
std::vector<guint8> planeBytes(GstVideoFrame* f)
{
    std::vector<guint8> v;
    for (guint p = 0; p < GST_VIDEO_FRAME_N_PLANES(f); ++p) {
        const int rows = GST_VIDEO_FRAME_COMP_HEIGHT(f, p);
        const int bytes = GST_VIDEO_FRAME_COMP_WIDTH(f, p) * GST_VIDEO_FRAME_COMP_PSTRIDE(f, p);
        for (int y = 0; y < rows; ++y) {
            const guint8* r = static_cast<const guint8*>(GST_VIDEO_FRAME_PLANE_DATA(f, p)) + y * GST_VIDEO_FRAME_PLANE_STRIDE(f, p);
            v.insert(v.end(), r, r + bytes);
        }
    }
    return v;
}

using Maker = std::function<GstBuffer*(int)>;
using Consumer = std::function<void(GstSample*)>;

// appsrc name=bg ! c.background, appsrc name=face ! c.face, bgcompose ! appsink.
struct Pipeline {
    GstElement* pipe = nullptr;
    GstElement *bg = nullptr, *face = nullptr, *comp = nullptr, *sink = nullptr;
    Pipeline(const std::string& bgCaps, const std::string& faceCaps, const std::string& props = "")
    {
        const std::string launch = "appsrc name=bg format=time block=true caps=\"" + bgCaps + "\" ! c.background " +
                                   "appsrc name=face format=time block=true caps=\"" + faceCaps + "\" ! c.face " +
                                   "bgcompose name=c " + props + " ! appsink name=sink sync=false";
        GError* err = nullptr;
        pipe = gst_parse_launch(launch.c_str(), &err);
        EXPECT_EQ(err, nullptr) << (err ? err->message : "");
        if (err) g_error_free(err);
        bg = gst_bin_get_by_name(GST_BIN(pipe), "bg");
        face = gst_bin_get_by_name(GST_BIN(pipe), "face");
        comp = gst_bin_get_by_name(GST_BIN(pipe), "c");
        sink = gst_bin_get_by_name(GST_BIN(pipe), "sink");
    }
    ~Pipeline()
    {
        gst_element_set_state(pipe, GST_STATE_NULL);
        for (GstElement* e : {bg, face, comp, sink}) gst_object_unref(e);
        gst_object_unref(pipe);
    }
    static void push(GstElement* src, int n, int fpsN, int fpsD, const Maker& make)
    {
        for (int i = 0; i < n; ++i) {
            GstBuffer* b = make(i);
            const GstClockTime t = gst_util_uint64_scale(GstClockTime(i), GST_SECOND * fpsD, fpsN);
            GST_BUFFER_PTS(b) = t;
            GST_BUFFER_DURATION(b) = gst_util_uint64_scale(GstClockTime(i + 1), GST_SECOND * fpsD, fpsN) - t;
            if (gst_app_src_push_buffer(GST_APP_SRC(src), b) != GST_FLOW_OK) break;  // downstream ended
        }
        gst_app_src_end_of_stream(GST_APP_SRC(src));
    }
    // Runs to EOS; returns the number of output buffers. Fails on an ERROR.
    int run(int nBg, int bgFps, const Maker& bgMake, int nFace, int faceFps, const Maker& faceMake, const Consumer& use)
    {
        EXPECT_NE(gst_element_set_state(pipe, GST_STATE_PLAYING), GST_STATE_CHANGE_FAILURE);
        std::thread a([&] { push(bg, nBg, bgFps, 1, bgMake); });
        std::thread b([&] { push(face, nFace, faceFps, 1, faceMake); });
        int count = 0;
        for (;;) {
            GstSample* s = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 20 * GST_SECOND);
            if (!s) break;
            use(s);
            gst_sample_unref(s);
            ++count;
        }
        EXPECT_TRUE(gst_app_sink_is_eos(GST_APP_SINK(sink))) << "no EOS (timed out)";
        GstBus* bus = gst_element_get_bus(pipe);
        GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
        if (m) {
            GError* e = nullptr;
            gst_message_parse_error(m, &e, nullptr);
            ADD_FAILURE() << "pipeline error: " << e->message;
            g_error_free(e);
            gst_message_unref(m);
        }
        gst_object_unref(bus);
        gst_element_set_state(pipe, GST_STATE_NULL);  // unblocks pushers after an early EOS
        a.join();
        b.join();
        return count;
    }
    guint64 passedThrough() const
    {
        guint64 v = 0;
        g_object_get(comp, "passed-through", &v, nullptr);
        return v;
    }
};

// A face that covers its whole frame in one colour that encodes `index`.
GstBuffer* indexFace(int index, int w, int h, const hf::Landmarks& shape)
{
    cv::Mat m(h, w, CV_8UC4, cv::Scalar(index & 0xff, (index >> 8) & 0xff, 77, 255));
    GstBuffer* b = bufferFrom(m, videoCaps("RGBA", w, h, 25));
    addLandmarks(b, shape);
    return b;
}

// Reads the face index back from the centre pixel of a BGRx output.
int indexOf(GstSample* s)
{
    GstVideoInfo info;
    gst_video_info_from_caps(&info, gst_sample_get_caps(s));
    GstVideoFrame f;
    if (!gst_video_frame_map(&f, &info, gst_sample_get_buffer(s), GST_MAP_READ)) return -1;
    const guint8* p = static_cast<const guint8*>(GST_VIDEO_FRAME_PLANE_DATA(&f, 0)) +
                      (info.height / 2) * GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0) + 4 * (info.width / 2);
    const int idx = p[2] | (p[1] << 8);  // BGRx: R = low byte, G = high byte
    gst_video_frame_unmap(&f);
    return idx;
}

TEST(BgCompose, Pads)
{
    GstElement* e = gst_element_factory_make("bgcompose", nullptr);
    ASSERT_NE(e, nullptr);
    for (const char* name : {"background", "face", "src"}) {
        GstPad* p = gst_element_get_static_pad(e, name);
        EXPECT_NE(p, nullptr) << name;
        if (p) gst_object_unref(p);
    }
    gint feather = 0;
    gboolean warp = FALSE, scale = FALSE, colour = TRUE;
    g_object_get(e, "feather", &feather, "warp-background", &warp, "scale-fit", &scale, "colour-match", &colour,
                 nullptr);
    EXPECT_EQ(feather, 10);
    EXPECT_TRUE(warp);
    EXPECT_TRUE(scale);  // footage at another size than the model's (issue 12)
    EXPECT_FALSE(colour);
    gst_object_unref(e);
}

class BgComposeFormat : public ::testing::TestWithParam<const char*> {};

// Output caps = the background's; a background buffer without landmarks
// comes out bit-identical (odd width: padded rows) and is counted.
TEST_P(BgComposeFormat, CapsAndBitIdenticalPassThrough)
{
    const char* fmt = GetParam();
    const bool i420 = std::string(fmt) == "I420";
    const int w = i420 ? 66 : 65, h = 48;
    const std::string bgCaps = videoCaps(fmt, w, h, 25);
    const std::string faceCaps = videoCaps("RGBA", 40, 30, 25);
    GstCaps* c = gst_caps_from_string(bgCaps.c_str());
    GstVideoInfo info;
    ASSERT_TRUE(gst_video_info_from_caps(&info, c));
    gst_caps_unref(c);
    const int cn = i420 ? 3 : int(GST_VIDEO_INFO_COMP_PSTRIDE(&info, 0));
    std::vector<std::vector<guint8>> sent;
    Maker bgMake = [&](int i) {
        cv::Mat m(h, w, CV_8UC(cn));
        cv::randu(m, 0, 256);
        m.at<uchar>(0, 0) = uchar(i);
        GstBuffer* b = bufferFrom(m, bgCaps);
        GstVideoFrame f;
        gst_video_frame_map(&f, &info, b, GST_MAP_READ);
        sent.push_back(planeBytes(&f));
        gst_video_frame_unmap(&f);
        return b;
    };
    const hf::Landmarks fs = smallShape(40, 30);
    Maker faceMake = [&](int i) { return indexFace(i, 40, 30, fs); };
    Pipeline p(bgCaps, faceCaps);
    int k = 0;
    const int n = p.run(6, 25, bgMake, 6, 25, faceMake, [&](GstSample* s) {
        GstCaps* oc = gst_sample_get_caps(s);
        GstVideoInfo out;
        ASSERT_TRUE(gst_video_info_from_caps(&out, oc));
        EXPECT_STREQ(gst_video_format_to_string(GST_VIDEO_INFO_FORMAT(&out)), fmt);
        EXPECT_EQ(GST_VIDEO_INFO_WIDTH(&out), w);
        EXPECT_EQ(GST_VIDEO_INFO_HEIGHT(&out), h);
        EXPECT_EQ(GST_VIDEO_INFO_FPS_N(&out), 25);
        GstVideoFrame f;
        ASSERT_TRUE(gst_video_frame_map(&f, &out, gst_sample_get_buffer(s), GST_MAP_READ));
        ASSERT_LT(size_t(k), sent.size());
        EXPECT_EQ(planeBytes(&f), sent[size_t(k)]) << "frame " << k << " changed";
        gst_video_frame_unmap(&f);
        EXPECT_EQ(hf_buffer_get_landmarks_meta(gst_sample_get_buffer(s)), nullptr);
        ++k;
    });
    EXPECT_EQ(n, 6);
    EXPECT_EQ(p.passedThrough(), 6u);
}

INSTANTIATE_TEST_SUITE_P(Formats, BgComposeFormat, ::testing::Values("BGR", "RGBA", "BGRx", "xRGB", "I420"));

// Background: grey with landmarks. Face: the same shape, opaque red inside
// a box, transparent elsewhere. Inside the box the output is red, outside it
// equals the background (the identical shapes make the warp the identity).
TEST_P(BgComposeFormat, FaceCompositedWhereExpected)
{
    const char* fmt = GetParam();
    const bool i420 = std::string(fmt) == "I420";
    const int w = 96, h = 80;
    const std::string bgCaps = videoCaps(fmt, w, h, 25);
    GstCaps* c = gst_caps_from_string(bgCaps.c_str());
    GstVideoInfo info;
    ASSERT_TRUE(gst_video_info_from_caps(&info, c));
    gst_caps_unref(c);
    const int cn = i420 ? 3 : int(GST_VIDEO_INFO_COMP_PSTRIDE(&info, 0));
    const hf::Landmarks shape = smallShape(w, h);
    const cv::Rect box(30, 26, 36, 30);
    cv::Mat bgMat(h, w, CV_8UC(cn), cv::Scalar::all(90));
    std::vector<guint8> bgBytes;
    Maker bgMake = [&](int) {
        GstBuffer* b = bufferFrom(bgMat, bgCaps);
        if (bgBytes.empty()) {
            GstVideoFrame f;
            gst_video_frame_map(&f, &info, b, GST_MAP_READ);
            bgBytes = planeBytes(&f);
            gst_video_frame_unmap(&f);
        }
        addLandmarks(b, shape);
        return b;
    };
    Maker faceMake = [&](int) {
        cv::Mat m(h, w, CV_8UC4, cv::Scalar(250, 0, 0, 0));
        m(box).setTo(cv::Scalar(250, 0, 0, 255));
        GstBuffer* b = bufferFrom(m, videoCaps("RGBA", w, h, 25));
        addLandmarks(b, shape);
        return b;
    };
    Pipeline p(bgCaps, videoCaps("RGBA", w, h, 25), "feather=0");
    const int n = p.run(3, 25, bgMake, 3, 25, faceMake, [&](GstSample* s) {
        GstVideoInfo out;
        ASSERT_TRUE(gst_video_info_from_caps(&out, gst_sample_get_caps(s)));
        GstVideoFrame f;
        ASSERT_TRUE(gst_video_frame_map(&f, &out, gst_sample_get_buffer(s), GST_MAP_READ));
        // Back to BGR to read colours whatever the format.
        cv::Mat bgr;
        if (i420) {
            cv::Mat yuv(h * 3 / 2, w, CV_8UC1);
            const std::vector<guint8> bytes = planeBytes(&f);
            memcpy(yuv.data, bytes.data(), bytes.size());
            cv::cvtColor(yuv, bgr, cv::COLOR_YUV2BGR_I420);
        } else {
            const cv::Mat view(h, w, CV_8UC(cn), GST_VIDEO_FRAME_PLANE_DATA(&f, 0), GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0));
            const int r = GST_VIDEO_FORMAT_INFO_POFFSET(out.finfo, 0), g = GST_VIDEO_FORMAT_INFO_POFFSET(out.finfo, 1),
                      b = GST_VIDEO_FORMAT_INFO_POFFSET(out.finfo, 2);
            bgr.create(h, w, CV_8UC3);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    const uchar* px = view.ptr(y) + x * cn;
                    bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(px[b], px[g], px[r]);
                }
        }
        const cv::Vec3b inside = bgr.at<cv::Vec3b>(box.y + box.height / 2, box.x + box.width / 2);
        EXPECT_GT(inside[2], 200) << "no red face inside the box";
        EXPECT_LT(inside[1], 40);
        // Outside the box (2 px away; 4 for I420's chroma) the bytes are the background's.
        const int guard = i420 ? 4 : 2;
        const std::vector<guint8> bytes = planeBytes(&f);
        ASSERT_EQ(bytes.size(), bgBytes.size());
        if (!i420) {
            const cv::Rect keep(box.x - guard, box.y - guard, box.width + 2 * guard, box.height + 2 * guard);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    if (!keep.contains({x, y})) {
                        for (int ch = 0; ch < cn; ++ch)
                            ASSERT_EQ(bytes[size_t((y * w + x) * cn + ch)], bgBytes[size_t((y * w + x) * cn + ch)])
                                << "(" << x << ", " << y << ")";
                    }
        } else {
            for (int y = 0; y < h; ++y)  // luma plane
                for (int x = 0; x < w; ++x)
                    if (x < box.x - guard || x >= box.x + box.width + guard || y < box.y - guard ||
                        y >= box.y + box.height + guard) {
                        ASSERT_EQ(bytes[size_t(y * w + x)], bgBytes[size_t(y * w + x)]) << "(" << x << ", " << y << ")";
                    }
        }
        gst_video_frame_unmap(&f);
        HfLandmarksMeta* m = hf_buffer_get_landmarks_meta(gst_sample_get_buffer(s));
        ASSERT_NE(m, nullptr);
        EXPECT_NEAR(m->points[2 * 30], shape(30, 0), 1e-3);
        EXPECT_NEAR(m->points[2 * 30 + 1], shape(30, 1), 1e-3);
    });
    EXPECT_EQ(n, 3);
    EXPECT_EQ(p.passedThrough(), 0u);
}

// 20 background frames, a 5-frame face: hold keeps the last face on the
// remaining 15 frames, stop ends the output after 5.
TEST(BgCompose, FaceEosHoldAndStop)
{
    const int w = 64, h = 48;
    const hf::Landmarks shape = smallShape(w, h);
    const std::string bgCaps = videoCaps("BGRx", w, h, 25);
    Maker bgMake = [&](int) {
        GstBuffer* b = bufferFrom(cv::Mat(h, w, CV_8UC4, cv::Scalar::all(10)), bgCaps);
        addLandmarks(b, shape);
        return b;
    };
    Maker faceMake = [&](int i) { return indexFace(i + 1, w, h, shape); };
    for (const char* mode : {"hold", "stop"}) {
        Pipeline p(bgCaps, videoCaps("RGBA", w, h, 25), std::string("feather=0 face-eos=") + mode);
        std::vector<int> seen;
        const int n = p.run(20, 25, bgMake, 5, 25, faceMake, [&](GstSample* s) { seen.push_back(indexOf(s)); });
        if (std::string(mode) == "hold") {
            ASSERT_EQ(n, 20);
            for (int k = 0; k < 20; ++k) EXPECT_EQ(seen[size_t(k)], std::min(k, 4) + 1) << "frame " << k;
        } else {
            ASSERT_EQ(n, 5);
            for (int k = 0; k < 5; ++k) EXPECT_EQ(seen[size_t(k)], k + 1);
        }
    }
}

// For each output frame the face frame whose interval holds the frame's
// start time (running time), over 10 minutes: index j with
// pts(j) <= t < pts(j + 1), pts(j) = j·1 s/fps rounded down to ns.
class BgComposeRate : public ::testing::TestWithParam<int> {};

TEST_P(BgComposeRate, FaceFrameChosenByTimestampWithoutDrift)
{
    const int faceFps = GetParam();
    const int w = 64, h = 48, seconds = 600;
    const int nBg = 25 * seconds, nFace = faceFps * seconds;
    const hf::Landmarks shape = smallShape(w, h);
    const std::string bgCaps = videoCaps("BGRx", w, h, 25);
    GstBuffer* bgTemplate = bufferFrom(cv::Mat(h, w, CV_8UC4, cv::Scalar::all(10)), bgCaps);
    addLandmarks(bgTemplate, shape);
    Maker bgMake = [&](int) { return gst_buffer_copy_deep(bgTemplate); };
    Maker faceMake = [&](int i) { return indexFace(i, w, h, shape); };
    Pipeline p(bgCaps, videoCaps("RGBA", w, h, faceFps), "feather=0 warp-background=false");
    int k = 0, mismatches = 0;
    const int n = p.run(nBg, 25, bgMake, nFace, faceFps, faceMake, [&](GstSample* s) {
        const GstClockTime t = gst_util_uint64_scale(GstClockTime(k), GST_SECOND, 25);
        EXPECT_EQ(GST_BUFFER_PTS(gst_sample_get_buffer(s)), t) << "output frame " << k;
        int j = int(gst_util_uint64_scale(t, GstClockTime(faceFps), GST_SECOND));
        while (gst_util_uint64_scale(GstClockTime(j), GST_SECOND, GstClockTime(faceFps)) > t) --j;
        while (gst_util_uint64_scale(GstClockTime(j + 1), GST_SECOND, GstClockTime(faceFps)) <= t) ++j;
        const int got = indexOf(s);
        if (got != (j & 0xffff) && mismatches++ < 5)
            ADD_FAILURE() << "output frame " << k << " (" << t << " ns): face " << got << ", expected " << j;
        ++k;
    });
    gst_buffer_unref(bgTemplate);
    EXPECT_EQ(n, nBg);
    EXPECT_EQ(mismatches, 0);
    EXPECT_EQ(p.passedThrough(), 0u);
}

INSTANTIATE_TEST_SUITE_P(FaceRates, BgComposeRate, ::testing::Values(50, 30));

// ---- I420 plane helpers ----------------------------------------------------

// A w x h I420 buffer whose every byte (padding too) is a known pattern.
struct I420Buffer {
    GstVideoInfo info;
    GstBuffer* buf;
    I420Buffer(int w, int h)
    {
        gst_video_info_set_format(&info, GST_VIDEO_FORMAT_I420, guint(w), guint(h));
        buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&info), nullptr);
        GstMapInfo m;
        gst_buffer_map(buf, &m, GST_MAP_WRITE);
        for (gsize k = 0; k < m.size; ++k) m.data[k] = guint8((k * 37 + 11) % 251);
        gst_buffer_unmap(buf, &m);
    }
    ~I420Buffer() { gst_buffer_unref(buf); }
    std::vector<guint8> bytes() const
    {
        GstMapInfo m;
        gst_buffer_map(buf, &m, GST_MAP_READ);
        std::vector<guint8> v(m.data, m.data + m.size);
        gst_buffer_unmap(buf, &m);
        return v;
    }
};

TEST(I420Frame, ReadsEveryPlaneAtItsStride)
{
    const int w = 18, h = 14;  // Y rows padded to 20 bytes, chroma rows (9 samples) to 12
    cv::Mat bgr(h, w, CV_8UC3);
    cv::randu(bgr, 0, 256);
    GstBuffer* b = bufferFrom(bgr, videoCaps("I420", w, h, 25));
    GstVideoInfo info;
    gst_video_info_set_format(&info, GST_VIDEO_FORMAT_I420, w, h);
    GstVideoFrame f;
    ASSERT_TRUE(gst_video_frame_map(&f, &info, b, GST_MAP_READ));
    ASSERT_GT(GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0), w);
    ASSERT_GT(GST_VIDEO_FRAME_PLANE_STRIDE(&f, 1), w / 2);
    cv::Mat want, yuv, back;
    cv::cvtColor(bgr, want, cv::COLOR_BGR2YUV_I420);
    hf::gst::i420ToMat(&f, yuv);
    EXPECT_EQ(yuv.size(), want.size());
    EXPECT_EQ(cv::norm(yuv, want, cv::NORM_INF), 0.0);
    cv::Mat wantBgr;
    cv::cvtColor(want, wantBgr, cv::COLOR_YUV2BGR_I420);
    hf::gst::i420ToBgr(&f, yuv, back);
    EXPECT_EQ(cv::norm(back, wantBgr, cv::NORM_INF), 0.0);
    gst_video_frame_unmap(&f);
    gst_buffer_unref(b);
    // An odd side has no whole chroma samples in OpenCV's layout; packed formats are not I420.
    I420Buffer odd(15, 15);
    ASSERT_TRUE(gst_video_frame_map(&f, &odd.info, odd.buf, GST_MAP_READ));
    EXPECT_THROW(hf::gst::i420ToMat(&f, yuv), hf::InvalidArgument);
    gst_video_frame_unmap(&f);
    GstBuffer* packed = bufferFrom(bgr, videoCaps("BGR", w, h, 25));
    gst_video_info_set_format(&info, GST_VIDEO_FORMAT_BGR, w, h);
    ASSERT_TRUE(gst_video_frame_map(&f, &info, packed, GST_MAP_READ));
    EXPECT_THROW(hf::gst::i420ToMat(&f, yuv), hf::InvalidArgument);
    gst_video_frame_unmap(&f);
    gst_buffer_unref(packed);
}

TEST(I420Frame, EvenAlignedGrowsToWholeChromaSamplesInsideTheEvenPart)
{
    using hf::gst::evenAligned;
    EXPECT_EQ(evenAligned({3, 5, 4, 4}, {15, 15}), cv::Rect(2, 4, 6, 6));
    EXPECT_EQ(evenAligned({2, 4, 6, 6}, {15, 15}), cv::Rect(2, 4, 6, 6));     // already aligned
    EXPECT_EQ(evenAligned({12, 13, 3, 2}, {15, 15}), cv::Rect(12, 12, 2, 2));  // the odd last row/column left out
    EXPECT_TRUE(evenAligned({14, 0, 1, 5}, {15, 15}).empty());                // only the odd last column
    EXPECT_EQ(evenAligned({-3, -1, 4, 4}, {16, 16}), cv::Rect(0, 0, 2, 4));    // clipped at the frame
    EXPECT_EQ(evenAligned({0, 0, 15, 15}, {15, 15}), cv::Rect(0, 0, 14, 14));
}

// A 15 x 15 I420 frame (Y stride 16, chroma 8 x 8 at stride 8): writing the
// region (2, 4, 6, 6) changes exactly its 36 Y bytes and 9 bytes of each
// chroma plane, to the colour's I420 values; every other byte, padding
// included, is as before.
TEST(I420Frame, WriteBackTouchesOnlyTheRegionOfAnOddFrame)
{
    const int w = 15, h = 15;
    const cv::Rect r(2, 4, 6, 6);
    I420Buffer frame(w, h);
    const std::vector<guint8> before = frame.bytes();
    const cv::Mat bgr(h, w, CV_8UC3, cv::Scalar(40, 160, 220));
    cv::Mat patch;
    cv::cvtColor(bgr(r), patch, cv::COLOR_BGR2YUV_I420);  // uniform: one Y, U and V value
    const guint8 value[3] = {patch.at<guint8>(0, 0), patch.ptr(r.height)[0], patch.ptr(r.height)[(r.width / 2) * (r.height / 2)]};
    GstVideoFrame f;
    ASSERT_TRUE(gst_video_frame_map(&f, &frame.info, frame.buf, GST_MAP_READWRITE));
    cv::Mat scratch;
    hf::gst::writeBgrRegionToI420(bgr, r, scratch, &f);
    EXPECT_THROW(hf::gst::writeBgrRegionToI420(bgr, {3, 4, 6, 6}, scratch, &f), hf::InvalidArgument);    // odd x
    EXPECT_THROW(hf::gst::writeBgrRegionToI420(bgr, {12, 12, 4, 2}, scratch, &f), hf::InvalidArgument);  // past 14
    gst_video_frame_unmap(&f);
    const std::vector<guint8> after = frame.bytes();
    ASSERT_EQ(after.size(), before.size());
    std::vector<guint8> expect = before;
    for (int p = 0; p < 3; ++p) {
        const int s = p ? 2 : 1;  // chroma: half resolution
        const gsize offset = GST_VIDEO_INFO_PLANE_OFFSET(&frame.info, p);
        const int stride = GST_VIDEO_INFO_PLANE_STRIDE(&frame.info, p);
        for (int y = r.y / s; y < (r.y + r.height) / s; ++y)
            for (int x = r.x / s; x < (r.x + r.width) / s; ++x) expect[offset + gsize(y * stride + x)] = value[p];
    }
    int changed = 0;
    for (size_t k = 0; k < after.size(); ++k) changed += after[k] != before[k];
    EXPECT_EQ(after, expect);
    EXPECT_LE(changed, 36 + 2 * 9);
    EXPECT_GT(changed, 36);  // the pattern differs from the colour almost everywhere
}

// region=48-67: only the mouth's hull is pasted; the face covers the whole
// frame, so everything outside the hull shows the footage is the region's
// doing. A bad region fails the start with the library's sentence.
TEST(BgCompose, RegionPastesOnlyItsHull)
{
    const int w = 96, h = 80;
    const hf::Landmarks shape = smallShape(w, h);
    const std::string bgCaps = videoCaps("BGRx", w, h, 25);
    Maker bgMake = [&](int) {
        GstBuffer* b = bufferFrom(cv::Mat(h, w, CV_8UC4, cv::Scalar::all(90)), bgCaps);
        addLandmarks(b, shape);
        return b;
    };
    Maker faceMake = [&](int) { return indexFace(200, w, h, shape); };
    Pipeline p(bgCaps, videoCaps("RGBA", w, h, 25), "feather=0 region=48-67");
    gchar* region = nullptr;
    g_object_get(p.comp, "region", &region, nullptr);
    EXPECT_STREQ(region, "48-67");
    g_free(region);
    const cv::Point mouth(int(std::lround(shape(66, 0))), int(std::lround(shape(66, 1)) - 1));
    const cv::Point eye(int(std::lround(shape(37, 0))), int(std::lround(shape(37, 1))));
    const int n = p.run(2, 25, bgMake, 2, 25, faceMake, [&](GstSample* s) {
        GstVideoInfo info;
        ASSERT_TRUE(gst_video_info_from_caps(&info, gst_sample_get_caps(s)));
        GstVideoFrame f;
        ASSERT_TRUE(gst_video_frame_map(&f, &info, gst_sample_get_buffer(s), GST_MAP_READ));
        const cv::Mat view(h, w, CV_8UC4, GST_VIDEO_FRAME_PLANE_DATA(&f, 0), GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0));
        EXPECT_EQ(view.at<cv::Vec4b>(mouth)[2], 200) << "the face's colour (R = index) inside the mouth";
        EXPECT_EQ(view.at<cv::Vec4b>(eye), cv::Vec4b(90, 90, 90, 90)) << "the footage at the eye";
        gst_video_frame_unmap(&f);
    });
    EXPECT_EQ(n, 2);

    Pipeline bad(bgCaps, videoCaps("RGBA", w, h, 25), "region=40-90");
    EXPECT_EQ(gst_element_set_state(bad.pipe, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
    GstBus* bus = gst_element_get_bus(bad.pipe);
    GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
    ASSERT_NE(m, nullptr);
    GError* e = nullptr;
    gst_message_parse_error(m, &e, nullptr);
    EXPECT_NE(std::string(e->message).find("40-90"), std::string::npos) << e->message;
    g_error_free(e);
    gst_message_unref(m);
    gst_object_unref(bus);
}

}  // namespace
