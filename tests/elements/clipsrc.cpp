// clipsrc and the media reader (hf::gst::VideoReader, readAudio, probeClip):
// frames, samples and timestamp contiguity on GRID and on synthetic clips
// made on the fly, errors for missing and foreign files.
#include "hierface/core/error.hpp"
#include "hierface/gst/concealed_frames.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/gst/media_writer.hpp"
#include "test_support.hpp"

#include <gst/app/gstappsink.h>
#include <gst/app/gstappsrc.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

namespace {

class GstEnv : public ::testing::Environment {
public:
    void SetUp() override { hf::gst::ensureInit(); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new GstEnv);

// Runs a gst-launch line; true at EOS, false on error or after `seconds`.
bool tryRunToEos(const std::string& line, int seconds, std::string& why)
{
    GError* err = nullptr;
    GstElement* p = gst_parse_launch(line.c_str(), &err);
    if (!p) {
        why = std::string(err ? err->message : "parse error") + " in " + line;
        g_clear_error(&err);
        return false;
    }
    bool ok = false;
    if (gst_element_set_state(p, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE) {
        GstBus* bus = gst_element_get_bus(p);
        GstMessage* m = gst_bus_timed_pop_filtered(bus, seconds * GST_SECOND,
            GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
        ok = m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_EOS;
        why = m ? (ok ? "" : "error") : "timeout";
        if (m) gst_message_unref(m);
        gst_object_unref(bus);
    } else {
        why = "could not start";
    }
    gst_element_set_state(p, GST_STATE_NULL);
    gst_object_unref(p);
    return ok;
}

// Runs a gst-launch line to EOS; fails the test on error or after 60 s.
void runToEos(const std::string& line)
{
    std::string why;
    ASSERT_TRUE(tryRunToEos(line, 60, why)) << why << ": " << line;
}

// 2 s MPEG-1 system stream like GRID's (mpeg2enc + mplex): 50 SMPTE-bar
// frames 160×120 at 25 fps, 440 Hz sine at 44.1 kHz in MP2. (avenc_mpeg1video
// rejects every frame rate in gst-libav 1.22, and mpegpsdemux clips the first
// 0.47 s of mpegpsmux output, so neither is used.) Made once per process and
// copied: mplex (a fixture tool, not code under test) occasionally stalls on
// a loaded machine, so a stalled attempt is retried.
std::string syntheticMpeg(const std::string& dir)
{
    static std::string made;
    if (made.empty()) {
        const std::string master = hf::test::scratchDir("clipsrc-fixture") + "/synthetic.mpg";
        const std::string line =
            "videotestsrc num-buffers=50 ! video/x-raw,format=I420,width=160,height=120,framerate=25/1 ! "
            "mpeg2enc ! queue ! mplex name=m ! filesink location=" + master +
            " audiotestsrc num-buffers=20 samplesperbuffer=4410 freq=440 ! audio/x-raw,rate=44100,channels=1 ! "
            "avenc_mp2 ! mpegaudioparse ! queue ! m.";
        std::string why;
        for (int attempt = 0; attempt < 3 && made.empty(); ++attempt)
            if (tryRunToEos(line, 30, why)) made = master;
        if (made.empty()) ADD_FAILURE() << "could not make the fixture clip (" << why << "): " << line;
    }
    const std::string path = dir + "/synthetic.mpg";
    std::filesystem::copy_file(made, path, std::filesystem::copy_options::overwrite_existing);
    return path;
}

std::string syntheticWav(const std::string& dir)
{
    const std::string path = dir + "/tone.wav";
    runToEos("audiotestsrc num-buffers=10 samplesperbuffer=4800 freq=1000 ! audio/x-raw,rate=48000,channels=2 ! "
             "wavenc ! filesink location=" + path);
    return path;
}

std::vector<double> readAllPts(const std::string& path, hf::gst::VideoReader& r)
{
    r.open(path);
    std::vector<double> pts;
    cv::Mat bgr;
    double t;
    while (r.next(bgr, t)) pts.push_back(t);
    return pts;
}

void expectContiguous(const std::vector<double>& pts, double step)
{
    for (size_t i = 1; i < pts.size(); ++i)
        ASSERT_NEAR(pts[i] - pts[i - 1], step, 1e-6) << "at frame " << i;
}

TEST(MediaReader, SyntheticClipFramesAndColours)
{
    const std::string clip = syntheticMpeg(hf::test::scratchDir("clipsrc-synthetic"));
    const hf::gst::ClipInfo info = hf::gst::probeClip(clip);
    EXPECT_TRUE(info.hasVideo);
    EXPECT_TRUE(info.hasAudio);
    EXPECT_EQ(info.width, 160);
    EXPECT_EQ(info.height, 120);
    EXPECT_DOUBLE_EQ(info.fps, 25.0);
    EXPECT_EQ(info.sampleRate, 44100);

    hf::gst::VideoReader r(clip);
    cv::Mat bgr;
    double t0;
    ASSERT_TRUE(r.next(bgr, t0));
    ASSERT_EQ(bgr.type(), CV_8UC3);
    ASSERT_EQ(bgr.size(), cv::Size(160, 120));
    // SMPTE bars: the second bar is yellow (R, G high, B low), the last
    // top bar blue; catches RGB/BGR swaps and stride errors.
    const cv::Vec3b yellow = bgr.at<cv::Vec3b>(20, 160 * 3 / 14);
    EXPECT_LT(yellow[0], 70);
    EXPECT_GT(yellow[1], 150);
    EXPECT_GT(yellow[2], 150);
    const cv::Vec3b blue = bgr.at<cv::Vec3b>(20, 160 * 13 / 14);
    EXPECT_GT(blue[0], 150);
    EXPECT_LT(blue[1], 70);
    std::vector<double> pts{t0};
    double t;
    while (r.next(bgr, t)) pts.push_back(t);
    EXPECT_EQ(pts.size(), 50u);
    expectContiguous(pts, 0.04);
    EXPECT_TRUE(r.warnings().empty()) << r.warnings().front();
    EXPECT_EQ(r.corruptedFrames(), 0);  // real pictures from the first frame on
}

// The concealment-grey measure on hand-made frames: exact neutral grey
// counts, a grey one step off in chroma (or outside 126..130 in luma) does
// not; RGB formats need R = G = B.
TEST(ConcealedFrames, ExactNeutralGreyOnly)
{
    const auto fraction = [](GstVideoFormat format, const std::function<void(GstVideoFrame&)>& fill) {
        GstVideoInfo vi;
        gst_video_info_set_format(&vi, format, 64, 48);
        GstBuffer* buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&vi), nullptr);
        GstVideoFrame f;
        EXPECT_TRUE(gst_video_frame_map(&f, &vi, buf, GST_MAP_READWRITE));
        fill(f);
        const double v = hf::gst::concealedFraction(&f);
        gst_video_frame_unmap(&f);
        gst_buffer_unref(buf);
        return v;
    };
    const auto planes = [](int y, int u, int v) {
        return [=](GstVideoFrame& f) {
            const int value[3] = {y, u, v};
            for (int c = 0; c < 3; ++c)
                for (int r = 0; r < GST_VIDEO_FRAME_COMP_HEIGHT(&f, c); ++r)
                    memset(static_cast<guint8*>(GST_VIDEO_FRAME_COMP_DATA(&f, c)) + r * GST_VIDEO_FRAME_COMP_STRIDE(&f, c),
                           value[c], size_t(GST_VIDEO_FRAME_COMP_WIDTH(&f, c)));
        };
    };
    EXPECT_DOUBLE_EQ(fraction(GST_VIDEO_FORMAT_I420, planes(128, 128, 128)), 1.0);
    EXPECT_DOUBLE_EQ(fraction(GST_VIDEO_FORMAT_I420, planes(126, 128, 128)), 1.0);
    EXPECT_DOUBLE_EQ(fraction(GST_VIDEO_FORMAT_I420, planes(128, 129, 128)), 0.0);
    EXPECT_DOUBLE_EQ(fraction(GST_VIDEO_FORMAT_I420, planes(131, 128, 128)), 0.0);
    EXPECT_DOUBLE_EQ(fraction(GST_VIDEO_FORMAT_Y444, planes(128, 128, 128)), 1.0);
    // A quarter of the picture grey, the rest coloured.
    EXPECT_NEAR(fraction(GST_VIDEO_FORMAT_I420, [&](GstVideoFrame& f) {
                    planes(128, 160, 100)(f);
                    for (int r = 0; r < GST_VIDEO_FRAME_COMP_HEIGHT(&f, 1) / 2; ++r)
                        for (int c = 1; c < 3; ++c)
                            memset(static_cast<guint8*>(GST_VIDEO_FRAME_COMP_DATA(&f, c)) + r * GST_VIDEO_FRAME_COMP_STRIDE(&f, c),
                                   128, size_t(GST_VIDEO_FRAME_COMP_WIDTH(&f, c) / 2));
                }),
                0.25, 1e-9);
    const auto rgb = [](int r, int g, int b) {
        return [=](GstVideoFrame& f) {
            for (int y = 0; y < GST_VIDEO_FRAME_HEIGHT(&f); ++y)
                for (int x = 0; x < GST_VIDEO_FRAME_WIDTH(&f); ++x) {
                    guint8* p = static_cast<guint8*>(GST_VIDEO_FRAME_PLANE_DATA(&f, 0)) +
                                y * GST_VIDEO_FRAME_PLANE_STRIDE(&f, 0) + 4 * x;
                    p[GST_VIDEO_FRAME_COMP_OFFSET(&f, 0)] = guint8(r);
                    p[GST_VIDEO_FRAME_COMP_OFFSET(&f, 1)] = guint8(g);
                    p[GST_VIDEO_FRAME_COMP_OFFSET(&f, 2)] = guint8(b);
                }
        };
    };
    EXPECT_DOUBLE_EQ(fraction(GST_VIDEO_FORMAT_BGRx, rgb(128, 128, 128)), 1.0);
    EXPECT_DOUBLE_EQ(fraction(GST_VIDEO_FORMAT_BGRx, rgb(128, 128, 127)), 0.0);
}

TEST(MediaReader, SyntheticClipAudio)
{
    const std::string clip = syntheticMpeg(hf::test::scratchDir("clipsrc-synthetic-audio"));
    const std::vector<float> a = hf::gst::readAudio(clip, 16000);
    // 2 s of audio, rounded up to whole MP2 frames of 1152 samples at 44.1 kHz.
    const double expected = std::ceil(88200.0 / 1152.0) * 1152.0 * 16000.0 / 44100.0;
    EXPECT_NEAR(double(a.size()), expected, 24.0);
    // The 440 Hz tone survives: count rising zero crossings over 1 s.
    long crossings = 0;
    for (size_t i = 8001; i < 24000; ++i) crossings += a[i - 1] < 0.0f && a[i] >= 0.0f;
    EXPECT_NEAR(double(crossings), 440.0, 5.0);
}

TEST(MediaReader, AudioOnlyFile)
{
    const std::string wav = syntheticWav(hf::test::scratchDir("clipsrc-wav"));
    const hf::gst::ClipInfo info = hf::gst::probeClip(wav);
    EXPECT_FALSE(info.hasVideo);
    EXPECT_TRUE(info.hasAudio);
    EXPECT_EQ(info.sampleRate, 48000);
    EXPECT_EQ(info.channels, 2);
    EXPECT_NEAR(info.duration, 1.0, 1e-3);
    EXPECT_NEAR(double(hf::gst::readAudio(wav, 16000).size()), 16000.0, 24.0);
    hf::gst::VideoReader r;
    try {
        r.open(wav);
        FAIL() << "a WAV file has no video";
    } catch (const hf::FormatError& e) {
        EXPECT_NE(std::string(e.what()).find(wav), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("no video"), std::string::npos) << e.what();
    }
}

TEST(MediaReader, ErrorsNameTheFile)
{
    const std::string dir = hf::test::scratchDir("clipsrc-errors");
    const std::string missing = dir + "/missing.mpg";
    EXPECT_THROW(hf::gst::readAudio(missing), hf::IoError);
    try {
        hf::gst::VideoReader r(missing);
        FAIL();
    } catch (const hf::IoError& e) {
        EXPECT_NE(std::string(e.what()).find(missing), std::string::npos);
    }
    const std::string text = dir + "/notes.mpg";
    std::ofstream(text) << "these are not the frames you are looking for\n";
    try {
        hf::gst::probeClip(text);
        FAIL();
    } catch (const hf::FormatError& e) {
        EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("cannot be decoded"), std::string::npos) << e.what();
    }
}

// A clip cut after 200 bytes holds no complete frame: a FormatError from the
// demuxer's error, not from the 60 s stall timeout. KNOWN ISSUE: under load
// decodebin sometimes drops mpegpsdemux's "No valid streams detected"
// error, and this fails after 60 s with "timed out while opening".
TEST(MediaReader, TinyCutFileFailsFast)
{
    const std::string dir = hf::test::scratchDir("clipsrc-tiny");
    const std::string clip = syntheticMpeg(dir);
    const std::string cut = dir + "/cut.mpg";
    std::filesystem::copy_file(clip, cut);
    std::filesystem::resize_file(cut, 200);
    try {
        hf::gst::VideoReader r(cut);
        FAIL() << "no frame in " << cut;
    } catch (const hf::FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("cannot be decoded"), std::string::npos) << e.what();
    }
}

