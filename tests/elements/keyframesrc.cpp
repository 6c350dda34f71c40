// The keyframesrc element under GstHarness: caps fields, buffer count for
// a duration, timestamps exactly i/50 s, values at key times (from the
// model's own s.d. and meanings), output node selection, seeking, EOS, and
// bad files / missing properties as ERROR messages on the bus.
//
// The model is a tiny model-1 model built once per run from a 3-clip
// synthetic corpus with the `hierface` tool (its ground-truth landmarks, no
// dlib).
#include "hierface/gst/params_caps.hpp"
#include "tool_model.hpp"

#include <gst/app/gstappsink.h>
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

namespace {

class GstEnv : public ::testing::Environment {
public:
    void SetUp() override { gst_init(nullptr, nullptr); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new GstEnv);

const hf::test::LoadedToolModel& model()
{
    return hf::test::loadedToolModel("keyframesrc-model");
}

#define REQUIRE_MODEL() HF_REQUIRE_TOOL_MODEL(model())

std::string writeFile(const std::string& name, const std::string& text)
{
    return hf::test::writeScratchFile("keyframesrc", name, text);
}

const std::string kBlink = R"({
  "format": "hierface-keyframes",
  "version": 1,
  "presets": [ { "preset": "blink", "time": 1.0 } ]
})";

struct Harness {
    GstHarness* h;
    explicit Harness(const std::string& launch) : h(gst_harness_new_parse(launch.c_str())) {}
    ~Harness() { gst_harness_teardown(h); }
    // Plays to EOS and returns every buffer (the caller unrefs).
    std::vector<GstBuffer*> run(size_t max = 100000)
    {
        gst_harness_play(h);
        std::vector<GstBuffer*> out;
        GstBuffer* b = nullptr;
        while (out.size() < max && gst_harness_pull_until_eos(h, &b) && b) out.push_back(b);
        return out;
    }
    hf::gst::ParamsFormat format()
    {
        hf::gst::ParamsFormat f;
        GstCaps* caps = gst_pad_get_current_caps(h->sinkpad);
        EXPECT_NE(caps, nullptr);
        if (caps) {
            EXPECT_TRUE(hf::gst::parseParamsCaps(caps, f)) << gst_caps_to_string(caps);
            gst_caps_unref(caps);
        }
        return f;
    }
};

std::vector<float> values(GstBuffer* b)
{
    std::vector<float> v(gst_buffer_get_size(b) / sizeof(float));
    gst_buffer_extract(b, 0, v.data(), v.size() * sizeof(float));
    return v;
}

void unrefAll(std::vector<GstBuffer*>& bufs)
{
    for (GstBuffer* b : bufs) gst_buffer_unref(b);
    bufs.clear();
}

