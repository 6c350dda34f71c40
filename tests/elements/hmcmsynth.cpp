// The hmcmsynth element under GstHarness: its caps in and out, refused
// features (dims, CMN, model id) and models (no /synth, missing file), one
// output frame per input frame with the input's PTS, bit-equality with
// hf::speech2face::Synthesiser on the same features (MFCC and speech-PCA
// input, HMCM and SAM), segmentation of a long input while it streams,
// GAP frames, flushing and new segments, the latency answer (also while
// another thread changes the state), the sink caps query; the model cache
// shared with hierrecon and keyframesrc (ModelElement).
//
// The model: a model-2 model (face + mouth) of a 3-clip synthetic speaker
// built with `hierface build`, then `hierface synth` with small settings.
#include "hierface/audio/speech_pca.hpp"
#include "hierface/gst/features_caps.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/gst/params_caps.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/speech2face/fixed_lag_decoder.hpp"
#include "hierface/speech2face/synthesiser.hpp"
#include "test_support.hpp"

#include <gst/audio/audio.h>
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

namespace {

namespace s2f = hf::speech2face;

class GstEnv : public ::testing::Environment {
public:
    void SetUp() override { gst_init(nullptr, nullptr); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new GstEnv);

struct Model {
    std::string path, noSpeech, noSynth, error, id;
    std::unique_ptr<hf::audio::SpeechModel> speech;
    std::unique_ptr<s2f::SynthModel> synth;
    Eigen::MatrixXf features;  // of the corpus' first clip: MFCC after the model's CMN
};

const Model& model()
{
    static const Model m = [] {
        Model r;
        const hf::test::ToolModel built = hf::test::buildToolModel("hmcmsynth-model", "model2");
        r.error = built.error;
        if (!r.error.empty()) return r;
        r.noSpeech = built.dir + "/no-speech.hface";
        r.noSynth = built.dir + "/no-synth.hface";
        std::filesystem::copy_file(built.path, r.noSpeech, std::filesystem::copy_options::overwrite_existing);
        std::filesystem::copy_file(built.path, r.noSynth, std::filesystem::copy_options::overwrite_existing);
        hf::test::ToolResult t = hf::test::runTool("speech " + built.dir + "/corpus -o " + r.noSynth, built.dir);
        if (t.status != 0) {
            r.error = "hierface speech failed: " + t.err;
            return r;
        }
        t = hf::test::runTool(
            "synth " + built.path + " " + built.dir + "/corpus --states 8 --clusters 8 --restarts 1 --iterations 5",
            built.dir);
        if (t.status != 0) {
            r.error = "hierface synth failed: " + t.err;
            return r;
        }
        r.path = built.path;
        const hf::io::ModelReader reader(r.path);
        r.id = reader.modelId();
        r.speech = std::make_unique<hf::audio::SpeechModel>(hf::audio::SpeechModel::load(reader));
        r.synth = std::make_unique<s2f::SynthModel>(s2f::SynthModel::load(reader, *r.speech));
        std::string clip;
        for (const auto& e : std::filesystem::directory_iterator(built.dir + "/corpus/video"))
            if (clip.empty() || e.path().string() < clip) clip = e.path().string();
        r.features = r.speech->features(hf::gst::readAudio(clip, r.speech->mfccOptions().sampleRate));
        return r;
    }();
    return m;
}

#define REQUIRE_MODEL() ASSERT_TRUE(model().error.empty()) << model().error

hf::gst::FeaturesFormat mfccFormat()
{
    hf::gst::FeaturesFormat f;
    f.kind = hf::gst::FeatureKind::Mfcc;
    f.dims = model().speech->featureDims();
    f.cmn = hf::audio::cmnModeName(model().speech->cmnMode());
    f.cvn = hf::audio::cvnModeName(model().speech->cvnMode());
    return f;
}

hf::gst::FeaturesFormat pcaFormat()
{
    hf::gst::FeaturesFormat f;
    f.kind = hf::gst::FeatureKind::SpeechPca;
    f.dims = model().speech->modes();
    f.cmn = hf::audio::cmnModeName(model().speech->cmnMode());
    f.modelId = model().id;
    return f;
}

GstClockTime frameTime(Eigen::Index k) { return GstClockTime(k) * (GST_SECOND / 50); }

struct Synth {
    GstHarness* h;
    GstBus* bus;
    bool playing = false;
    // The harness starts playing (gst_harness_play aborts when the model fails: see ModelErrors).
    // `live`: the harness answers LATENCY live (GstHarness's default; off
    // here, so that the input is a file's unless a test says otherwise).
    explicit Synth(const std::string& props, bool live = false)
        : h(gst_harness_new_parse(("hmcmsynth model=" + model().path + " " + props).c_str())), bus(gst_bus_new())
    {
        gst_harness_set_live(h, live);
        gst_element_set_bus(h->element, bus);
        playing = gst_element_set_state(h->element, GST_STATE_PLAYING) != GST_STATE_CHANGE_FAILURE;
    }
    ~Synth()
    {
        gst_bus_set_flushing(bus, TRUE);  // queued messages hold the element
        gst_harness_teardown(h);
        gst_object_unref(bus);
    }
    // Sends stream-start, caps and a segment; false when the caps were refused.
    bool start(const hf::gst::FeaturesFormat& f)
    {
        GstCaps* caps = hf::gst::makeFeaturesCaps(f);
        gst_harness_set_src_caps(h, gst_caps_ref(caps));
        GstElement* e = gst_harness_find_element(h, "hmcmsynth");
        GstPad* sink = gst_element_get_static_pad(e, "sink");
        GstCaps* now = gst_pad_get_current_caps(sink);
        gst_object_unref(sink);
        gst_object_unref(e);
        const bool ok = now && gst_caps_is_equal(now, caps);
        if (now) gst_caps_unref(now);
        gst_caps_unref(caps);
        return ok;
    }
    GstFlowReturn push(GstClockTime pts, const float* v, int dims, bool gap = false)
    {
        GstBuffer* b = gst_buffer_new_allocate(nullptr, size_t(dims) * sizeof(float), nullptr);
        if (gap)
            gst_buffer_memset(b, 0, 0, size_t(dims) * sizeof(float));
        else
            gst_buffer_fill(b, 0, v, size_t(dims) * sizeof(float));
        GST_BUFFER_PTS(b) = pts;
        GST_BUFFER_DURATION(b) = GST_SECOND / 50;
        if (gap) GST_BUFFER_FLAG_SET(b, GST_BUFFER_FLAG_GAP);
        return gst_harness_push(h, b);
    }
    // Every row of `x` (row k at PTS k·20 ms, `from` frames later).
    void pushRows(const Eigen::MatrixXf& x, Eigen::Index from = 0)
    {
        const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = x;
        for (Eigen::Index k = 0; k < x.rows(); ++k)
            ASSERT_EQ(push(frameTime(from + k), rows.row(k).data(), int(x.cols())), GST_FLOW_OK) << "frame " << k;
    }
    void eos() { gst_harness_push_event(h, gst_event_new_eos()); }
    std::vector<GstBuffer*> pullAll()
    {
        std::vector<GstBuffer*> out;
        while (GstBuffer* b = gst_harness_try_pull(h)) out.push_back(b);
        return out;
    }
    std::string error()
    {
        GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
        if (!m) return "";
        GError* e = nullptr;
        gchar* dbg = nullptr;
        gst_message_parse_error(m, &e, &dbg);
        std::string text = e->message;
        g_error_free(e);
        g_free(dbg);
        gst_message_unref(m);
        return text;
    }
    guint64 counter(const char* name)
    {
        GstElement* e = gst_harness_find_element(h, "hmcmsynth");
        guint64 v = 0;
        g_object_get(e, name, &v, nullptr);
        gst_object_unref(e);
        return v;
    }
};

// The LATENCY answer of the harness's last element `name` (its src pad:
// the bin's ghost pad folds non-live answers to 0); returns the live flag.
bool latencyOf(GstHarness* h, GstClockTime* min, GstClockTime* max, const char* name = "hmcmsynth")
{
    GstElement* e = gst_harness_find_element(h, name);
    GstPad* src = gst_element_get_static_pad(e, "src");
    GstQuery* q = gst_query_new_latency();
    gboolean live = FALSE;
    EXPECT_TRUE(gst_pad_query(src, q));
    gst_query_parse_latency(q, &live, min, max);
    gst_query_unref(q);
    gst_object_unref(src);
    gst_object_unref(e);
    return live;
}

// Output buffers as rows (float), checking one frame per buffer.
Eigen::MatrixXf rowsOf(const std::vector<GstBuffer*>& bufs, int dims)
{
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> out(Eigen::Index(bufs.size()), dims);
    for (size_t i = 0; i < bufs.size(); ++i) {
        EXPECT_EQ(gst_buffer_get_size(bufs[i]), size_t(dims) * sizeof(float));
        gst_buffer_extract(bufs[i], 0, out.row(Eigen::Index(i)).data(), size_t(dims) * sizeof(float));
    }
    return out;
}

void unrefAll(std::vector<GstBuffer*>& bufs)
{
    for (GstBuffer* b : bufs) gst_buffer_unref(b);
    bufs.clear();
}

// What the library gives for the same features, as the element's floats.
Eigen::MatrixXf expected(const s2f::SynthesisOptions& o, const Eigen::MatrixXf& features, int maxSegment)
{
    s2f::Synthesiser syn(*model().synth, *model().speech, o);
    syn.maxSegmentFrames = maxSegment;
    return syn.fromFeatures(features).cast<float>();
}

}  // namespace

// ---- caps ----------------------------------------------------------------

TEST(HmcmSynth, OutputCapsAreTheModelsSpeechDrivenNodesAt50Hz)
{
    REQUIRE_MODEL();
    Synth t("");
    ASSERT_TRUE(t.playing);
    ASSERT_TRUE(t.start(mfccFormat()));
    GstCaps* caps = gst_pad_get_current_caps(t.h->sinkpad);
    ASSERT_NE(caps, nullptr);
    hf::gst::ParamsFormat f;
    ASSERT_TRUE(hf::gst::parseParamsCaps(caps, f));
    gst_caps_unref(caps);
    ASSERT_EQ(f.nodes.size(), model().synth->nodes.size());
    for (size_t i = 0; i < f.nodes.size(); ++i) {
        EXPECT_EQ(f.nodes[i].name, model().synth->nodes[i]);
        EXPECT_EQ(f.nodes[i].dims, model().synth->nodeDims[i]);
    }
    EXPECT_EQ(f.nodes.front().name, "mouth");
    EXPECT_EQ(f.dims(), model().synth->outputDims());
    EXPECT_EQ(f.rateNum, 50);
    EXPECT_EQ(f.rateDen, 1);
    EXPECT_EQ(f.modelId, model().id);
    // Offline: the latency is the longest hold, with no upper bound.
    GstClockTime min = 0, max = 0;
    EXPECT_FALSE(latencyOf(t.h, &min, &max));
    EXPECT_GE(min, GstClockTime(s2f::Synthesiser::kDefaultMaxSegmentFrames) * GST_SECOND / 50);
    EXPECT_FALSE(GST_CLOCK_TIME_IS_VALID(max));
}

TEST(HmcmSynth, RefusesFeaturesThatDoNotSuitTheModelNamingBothValues)
{
    REQUIRE_MODEL();
    struct Case {
        hf::gst::FeaturesFormat f;
        std::vector<std::string> named;
    };
    auto dims = mfccFormat();
    dims.dims += 1;
    auto cmn = mfccFormat();
    cmn.cmn = cmn.cmn == "none" ? "running" : "none";
    auto cvn = mfccFormat();
    cvn.cvn = cvn.cvn == "none" ? "utterance" : "none";
    auto id = pcaFormat();
    id.modelId = "someone-else";
    auto modes = pcaFormat();
    modes.dims += 2;
    const std::string d = std::to_string(model().speech->featureDims()), k = std::to_string(model().speech->modes());
    for (const Case& c : {Case{dims, {std::to_string(dims.dims), d}}, Case{cmn, {"cmn=" + cmn.cmn, "cmn=" + mfccFormat().cmn}},
                          Case{cvn, {"cvn=" + cvn.cvn, "cvn=" + mfccFormat().cvn}},
                          Case{id, {"someone-else", model().id}}, Case{modes, {std::to_string(modes.dims), k}}}) {
        Synth t("");
        ASSERT_TRUE(t.playing);
        EXPECT_FALSE(t.start(c.f));
        const std::vector<float> v(size_t(c.f.dims), 0.0f);
        EXPECT_EQ(t.push(0, v.data(), c.f.dims), GST_FLOW_NOT_NEGOTIATED);
        const std::string e = t.error();
        for (const auto& n : c.named) EXPECT_NE(e.find(n), std::string::npos) << "'" << n << "' not in: " << e;
    }
}

TEST(HmcmSynth, AModelWithoutSynthOrSpeechOrAMissingFileIsAResourceError)
{
    REQUIRE_MODEL();
    const std::map<std::string, std::string> named = {
        {model().noSynth, "/synth"}, {model().noSpeech, "/speech"}, {"/nonexistent/m.hface", "nonexistent"}};
    for (const auto& [path, word] : named) {
        GstElement* e = gst_element_factory_make("hmcmsynth", nullptr);
        ASSERT_NE(e, nullptr);
        g_object_set(e, "model", path.c_str(), nullptr);
        GstBus* bus = gst_bus_new();
        gst_element_set_bus(e, bus);
        EXPECT_EQ(gst_element_set_state(e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE) << path;
        GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
        ASSERT_NE(m, nullptr) << path;
        GError* err = nullptr;
        gst_message_parse_error(m, &err, nullptr);
        EXPECT_EQ(err->domain, GST_RESOURCE_ERROR);
        const std::string text = err->message;
        EXPECT_NE(text.find(word), std::string::npos) << text;
        g_error_free(err);
        gst_message_unref(m);
        gst_element_set_state(e, GST_STATE_NULL);
        gst_bus_set_flushing(bus, TRUE);
        gst_object_unref(e);
        gst_object_unref(bus);
    }
}

// ---- frames ----------------------------------------------------------------

TEST(HmcmSynth, OneFramePerInputFrameWithItsPtsBitEqualToTheSynthesiser)
{
    REQUIRE_MODEL();
    const Eigen::MatrixXf& x = model().features;
    ASSERT_GT(x.rows(), 100);
    for (const std::string method : {"hmcm", "sam"}) {
        Synth t("method=" + method);
        ASSERT_TRUE(t.start(mfccFormat()));
        t.pushRows(x);
        EXPECT_TRUE(t.pullAll().empty()) << "held until EOS";
        t.eos();
        auto out = t.pullAll();
        ASSERT_EQ(out.size(), size_t(x.rows())) << method;
        for (size_t k = 0; k < out.size(); ++k) {
            EXPECT_EQ(GST_BUFFER_PTS(out[k]), frameTime(Eigen::Index(k)));
            EXPECT_EQ(GST_BUFFER_DURATION(out[k]), GST_SECOND / 50);
            EXPECT_FALSE(GST_BUFFER_FLAG_IS_SET(out[k], GST_BUFFER_FLAG_GAP));
        }
        s2f::SynthesisOptions o = model().synth->defaults;
        o.method = s2f::parseMethod(method);
        const Eigen::MatrixXf want = expected(o, x, s2f::Synthesiser::kDefaultMaxSegmentFrames);
        const Eigen::MatrixXf got = rowsOf(out, model().synth->outputDims());
        EXPECT_TRUE(got == want) << method << ": max difference " << (got - want).cwiseAbs().maxCoeff();
        EXPECT_GT(want.col(0).cwiseAbs().maxCoeff(), 0.0f) << "the mouth moves";
        EXPECT_EQ(t.counter("frames-in"), guint64(x.rows()));
        EXPECT_EQ(t.counter("frames-out"), guint64(x.rows()));
        gst_harness_push_event(t.h, gst_event_new_eos());
        GstEvent* ev;
        bool sawEos = false;
        while ((ev = gst_harness_try_pull_event(t.h))) {
            sawEos = sawEos || GST_EVENT_TYPE(ev) == GST_EVENT_EOS;
            gst_event_unref(ev);
        }
        EXPECT_TRUE(sawEos);
        unrefAll(out);
    }
}

TEST(HmcmSynth, OptionsChangeTheOutputLikeTheLibrarysOptions)
{
    REQUIRE_MODEL();
    const Eigen::MatrixXf x = model().features.topRows(120);
    s2f::SynthesisOptions o = model().synth->defaults;
    o.method = s2f::Method::Hmcm;
    o.hmcm.search = s2f::TrellisSearch::Viterbi;
    o.hmcm.viterbi.joinWeight = 4.0;
    o.hmcm.viterbi.beam = 20;
    o.postFilter = false;
    Synth t("method=hmcm search=viterbi join-weight=4 beam=20 post-filter=off");
    ASSERT_TRUE(t.start(mfccFormat()));
    t.pushRows(x);
    t.eos();
    auto out = t.pullAll();
    const Eigen::MatrixXf got = rowsOf(out, model().synth->outputDims());
    EXPECT_TRUE(got == expected(o, x, s2f::Synthesiser::kDefaultMaxSegmentFrames));
    EXPECT_FALSE(got == expected(model().synth->defaults, x, s2f::Synthesiser::kDefaultMaxSegmentFrames))
        << "the properties made no difference";
    unrefAll(out);
}

TEST(HmcmSynth, SpeechPcaInputEqualsFromSpeechPca)
{
    REQUIRE_MODEL();
    const Eigen::MatrixXf bm = model().speech->apply(model().features).cast<float>();
    Synth t("");
    ASSERT_TRUE(t.start(pcaFormat()));
    t.pushRows(bm);
    t.eos();
    auto out = t.pullAll();
    ASSERT_EQ(out.size(), size_t(bm.rows()));
    const s2f::Synthesiser syn(*model().synth, *model().speech, model().synth->defaults);
    EXPECT_TRUE(rowsOf(out, model().synth->outputDims()) == syn.fromSpeechPca(bm.cast<double>()).cast<float>());
    unrefAll(out);
}

TEST(HmcmSynth, LongInputIsDecodedInSegmentsWhileItStreams)
{
    REQUIRE_MODEL();
    // Three utterances back to back: 3 × ~150 frames, segments of at most 60.
    const Eigen::MatrixXf& one = model().features;
    Eigen::MatrixXf x(3 * one.rows(), one.cols());
    x << one, one, one;
    Synth t("max-segment=60");
    ASSERT_TRUE(t.start(mfccFormat()));
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = x;
    std::vector<GstBuffer*> out;
    size_t maxHeld = 0;
    for (Eigen::Index k = 0; k < x.rows(); ++k) {
        ASSERT_EQ(t.push(frameTime(k), rows.row(k).data(), int(x.cols())), GST_FLOW_OK);
        for (GstBuffer* b : t.pullAll()) out.push_back(b);
        maxHeld = std::max(maxHeld, size_t(k + 1) - out.size());
    }
    EXPECT_GT(out.size(), size_t(x.rows()) - 61) << "all but the last segment went out before EOS";
    EXPECT_LE(maxHeld, size_t(60 + 1 + s2f::Synthesiser(*model().synth, *model().speech, model().synth->defaults).contextFrames()));
    t.eos();
    for (GstBuffer* b : t.pullAll()) out.push_back(b);
    ASSERT_EQ(out.size(), size_t(x.rows()));
    for (size_t k = 0; k < out.size(); ++k) ASSERT_EQ(GST_BUFFER_PTS(out[k]), frameTime(Eigen::Index(k)));
    const Eigen::MatrixXf want = expected(model().synth->defaults, x, 60);
    EXPECT_TRUE(rowsOf(out, model().synth->outputDims()) == want);
    unrefAll(out);
}

TEST(HmcmSynth, GapFramesAreFilledAndOnlyAnAllGapInputGivesGapOutput)
{
    REQUIRE_MODEL();
    const int d = model().speech->featureDims();
    Eigen::MatrixXf x = model().features.topRows(80);
    {
        Synth t("");
        ASSERT_TRUE(t.start(mfccFormat()));
        const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = x;
        for (Eigen::Index k = 0; k < x.rows(); ++k) t.push(frameTime(k), rows.row(k).data(), d, k >= 30 && k < 35);
        t.eos();
        auto out = t.pullAll();
        ASSERT_EQ(out.size(), size_t(x.rows()));
        for (GstBuffer* b : out) EXPECT_FALSE(GST_BUFFER_FLAG_IS_SET(b, GST_BUFFER_FLAG_GAP));
        x.middleRows(30, 5).setConstant(std::numeric_limits<float>::quiet_NaN());
        EXPECT_TRUE(rowsOf(out, model().synth->outputDims()) ==
                    expected(model().synth->defaults, x, s2f::Synthesiser::kDefaultMaxSegmentFrames));
        unrefAll(out);
    }
    Synth t("");
    ASSERT_TRUE(t.start(mfccFormat()));
    for (int k = 0; k < 10; ++k) t.push(frameTime(k), nullptr, d, true);
    gst_harness_push_event(t.h, gst_event_new_gap(frameTime(10), 5 * GST_SECOND / 50));
    t.eos();
    auto out = t.pullAll();
    ASSERT_EQ(out.size(), 15u);
    for (size_t k = 0; k < out.size(); ++k) {
        EXPECT_TRUE(GST_BUFFER_FLAG_IS_SET(out[k], GST_BUFFER_FLAG_GAP));
        EXPECT_EQ(GST_BUFFER_PTS(out[k]), frameTime(Eigen::Index(k)));
    }
    unrefAll(out);
}

TEST(HmcmSynth, FlushDropsHeldFramesAndANewSegmentSendsTheOldOnes)
{
    REQUIRE_MODEL();
    const Eigen::MatrixXf& x = model().features;
    Synth t("");
    ASSERT_TRUE(t.start(mfccFormat()));
    t.pushRows(x.topRows(40));
    gst_harness_push_event(t.h, gst_event_new_flush_start());
    gst_harness_push_event(t.h, gst_event_new_flush_stop(TRUE));
    GstSegment seg;
    gst_segment_init(&seg, GST_FORMAT_TIME);
    gst_harness_push_event(t.h, gst_event_new_segment(&seg));
    EXPECT_TRUE(t.pullAll().empty()) << "the flushed frames never come out";
    t.pushRows(x.middleRows(40, 30), 40);
    // A new (non-flushing) segment: the 30 frames of the old one go out first.
    seg.base = 10 * GST_SECOND;
    gst_harness_push_event(t.h, gst_event_new_segment(&seg));
    auto out = t.pullAll();
    ASSERT_EQ(out.size(), 30u);
    EXPECT_EQ(GST_BUFFER_PTS(out.front()), frameTime(40));
    EXPECT_TRUE(rowsOf(out, model().synth->outputDims()) ==
                expected(model().synth->defaults, x.middleRows(40, 30), s2f::Synthesiser::kDefaultMaxSegmentFrames));
    unrefAll(out);
    t.pushRows(x.topRows(20));
    t.eos();
    out = t.pullAll();
    EXPECT_EQ(out.size(), 20u);
    EXPECT_EQ(t.counter("frames-in"), 90u);
    EXPECT_EQ(t.counter("frames-out"), 50u);
    unrefAll(out);
}

// ---- the model-element skeleton (plugins/common/model_element.hpp) ---------

namespace {

// The INFO lines of the `hfmodelcache` category ("loaded model PATH",
// "shared model PATH") while it lives; stderr logging is off meanwhile.
class CacheLog {
public:
    CacheLog()
    {
        gst_debug_set_active(TRUE);
        gst_debug_set_threshold_for_name("hfmodelcache", GST_LEVEL_INFO);
        gst_debug_remove_log_function(gst_debug_log_default);
        gst_debug_add_log_function(&CacheLog::log, this, nullptr);
    }
    ~CacheLog()
    {
        gst_debug_remove_log_function(&CacheLog::log);
        gst_debug_add_log_function(gst_debug_log_default, nullptr, nullptr);
        gst_debug_unset_threshold_for_name("hfmodelcache");
    }
    // The lines naming `path` since the last call.
    std::vector<std::string> take(const std::string& path)
    {
        std::lock_guard<std::mutex> g(lock_);
        std::vector<std::string> out;
        for (const auto& l : lines_)
            if (l.find(path) != std::string::npos) out.push_back(l.substr(0, l.find(' ')));
        lines_.clear();
        return out;
    }

private:
    static void log(GstDebugCategory* category, GstDebugLevel, const gchar*, const gchar*, gint, GObject*,
                    GstDebugMessage* message, gpointer self)
    {
        if (std::string(gst_debug_category_get_name(category)) != "hfmodelcache") return;
        auto* me = static_cast<CacheLog*>(self);
        std::lock_guard<std::mutex> g(me->lock_);
        me->lines_.push_back(gst_debug_message_get(message));
    }
    std::mutex lock_;
    std::vector<std::string> lines_;
};

// Sets `launch`'s element (one element) to PAUSED and back; true when it reached PAUSED.
bool pauseOnce(GstElement* e)
{
    const bool ok = gst_element_set_state(e, GST_STATE_PAUSED) != GST_STATE_CHANGE_FAILURE;
    gst_element_set_state(e, GST_STATE_NULL);
    return ok;
}

GstElement* makeElement(const std::string& launch)
{
    GError* err = nullptr;
    GstElement* e = gst_parse_launch(launch.c_str(), &err);
    if (err) g_error_free(err);
    return e;
}

}  // namespace

TEST(ModelElement, OneModelPerFileIsSharedAndReloadedWhenTheFileChanges)
{
    REQUIRE_MODEL();
    // A copy of our own, so that other tests' loads do not count.
    const std::string path = std::filesystem::path(model().path).parent_path() / "cache-test.hface";
    std::filesystem::copy_file(model().path, path, std::filesystem::copy_options::overwrite_existing);
    CacheLog log;
    GstElement* a = makeElement("hmcmsynth model=" + path);
    GstElement* b = makeElement("hmcmsynth model=" + path);
    ASSERT_NE(a, nullptr);
    ASSERT_NE(b, nullptr);
    // Two elements of the process at once: one load.
    ASSERT_NE(gst_element_set_state(a, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
    ASSERT_NE(gst_element_set_state(b, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
    EXPECT_EQ(log.take(path), (std::vector<std::string>{"loaded", "shared"}));
    gst_element_set_state(a, GST_STATE_NULL);
    gst_element_set_state(b, GST_STATE_NULL);
    // The latest load stays for the next pipeline.
    EXPECT_TRUE(pauseOnce(a));
    EXPECT_EQ(log.take(path), std::vector<std::string>{"shared"});
    // Rewritten (another modification time): loaded again.
    std::filesystem::last_write_time(path, std::filesystem::last_write_time(path) + std::chrono::seconds(10));
    EXPECT_TRUE(pauseOnce(a));
    EXPECT_TRUE(pauseOnce(b));
    EXPECT_EQ(log.take(path), (std::vector<std::string>{"loaded", "shared"}));
    // Another size: loaded again.
    { std::ofstream(path, std::ios::app) << "padding after the HDF5 data"; }
    EXPECT_TRUE(pauseOnce(b));
    EXPECT_EQ(log.take(path), std::vector<std::string>{"loaded"});
    gst_object_unref(a);
    gst_object_unref(b);
    // hierrecon and keyframesrc share the speaker model of one file.
    GstElement* r = makeElement("hierrecon model=" + path);
    const std::string keys = std::filesystem::path(path).parent_path() / "mouth.json";
    std::ofstream(keys) << R"({"format": "hierface-keyframes", "version": 1, "tracks": [
        {"node": "mouth", "mode": 0, "keys": [[0.0, 0.0], [0.5, 1.0]]}]})";
    GstElement* k = makeElement("keyframesrc keyframes=" + keys + " model=" + path);
    ASSERT_NE(r, nullptr);
    ASSERT_NE(k, nullptr);
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(k, bus);
    ASSERT_NE(gst_element_set_state(r, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
    const bool started = gst_element_set_state(k, GST_STATE_PAUSED) != GST_STATE_CHANGE_FAILURE;
    // Only a model error counts: keyframesrc's streaming thread may already
    // have stopped on its unlinked pad (a "not-linked" stream error) when the
    // bus is read, which says nothing about the model.
    while (GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR)) {
        GError* err = nullptr;
        gst_message_parse_error(m, &err, nullptr);
        if (err->domain == GST_RESOURCE_ERROR) ADD_FAILURE() << err->message;
        g_error_free(err);
        gst_message_unref(m);
    }
    EXPECT_TRUE(started);
    EXPECT_EQ(log.take(path), (std::vector<std::string>{"loaded", "shared"}));
    gst_element_set_state(r, GST_STATE_NULL);
    gst_element_set_state(k, GST_STATE_NULL);
    gst_bus_set_flushing(bus, TRUE);
    gst_object_unref(r);
    gst_object_unref(k);
    gst_object_unref(bus);
}

TEST(HmcmSynth, SinkCapsQueryAnswersWhatTheModelTakes)
{
    REQUIRE_MODEL();
    Synth t("");
    ASSERT_TRUE(t.playing);
    GstElement* e = gst_harness_find_element(t.h, "hmcmsynth");
    GstPad* sink = gst_element_get_static_pad(e, "sink");
    const auto accepts = [sink](const hf::gst::FeaturesFormat& f) {
        GstCaps* filter = hf::gst::makeFeaturesCaps(f);
        GstCaps* caps = gst_pad_query_caps(sink, filter);
        const bool ok = !gst_caps_is_empty(caps);
        gst_caps_unref(caps);
        gst_caps_unref(filter);
        return ok;
    };
    EXPECT_TRUE(accepts(mfccFormat()));
    EXPECT_TRUE(accepts(pcaFormat()));
    auto dims = mfccFormat();
    dims.dims += 1;
    auto cmn = mfccFormat();
    cmn.cmn = cmn.cmn == "none" ? "running" : "none";
    auto id = pcaFormat();
    id.modelId = "someone-else";
    auto modes = pcaFormat();
    modes.dims += 2;
    auto rate = mfccFormat();
    rate.rateNum = 100;
    for (const auto& f : {dims, cmn, id, modes, rate}) EXPECT_FALSE(accepts(f)) << hf::gst::featureKindName(f.kind);
    // Before the model is loaded: the template.
    gst_element_set_state(t.h->element, GST_STATE_NULL);
    EXPECT_TRUE(accepts(dims));
    gst_object_unref(sink);
    gst_object_unref(e);
}

TEST(HmcmSynth, LatencyQueryWhileTheStateChanges)
{
    REQUIRE_MODEL();
    Synth t("");
    ASSERT_TRUE(t.playing);
    GstElement* e = gst_harness_find_element(t.h, "hmcmsynth");
    GstPad* src = gst_element_get_static_pad(e, "src");
    std::atomic<bool> done{false};
    std::atomic<int> answered{0};
    std::thread queries([&] {
        while (!done) {
            GstQuery* q = gst_query_new_latency();
            if (gst_pad_query(src, q)) {
                GstClockTime min, max;
                gst_query_parse_latency(q, nullptr, &min, &max);
                // max-segment frames, plus the speech context once loaded; never bounded.
                EXPECT_GE(min, GstClockTime(s2f::Synthesiser::kDefaultMaxSegmentFrames) * (GST_SECOND / 50));
                EXPECT_FALSE(GST_CLOCK_TIME_IS_VALID(max));
                ++answered;
            }
            gst_query_unref(q);
        }
    });
    // Each READY→PAUSED shares the cached model, so the changes are quick.
    for (int i = 0; i < 20 || (answered < 20 && i < 2000); ++i) {
        EXPECT_NE(gst_element_set_state(e, GST_STATE_READY), GST_STATE_CHANGE_FAILURE);
        EXPECT_NE(gst_element_set_state(e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
    }
    done = true;
    queries.join();
    EXPECT_GT(answered.load(), 0);
    gst_object_unref(src);
    gst_object_unref(e);
}

// ---- live input: fixed-lag decoding (issue 19) -----------------------------

TEST(HmcmSynth, LatencyPropertyRangeAndDefault)
{
    GstElement* e = gst_element_factory_make("hmcmsynth", nullptr);
    ASSERT_TRUE(e);
    GParamSpecInt* spec = G_PARAM_SPEC_INT(g_object_class_find_property(G_OBJECT_GET_CLASS(e), "latency"));
    ASSERT_TRUE(spec);
    EXPECT_EQ(spec->minimum, 60);
    EXPECT_EQ(spec->maximum, 300);
    EXPECT_EQ(spec->default_value, 150);
    for (int ms : {60, 100, 300}) {
        g_object_set(e, "latency", ms, nullptr);
        int got = 0;
        g_object_get(e, "latency", &got, nullptr);
        EXPECT_EQ(got, ms);
    }
    gst_object_unref(e);
}

// Live upstream: the answer is hmcmsynth's lookahead (whole frames within
// the latency), bounded; latency= sets it; a file's upstream keeps the
// offline answer unless latency= is given.
TEST(HmcmSynth, LatencyQueryAnswersTheLookahead)
{
    REQUIRE_MODEL();
    GstClockTime min = 0, max = 0;
    {
        Synth t("", true);
        EXPECT_TRUE(latencyOf(t.h, &min, &max));
        EXPECT_EQ(min, 7 * GST_SECOND / 50);  // 150 ms: 7 frames of 20 ms (the harness adds 0)
    }
    {
        Synth t("latency=100", true);
        latencyOf(t.h, &min, &max);
        EXPECT_EQ(min, 5 * GST_SECOND / 50);
    }
    {
        Synth t("latency=300");
        EXPECT_FALSE(latencyOf(t.h, &min, &max));
        EXPECT_EQ(min, 15 * GST_SECOND / 50);
    }
}

// mfcc with running normalisation in front of a model trained with
// utterance normalisation negotiates, and the LATENCY answer is mfcc's
// framing plus hmcmsynth's lookahead.
TEST(HmcmSynth, RunningCmnFeedsAnUtteranceModelAndTheLatenciesAdd)
{
    REQUIRE_MODEL();
    ASSERT_EQ(model().speech->cmnMode(), hf::audio::CmnMode::Utterance);
    const std::string cvn = hf::audio::cvnModeName(model().speech->cvnMode());
    const std::string mfcc = "mfcc cmn=running cvn=" + std::string(cvn == "utterance" ? "running" : "none");
    GstHarness* alone = gst_harness_new_parse(mfcc.c_str());
    GstHarness* both = gst_harness_new_parse((mfcc + " ! hmcmsynth model=" + model().path).c_str());
    const char* audio = "audio/x-raw,format=" GST_AUDIO_NE(F32) ",rate=16000,channels=1,layout=interleaved";
    for (GstHarness* h : {alone, both}) gst_harness_set_src_caps_str(h, audio);
    GstClockTime a = 0, b = 0, max = 0;
    EXPECT_TRUE(latencyOf(alone, &a, &max, "mfcc"));
    EXPECT_TRUE(latencyOf(both, &b, &max));
    EXPECT_GT(a, 0u);
    EXPECT_EQ(b, a + 7 * GST_SECOND / 50);
    // One second of a tone: frames come out while it streams.
    GstBuffer* buf = gst_buffer_new_allocate(nullptr, 16000 * sizeof(float), nullptr);
    GstMapInfo map;
    gst_buffer_map(buf, &map, GST_MAP_WRITE);
    for (int i = 0; i < 16000; ++i) reinterpret_cast<float*>(map.data)[i] = 0.3f * std::sin(0.1f * float(i)) * float(i % 3000 < 1500);
    gst_buffer_unmap(buf, &map);
    GST_BUFFER_PTS(buf) = 0;
    EXPECT_EQ(gst_harness_push(both, buf), GST_FLOW_OK);
    EXPECT_GT(gst_harness_buffers_received(both), 30u);
    gst_harness_teardown(alone);
    gst_harness_teardown(both);
}

// With a live upstream, each frame is pushed once the frame L after it is
// in (L + 1 at the stream's start: the post-filter's first window), equal
// to the library's FixedLagDecoder; a flush resets and the stream goes on;
// EOS drains the rest.
TEST(HmcmSynth, LiveFramesComeOutWithinTheLookaheadFlushAndEos)
{
    REQUIRE_MODEL();
    const Eigen::MatrixXf& x = model().features;
    ASSERT_GE(x.rows(), 80);
    Synth t("", true);
    ASSERT_TRUE(t.start(mfccFormat()));
    const int lag = 7;
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = x;
    std::vector<GstBuffer*> out;
    for (Eigen::Index k = 0; k < 60; ++k) {
        ASSERT_EQ(t.push(frameTime(k), rows.row(k).data(), int(x.cols())), GST_FLOW_OK);
        for (GstBuffer* b : t.pullAll()) {
            EXPECT_LE(frameTime(k), GST_BUFFER_PTS(b) + (lag + 1) * (GST_SECOND / 50)) << "pushed late";
            out.push_back(b);
        }
        EXPECT_GE(Eigen::Index(out.size()), k - lag) << "frame " << k - lag << " is not out yet at input " << k;
    }
    s2f::Synthesiser syn(*model().synth, *model().speech, model().synth->defaults);
    const auto library = [&](Eigen::Index from, Eigen::Index n) {
        s2f::FixedLagDecoder dec(syn, s2f::SpeechInput::Features, int(x.cols()), lag);
        for (Eigen::Index k = from; k < from + n; ++k) dec.push(rows.row(k).data());
        dec.finish();
        return Eigen::MatrixXf(dec.take().cast<float>());
    };
    // Flush mid-stream: what was held is dropped, and the decoder starts again.
    gst_harness_push_event(t.h, gst_event_new_flush_start());
    gst_harness_push_event(t.h, gst_event_new_flush_stop(TRUE));
    GstSegment seg;
    gst_segment_init(&seg, GST_FORMAT_TIME);
    gst_harness_push_event(t.h, gst_event_new_segment(&seg));
    const Eigen::MatrixXf before = rowsOf(out, model().synth->outputDims());
    EXPECT_TRUE(before == library(0, 60).topRows(before.rows()));
    unrefAll(out);
    t.pushRows(x.middleRows(60, 20), 60);
    t.eos();
    out = t.pullAll();
    ASSERT_EQ(out.size(), 20u) << "EOS drains every frame";
    EXPECT_EQ(GST_BUFFER_PTS(out.front()), frameTime(60));
    EXPECT_TRUE(rowsOf(out, model().synth->outputDims()) == library(60, 20));
    unrefAll(out);
}