TEST(MediaReader, TruncatedClipReadsItsFirstHalf)
{
    const std::string dir = hf::test::scratchDir("clipsrc-truncated");
    const std::string clip = syntheticMpeg(dir);
    const std::string cut = dir + "/half.mpg";
    std::filesystem::copy_file(clip, cut);
    std::filesystem::resize_file(cut, std::filesystem::file_size(clip) / 2);
    hf::gst::VideoReader r;
    const std::vector<double> pts = readAllPts(cut, r);
    EXPECT_GT(pts.size(), 10u);
    EXPECT_LT(pts.size(), 45u);
    expectContiguous(pts, 0.04);
}

TEST(ClipSrc, MissingFilePostsResourceError)
{
    const std::string missing = hf::test::scratchDir("clipsrc-missing") + "/nothing.mpg";
    GstElement* p = gst_parse_launch(("clipsrc location=" + missing + " ! fakesink").c_str(), nullptr);
    ASSERT_NE(p, nullptr);
    gst_element_set_state(p, GST_STATE_PAUSED);
    GstBus* bus = gst_element_get_bus(p);
    GstMessage* m = gst_bus_timed_pop_filtered(bus, 10 * GST_SECOND, GST_MESSAGE_ERROR);
    ASSERT_NE(m, nullptr);
    GError* err = nullptr;
    gchar* dbg = nullptr;
    gst_message_parse_error(m, &err, &dbg);
    EXPECT_TRUE(g_error_matches(err, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_NOT_FOUND)) << err->message;
    EXPECT_NE(std::string(err->message).find(missing), std::string::npos) << err->message;
    g_error_free(err);
    g_free(dbg);
    gst_message_unref(m);
    gst_object_unref(bus);
    gst_element_set_state(p, GST_STATE_NULL);
    gst_object_unref(p);
}