// Runs `launch` in a pipeline to the first ERROR/EOS; returns the error text ("" if none).
std::string pipelineError(const std::string& launch)
{
    GError* err = nullptr;
    GstElement* pipe = gst_parse_launch(launch.c_str(), &err);
    if (!pipe) return std::string("parse: ") + (err ? err->message : "?");
    gst_element_set_state(pipe, GST_STATE_PLAYING);
    GstBus* bus = gst_element_get_bus(pipe);
    GstMessage* m = gst_bus_timed_pop_filtered(bus, 30 * GST_SECOND, GstMessageType(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    std::string text;
    if (m && GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
        GError* e = nullptr;
        gchar* dbg = nullptr;
        gst_message_parse_error(m, &e, &dbg);
        text = e->message;
        g_error_free(e);
        g_free(dbg);
    }
    if (m) gst_message_unref(m);
    gst_object_unref(bus);
    gst_element_set_state(pipe, GST_STATE_NULL);
    gst_object_unref(pipe);
    return text;
}

TEST(KeyframeSrc, CapsDescribeTheAnimatedNodes)
{
    REQUIRE_MODEL();
    Harness t("keyframesrc model=" + model().path + " keyframes=" + writeFile("blink.json", kBlink));
    auto bufs = t.run(1);
    ASSERT_EQ(bufs.size(), 1u);
    const hf::gst::ParamsFormat f = t.format();
    ASSERT_EQ(f.nodes.size(), 2u);
    EXPECT_EQ(f.nodes[0].name, "eye_l");
    EXPECT_EQ(f.nodes[1].name, "eye_r");
    EXPECT_EQ(f.nodes[0].dims, model().target("eye_l").modes);
    EXPECT_EQ(f.nodes[1].dims, model().target("eye_r").modes);
    EXPECT_EQ(f.rateNum, 50);
    EXPECT_EQ(f.rateDen, 1);
    EXPECT_EQ(f.modelId, model().id);
    EXPECT_FALSE(f.modelId.empty());
    EXPECT_EQ(gst_buffer_get_size(bufs[0]), size_t(f.dims()) * sizeof(float));
    unrefAll(bufs);
}

TEST(KeyframeSrc, BufferCountTimestampsAndBlinkValues)
{
    REQUIRE_MODEL();
    Harness t("keyframesrc model=" + model().path + " keyframes=" + writeFile("blink.json", kBlink));
    auto bufs = t.run();
    // Last key 1.40 s + 1 s = 2.4 s → 120 frames.
    ASSERT_EQ(bufs.size(), 120u);
    for (size_t i = 0; i < bufs.size(); ++i) {
        EXPECT_EQ(GST_BUFFER_PTS(bufs[i]), GstClockTime(i * GST_SECOND / 50)) << i;
        EXPECT_EQ(GST_BUFFER_DURATION(bufs[i]), GstClockTime(GST_SECOND / 50)) << i;
        EXPECT_FALSE(GST_BUFFER_FLAG_IS_SET(bufs[i], GST_BUFFER_FLAG_GAP));
    }
    const auto& l = model().target("eye_l");
    const auto& r = model().target("eye_r");
    const auto* ml = l.meaning(hf::model::Feature::EyeOpen);
    const auto* mr = r.meaning(hf::model::Feature::EyeOpen);
    ASSERT_TRUE(ml && mr) << "the built model has no eye-open meanings";
    const auto closed = values(bufs[56]);  // 1.12 s: end of the onset
    ASSERT_EQ(closed.size(), size_t(l.modes + r.modes));
    EXPECT_NEAR(closed[size_t(ml->mode)], -ml->sign * 3.0 * l.standardDeviations[ml->mode], 1e-4);
    EXPECT_NEAR(closed[size_t(l.modes + mr->mode)], -mr->sign * 3.0 * r.standardDeviations[mr->mode], 1e-4);
    EXPECT_NEAR(values(bufs[53])[size_t(ml->mode)], -ml->sign * 1.5 * l.standardDeviations[ml->mode], 1e-4);  // 1.06 s
    for (int k : {0, 49, 50, 70, 119})
        for (float v : values(bufs[size_t(k)])) EXPECT_NEAR(v, 0.0f, 1e-6) << "frame " << k;
    unrefAll(bufs);
}

TEST(KeyframeSrc, DurationAndNodesProperties)
{
    REQUIRE_MODEL();
    const std::string kf = writeFile("blink.json", kBlink);
    Harness t("keyframesrc model=" + model().path + " keyframes=" + kf + " duration=0.5 nodes=mouth,eye_r");
    auto bufs = t.run();
    EXPECT_EQ(bufs.size(), 25u);
    const auto f = t.format();
    ASSERT_EQ(f.nodes.size(), 2u);
    EXPECT_EQ(f.nodes[0].name, "mouth");
    EXPECT_EQ(f.nodes[1].name, "eye_r");
    EXPECT_EQ(f.nodes[0].dims, model().target("mouth").modes);
    unrefAll(bufs);
}

TEST(KeyframeSrc, AutoBlinkIsSeeded)
{
    REQUIRE_MODEL();
    auto run = [](int seed) {
        Harness t("keyframesrc model=" + model().path + " blink=true duration=20 seed=" + std::to_string(seed));
        auto bufs = t.run();
        std::vector<float> all;
        for (GstBuffer* b : bufs) {
            const auto v = values(b);
            all.insert(all.end(), v.begin(), v.end());
        }
        EXPECT_EQ(bufs.size(), 1000u);
        unrefAll(bufs);
        return all;
    };
    const auto a = run(5), b = run(5), c = run(6);
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);
    // Over 20 s at a mean interval of 4 s there are blinks: some frame is non-zero.
    EXPECT_TRUE(std::any_of(a.begin(), a.end(), [](float v) { return v != 0.0f; }));
}

TEST(KeyframeSrc, SeekStartsAtTheRequestedFrame)
{
    REQUIRE_MODEL();
    GstElement* pipe = gst_parse_launch(("keyframesrc model=" + model().path + " keyframes=" +
                                         writeFile("blink.json", kBlink) + " ! appsink name=s sync=false").c_str(),
                                        nullptr);
    ASSERT_NE(pipe, nullptr);
    GstElement* sink = gst_bin_get_by_name(GST_BIN(pipe), "s");
    ASSERT_EQ(gst_element_set_state(pipe, GST_STATE_PAUSED), GST_STATE_CHANGE_ASYNC);
    ASSERT_EQ(gst_element_get_state(pipe, nullptr, nullptr, 30 * GST_SECOND), GST_STATE_CHANGE_SUCCESS);
    gint64 duration = -1;
    EXPECT_TRUE(gst_element_query_duration(pipe, GST_FORMAT_TIME, &duration));
    EXPECT_EQ(duration, gint64(120 * GST_SECOND / 50));
    ASSERT_TRUE(gst_element_seek_simple(pipe, GST_FORMAT_TIME, GstSeekFlags(GST_SEEK_FLAG_FLUSH),
                                        gint64(56 * GST_SECOND / 50)));
    gst_element_set_state(pipe, GST_STATE_PLAYING);
    std::vector<GstClockTime> pts;
    std::vector<float> first;
    while (GstSample* sample = gst_app_sink_pull_sample(GST_APP_SINK(sink))) {
        GstBuffer* b = gst_sample_get_buffer(sample);
        if (pts.empty()) first = values(b);
        pts.push_back(GST_BUFFER_PTS(b));
        gst_sample_unref(sample);
    }
    ASSERT_EQ(pts.size(), 120u - 56u);  // frames 56..119, then EOS
    for (size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(pts[i], GstClockTime((56 + i) * GST_SECOND / 50)) << i;
    const auto& l = model().target("eye_l");
    const auto* ml = l.meaning(hf::model::Feature::EyeOpen);
    ASSERT_NE(ml, nullptr);
    ASSERT_FALSE(first.empty());
    EXPECT_NEAR(first[size_t(ml->mode)], -ml->sign * 3.0 * l.standardDeviations[ml->mode], 1e-4);
    gst_element_set_state(pipe, GST_STATE_NULL);
    gst_object_unref(sink);
    gst_object_unref(pipe);
}

TEST(KeyframeSrc, BadFilesAreErrorsNamingTheLine)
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
    std::string e = pipelineError("keyframesrc model=" + model().path + " keyframes=" + bad + " ! fakesink");
    EXPECT_NE(e.find("bad.json:7: tracks[0].keys[2]"), std::string::npos) << e;
    e = pipelineError("keyframesrc model=" + model().path + " keyframes=" + writeFile("typo.json", R"({
  "format": "hierface-keyframes",
  "version": 1,
  "presets": [ { "preset": "blink", "time": 1,
                 "node": "eye_l" } ]
})") + " ! fakesink");
    EXPECT_NE(e.find("typo.json:5"), std::string::npos) << e;
    EXPECT_NE(e.find("unknown field \"node\""), std::string::npos) << e;
    e = pipelineError("keyframesrc model=" + model().path + " keyframes=/nonexistent/k.json ! fakesink");
    EXPECT_NE(e.find("/nonexistent/k.json"), std::string::npos) << e;
    e = pipelineError("keyframesrc keyframes=" + bad + " ! fakesink");
    EXPECT_NE(e.find("model"), std::string::npos) << e;
    e = pipelineError("keyframesrc model=/nonexistent/m.hface blink=true ! fakesink");
    EXPECT_NE(e.find("/nonexistent/m.hface"), std::string::npos) << e;
    e = pipelineError("keyframesrc model=" + model().path + " keyframes=" + writeFile("blink.json", kBlink) +
                      " nodes=nose ! fakesink");
    EXPECT_NE(e.find("\"nose\""), std::string::npos) << e;
}

}  // namespace