// Raw video in Matroska whose timestamps jump by 0.4 s after frame 9.
std::string clipWithJump(const std::string& dir)
{
    const std::string path = dir + "/jump.mkv";
    GstElement* p = gst_parse_launch(("appsrc name=in format=time caps=video/x-raw,format=I420,width=16,height=16,"
                                      "framerate=25/1 ! matroskamux ! filesink location=" + path).c_str(), nullptr);
    GstElement* in = gst_bin_get_by_name(GST_BIN(p), "in");
    gst_element_set_state(p, GST_STATE_PLAYING);
    for (int i = 0; i < 20; ++i) {
        GstBuffer* b = gst_buffer_new_allocate(nullptr, 16 * 16 * 3 / 2, nullptr);
        gst_buffer_memset(b, 0, guint8(i * 10), 16 * 16 * 3 / 2);
        GST_BUFFER_PTS(b) = GstClockTime(i) * 40 * GST_MSECOND + (i >= 10 ? 400 * GST_MSECOND : 0);
        GST_BUFFER_DURATION(b) = 40 * GST_MSECOND;
        gst_app_src_push_buffer(GST_APP_SRC(in), b);
    }
    gst_app_src_end_of_stream(GST_APP_SRC(in));
    GstBus* bus = gst_element_get_bus(p);
    gst_message_unref(gst_bus_timed_pop_filtered(bus, 30 * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR)));
    gst_object_unref(bus);
    gst_element_set_state(p, GST_STATE_NULL);
    gst_object_unref(in);
    gst_object_unref(p);
    return path;
}

TEST(ClipSrc, TimestampJumpIsReported)
{
    const std::string clip = clipWithJump(hf::test::scratchDir("clipsrc-jump"));
    hf::gst::VideoReader r;
    const std::vector<double> pts = readAllPts(clip, r);
    ASSERT_EQ(pts.size(), 20u);
    EXPECT_NEAR(pts[10] - pts[9], 0.44, 1e-6);
    const auto w = r.warnings();
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("jump"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("jump.mkv"), std::string::npos) << w[0];
}

// The MPEG-PS files hf::gst::MediaWriter makes (the synthetic corpus) come
// out of mpegpsdemux with a segment time a few µs below zero; clipsrc's first
// frame must still have stream time 0, or landmarktrack finds no landmark
// file frame for it.
TEST(ClipSrc, FirstFrameOfOurMpegPsHasStreamTimeZero)
{
    const std::string clip = hf::test::scratchDir("clipsrc-stream-time") + "/writer.mpg";
    {
        hf::gst::MediaWriterOptions o;
        o.width = 160;
        o.height = 120;
        hf::gst::MediaWriter w(clip, o);
        const cv::Mat frame(120, 160, CV_8UC3, cv::Scalar(40, 90, 160));
        const std::vector<float> silence(2 * 1764, 0.0f);
        for (int k = 0; k < 10; ++k) {
            w.writeVideo(frame);
            w.writeAudio(silence.data(), 1764);
        }
        w.finish();
    }
    GstElement* pipe = gst_parse_launch(("clipsrc location=" + clip + " name=c c.video ! appsink name=out sync=false").c_str(),
                                        nullptr);
    ASSERT_NE(pipe, nullptr);
    GstElement* sink = gst_bin_get_by_name(GST_BIN(pipe), "out");
    gst_element_set_state(pipe, GST_STATE_PLAYING);
    GstSample* first = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 30 * GST_SECOND);
    ASSERT_NE(first, nullptr);
    const GstSegment* seg = gst_sample_get_segment(first);
    const GstClockTime st = gst_segment_to_stream_time(seg, GST_FORMAT_TIME, GST_BUFFER_PTS(gst_sample_get_buffer(first)));
    EXPECT_LT(st, 1 * GST_MSECOND) << "segment time " << seg->time << ", start " << seg->start;
    gst_sample_unref(first);
    gst_element_set_state(pipe, GST_STATE_NULL);
    gst_object_unref(sink);
    gst_object_unref(pipe);
}

std::string gridClip()
{
    const std::string preferred = hf::test::gridDir() + "/video/bbaf2n.mpg";
    if (std::filesystem::exists(preferred)) return preferred;
    std::vector<std::string> all;
    for (const auto& e : std::filesystem::directory_iterator(hf::test::gridDir() + "/video"))
        if (e.path().extension() == ".mpg") all.push_back(e.path().string());
    std::sort(all.begin(), all.end());
    return all.empty() ? std::string() : all.front();
}

TEST(Grid, SeventyFiveContiguousFrames)
{
    HF_REQUIRE_GRID();
    const std::string clip = gridClip();
    hf::gst::VideoReader r;
    const std::vector<double> pts = readAllPts(clip, r);
    EXPECT_EQ(r.width(), 360);
    EXPECT_EQ(r.height(), 288);
    EXPECT_DOUBLE_EQ(r.fps(), 25.0);
    ASSERT_EQ(pts.size(), 75u);
    EXPECT_NEAR(pts.front(), 0.0, 1e-9);
    EXPECT_NEAR(pts.back(), 2.96, 1e-6);
    expectContiguous(pts, 0.04);
    EXPECT_TRUE(r.warnings().empty());
}

TEST(Grid, DamagedClipStillGivesIncreasingTimes)
{
    HF_REQUIRE_GRID();
    // bbizzn's decoder output repeats a PTS (frames 1 and 2 are both 0.08 s),
    // which muxers refuse: the reader re-times the repeat and says so.
    const std::string clip = hf::test::gridDir() + "/video/bbizzn.mpg";
    HF_REQUIRE_FILE(clip);
    hf::gst::VideoReader r;
    const std::vector<double> pts = readAllPts(clip, r);
    ASSERT_EQ(pts.size(), 75u);
    for (size_t i = 1; i < pts.size(); ++i) EXPECT_GT(pts[i], pts[i - 1] + 0.02) << "frame " << i;
    bool retimed = false;
    for (const auto& w : r.warnings()) retimed |= w.find("re-timed") != std::string::npos;
    EXPECT_TRUE(retimed);
}

// bbizzn starts mid-GOP: its first 12 frames are concealment grey plus
// residuals. The reader marks exactly those, says how many, and the next
// frames (the same speaker's face) are not marked.
TEST(Grid, UndecodableLeadingFramesAreMarked)
{
    HF_REQUIRE_GRID();
    const std::string clip = hf::test::gridDir() + "/video/bbizzn.mpg";
    HF_REQUIRE_FILE(clip);
    hf::gst::VideoReader r(clip);
    cv::Mat bgr;
    double t;
    std::vector<bool> marked;
    while (r.next(bgr, t)) marked.push_back(r.lastFrameCorrupted());
    ASSERT_EQ(marked.size(), 75u);
    for (size_t i = 0; i < marked.size(); ++i) EXPECT_EQ(marked[i], i < 12) << "frame " << i;
    EXPECT_EQ(r.corruptedFrames(), 12);
    bool counted = false;
    for (const auto& w : r.warnings()) counted |= w.find("first 12 video frames") != std::string::npos;
    EXPECT_TRUE(counted);
    EXPECT_EQ(hf::gst::leadingCorruptedFrames(clip), 12);
    EXPECT_EQ(hf::gst::leadingCorruptedFrames(gridClip()), 0);
}

TEST(Grid, AudioIsComplete)
{
    HF_REQUIRE_GRID();
    const std::string clip = gridClip();
    std::vector<std::string> warnings;
    const size_t n44 = hf::gst::readAudio(clip, 44100, &warnings).size();
    const size_t n16 = hf::gst::readAudio(clip, 16000, &warnings).size();
    EXPECT_TRUE(warnings.empty());
    // bbaf2n holds 114 MP2 frames (counted in the file): 131328 samples.
    if (clip.find("bbaf2n") != std::string::npos) {
        EXPECT_EQ(n44, 131328u);
    }
    // Every decoded sample survives resampling, to within the resampler's
    // latency (≈24 output samples at quality 4, 44.1 → 16 kHz).
    EXPECT_NEAR(double(n16), double(n44) * 16000.0 / 44100.0, 24.0);
    EXPECT_NEAR(double(n16), 48000.0, 480.0);  // a 3 s GRID clip
    std::printf("[ GRID     ] %s: %zu samples at 44.1 kHz, %zu at 16 kHz\n", clip.c_str(), n44, n16);
}

// Documents why clipsrc exists: plain decodebin follows the SCR of GRID
// clips and its video PTS jump mid-clip.
TEST(Grid, PlainDecodebinJumps)
{
    HF_REQUIRE_GRID();
    const std::string clip = gridClip();
    GstElement* p = gst_parse_launch(("filesrc location=" + clip + " ! decodebin name=d d. ! video/x-raw ! "
                                      "appsink name=v sync=false d. ! fakesink sync=false").c_str(), nullptr);
    ASSERT_NE(p, nullptr);
    GstElement* sink = gst_bin_get_by_name(GST_BIN(p), "v");
    gst_element_set_state(p, GST_STATE_PLAYING);
    std::vector<GstClockTime> pts;
    while (GstSample* s = gst_app_sink_try_pull_sample(GST_APP_SINK(sink), 10 * GST_SECOND)) {
        pts.push_back(GST_BUFFER_PTS(gst_sample_get_buffer(s)));
        gst_sample_unref(s);
    }
    gst_element_set_state(p, GST_STATE_NULL);
    gst_object_unref(sink);
    gst_object_unref(p);
    int jumps = 0;
    for (size_t i = 1; i < pts.size(); ++i) jumps += pts[i] - pts[i - 1] > 60 * GST_MSECOND;
    EXPECT_EQ(pts.size(), 75u);
    EXPECT_GE(jumps, 1) << "plain decodebin no longer jumps on " << clip << " (GStreamer fixed?)";
    std::printf("[ GRID     ] plain decodebin: %d jump(s), last PTS %.3f s\n", jumps,
        pts.empty() ? 0.0 : double(pts.back()) / GST_SECOND);
}

}  // namespace
