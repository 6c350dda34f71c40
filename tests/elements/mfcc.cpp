// The mfcc element under GstHarness: caps, framing for any buffer size,
// timestamps, equality with hf::audio::Mfcc::computeAll, CMN and CVN modes, NaN
// input, flush/discont, speech-model output and model errors.
#include "hierface/audio/mfcc.hpp"
#include "hierface/audio/speech_pca.hpp"
#include "hierface/gst/features_caps.hpp"
#include "hierface/io/model_file.hpp"
#include "test_support.hpp"

#include <gst/audio/audio.h>
#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

namespace {

class GstEnv : public ::testing::Environment {
public:
    void SetUp() override { gst_init(nullptr, nullptr); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new GstEnv);

constexpr const char* kCaps16k = "audio/x-raw,format=F32LE,channels=1,rate=16000,layout=interleaved";

// Deterministic speech-like test signal: two tones plus noise.
std::vector<float> signal(size_t n, int rate = 16000, unsigned seed = 7)
{
    std::mt19937 rng(seed);
    std::normal_distribution<float> noise(0.0f, 0.05f);
    std::vector<float> x(n);
    for (size_t i = 0; i < n; ++i) {
        const double t = double(i) / rate;
        x[i] = float(0.3 * std::sin(2 * M_PI * 220 * t) * (1 + std::sin(2 * M_PI * 3 * t)) +
                     0.1 * std::sin(2 * M_PI * 1800 * t)) + noise(rng);
    }
    return x;
}

struct Harness {
    GstHarness* h;
    GstBus* bus = gst_bus_new();
    explicit Harness(const char* launch, const char* caps = kCaps16k) : h(gst_harness_new_parse(launch))
    {
        gst_element_set_bus(h->element, bus);
        if (caps) gst_harness_set_src_caps_str(h, caps);
    }
    ~Harness()
    {
        // Queued messages reference the element, which references the bus.
        gst_bus_set_flushing(bus, TRUE);
        gst_element_set_bus(h->element, nullptr);
        gst_harness_teardown(h);
        gst_object_unref(bus);
    }
    // Pushes x[begin, end) in buffers of `chunk` samples, timestamped from `t0`.
    GstFlowReturn push(const std::vector<float>& x, size_t chunk, GstClockTime t0 = 0, int rate = 16000,
                       size_t begin = 0, size_t end = size_t(-1))
    {
        end = std::min(end, x.size());
        for (size_t i = begin; i < end; i += chunk) {
            const size_t n = std::min(chunk, end - i);
            GstBuffer* b = gst_buffer_new_allocate(nullptr, n * sizeof(float), nullptr);
            gst_buffer_fill(b, 0, x.data() + i, n * sizeof(float));
            GST_BUFFER_PTS(b) = t0 + gst_util_uint64_scale(i - begin, GST_SECOND, rate);
            GST_BUFFER_DURATION(b) = gst_util_uint64_scale(n, GST_SECOND, rate);
            const GstFlowReturn r = gst_harness_push(h, b);
            if (r != GST_FLOW_OK) return r;
        }
        return GST_FLOW_OK;
    }
    void eos() { ASSERT_TRUE(gst_harness_push_event(h, gst_event_new_eos())); }
    std::vector<GstBuffer*> pullAll()
    {
        std::vector<GstBuffer*> out;
        while (gst_harness_buffers_in_queue(h) > 0) out.push_back(gst_harness_pull(h));
        return out;
    }
    hf::gst::FeaturesFormat format()
    {
        GstCaps* caps = gst_pad_get_current_caps(h->sinkpad);
        hf::gst::FeaturesFormat f;
        EXPECT_TRUE(hf::gst::parseFeaturesCaps(caps, f));
        if (caps) gst_caps_unref(caps);
        return f;
    }
};

// Frames × dims matrix of the buffers' payloads (unrefs them).
Eigen::MatrixXf toMatrix(std::vector<GstBuffer*>& bufs, int dims)
{
    Eigen::MatrixXf m(long(bufs.size()), dims);
    for (size_t r = 0; r < bufs.size(); ++r) {
        EXPECT_EQ(gst_buffer_get_size(bufs[r]), size_t(dims) * sizeof(float));
        std::vector<float> v(static_cast<size_t>(dims));
        gst_buffer_extract(bufs[r], 0, v.data(), v.size() * sizeof(float));
        for (int c = 0; c < dims; ++c) m(long(r), c) = v[size_t(c)];
        gst_buffer_unref(bufs[r]);
    }
    bufs.clear();
    return m;
}

void expectMatrixNear(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b, float tol)
{
    ASSERT_EQ(a.rows(), b.rows());
    ASSERT_EQ(a.cols(), b.cols());
    for (long r = 0; r < a.rows(); ++r)
        for (long c = 0; c < a.cols(); ++c)
            ASSERT_NEAR(a(r, c), b(r, c), tol * (1.0f + std::abs(b(r, c)))) << "frame " << r << " coeff " << c;
}

// The properties start at the library's defaults (MfccOptions, RunningCmn)
// and say so in their specs (gst-inspect shows those).
TEST(Mfcc, PropertyDefaultsAreTheLibrarysOptions)
{
    const hf::audio::MfccOptions o;
    GstElement* e = gst_element_factory_make("mfcc", nullptr);
    ASSERT_NE(e, nullptr);
    gint nFilters = 0, nCeps = 0, window = 0, cmn = -1;
    gdouble low = -1, high = -1, pre = -1;
    gboolean deltas = TRUE, deltaDeltas = TRUE;
    g_object_get(e, "n-filters", &nFilters, "n-ceps", &nCeps, "low-freq", &low, "high-freq", &high, "pre-emphasis", &pre,
                 "deltas", &deltas, "delta-deltas", &deltaDeltas, "cmn", &cmn, "cmn-window", &window, nullptr);
    EXPECT_EQ(nFilters, o.numFilters);
    EXPECT_EQ(nCeps, o.numCeps);
    EXPECT_EQ(low, o.lowFreq);
    EXPECT_EQ(high, o.highFreq);
    EXPECT_EQ(pre, o.preEmphasis);
    EXPECT_EQ(bool(deltas), o.deltas);
    EXPECT_EQ(bool(deltaDeltas), o.deltaDeltas);
    EXPECT_EQ(cmn, int(hf::audio::CmnMode::Utterance));
    EXPECT_EQ(window, hf::audio::RunningCmn::kDefaultWindowFrames);
    GParamSpec* spec = g_object_class_find_property(G_OBJECT_GET_CLASS(e), "n-ceps");
    ASSERT_NE(spec, nullptr);
    EXPECT_EQ(G_PARAM_SPEC_INT(spec)->default_value, o.numCeps);
    spec = g_object_class_find_property(G_OBJECT_GET_CLASS(e), "cmn-window");
    ASSERT_NE(spec, nullptr);
    EXPECT_EQ(G_PARAM_SPEC_INT(spec)->default_value, hf::audio::RunningCmn::kDefaultWindowFrames);
    gst_object_unref(e);
}

TEST(Mfcc, PadTemplates)
{
    GstElement* e = gst_element_factory_make("mfcc", nullptr);
    ASSERT_NE(e, nullptr);
    GstElementClass* klass = GST_ELEMENT_GET_CLASS(e);
    EXPECT_STREQ(gst_element_class_get_metadata(klass, GST_ELEMENT_METADATA_KLASS), "Filter/Analyzer/Audio");
    GstCaps* sink = gst_pad_template_get_caps(gst_element_class_get_pad_template(klass, "sink"));
    GstCaps* want = gst_caps_from_string("audio/x-raw,format=F32LE,channels=1,rate=[8000,96000],layout=interleaved");
    EXPECT_TRUE(gst_caps_is_equal(sink, want)) << gst_caps_to_string(sink);
    GstCaps* src = gst_pad_template_get_caps(gst_element_class_get_pad_template(klass, "src"));
    EXPECT_STREQ(gst_structure_get_name(gst_caps_get_structure(src, 0)), HF_FEATURES_MEDIA_TYPE);
    GstCaps* mfcc13 = gst_caps_from_string(HF_FEATURES_MEDIA_TYPE ",kind=mfcc,dims=13,rate=50/1,cmn=none");
    EXPECT_TRUE(gst_caps_can_intersect(src, mfcc13));
    for (GstCaps* c : {sink, want, src, mfcc13}) gst_caps_unref(c);
    gst_object_unref(e);
}

class MfccChunks : public ::testing::TestWithParam<size_t> {};

TEST_P(MfccChunks, FramesTimestampsAndValuesMatchComputeAll)
{
    const std::vector<float> x = signal(16123);  // ⌈16123/320⌉ = 51 frames
    Harness t("mfcc cmn=none");
    const GstClockTime t0 = GST_SECOND;
    ASSERT_EQ(t.push(x, GetParam(), t0), GST_FLOW_OK);
    t.eos();
    const hf::gst::FeaturesFormat f = t.format();
    EXPECT_EQ(f.kind, hf::gst::FeatureKind::Mfcc);
    EXPECT_EQ(f.dims, 13);
    EXPECT_EQ(f.rateNum, 50);
    EXPECT_EQ(f.rateDen, 1);
    EXPECT_EQ(f.cmn, "none");
    std::vector<GstBuffer*> bufs = t.pullAll();
    ASSERT_EQ(bufs.size(), 51u);
    for (size_t k = 0; k < bufs.size(); ++k) {
        EXPECT_EQ(GST_BUFFER_PTS(bufs[k]), t0 + k * 20 * GST_MSECOND) << k;
        EXPECT_EQ(GST_BUFFER_DURATION(bufs[k]), 20 * GST_MSECOND) << k;
        EXPECT_FALSE(GST_BUFFER_FLAG_IS_SET(bufs[k], GST_BUFFER_FLAG_GAP));
        EXPECT_EQ(GST_BUFFER_FLAG_IS_SET(bufs[k], GST_BUFFER_FLAG_DISCONT), k == 0);
    }
    hf::audio::Mfcc mfcc{hf::audio::MfccOptions{}};
    expectMatrixNear(toMatrix(bufs, 13), mfcc.computeAll(x), 1e-5f);
}

INSTANTIATE_TEST_SUITE_P(BufferSizes, MfccChunks, ::testing::Values(1, 7, 320, 4096));

TEST(Mfcc, DeltasAndOptionsMatchComputeAll)
{
    const std::vector<float> x = signal(9000);
    Harness t("mfcc cmn=none deltas=true delta-deltas=true n-filters=30 n-ceps=12 pre-emphasis=0.97 "
              "low-freq=60 high-freq=7000");
    ASSERT_EQ(t.push(x, 100), GST_FLOW_OK);
    t.eos();
    EXPECT_EQ(t.format().dims, 36);
    std::vector<GstBuffer*> bufs = t.pullAll();
    hf::audio::MfccOptions o;
    o.deltas = o.deltaDeltas = true;
    o.numFilters = 30;
    o.numCeps = 12;
    o.preEmphasis = 0.97;
    o.lowFreq = 60;
    o.highFreq = 7000;
    hf::audio::Mfcc mfcc(o);
    expectMatrixNear(toMatrix(bufs, 36), mfcc.computeAll(x), 1e-4f);
}

TEST(Mfcc, OtherRatesUseTheSame20msWindow)
{
    const std::vector<float> x = signal(44100, 44100);
    Harness t("mfcc cmn=none", "audio/x-raw,format=F32LE,channels=1,rate=44100,layout=interleaved");
    ASSERT_EQ(t.push(x, 1000, 0, 44100), GST_FLOW_OK);
    t.eos();
    EXPECT_EQ(t.format().rateNum, 50);
    std::vector<GstBuffer*> bufs = t.pullAll();
    ASSERT_EQ(bufs.size(), 50u);  // 44100 / 882
    EXPECT_EQ(GST_BUFFER_PTS(bufs[49]), 980 * GST_MSECOND);
    hf::audio::MfccOptions o;
    o.sampleRate = 44100;
    hf::audio::Mfcc mfcc(o);
    expectMatrixNear(toMatrix(bufs, 13), mfcc.computeAll(x), 1e-5f);
}

TEST(Mfcc, UtteranceCmnHoldsUntilEosAndCentres)
{
    const std::vector<float> x = signal(16000);
    Harness t("mfcc cvn=none");  // cmn=utterance is the default; the variance stays
    ASSERT_EQ(t.push(x, 512), GST_FLOW_OK);
    EXPECT_EQ(gst_harness_buffers_in_queue(t.h), 0u) << "utterance CMN must hold frames until EOS";
    t.eos();
    EXPECT_EQ(t.format().cmn, "utterance");
    std::vector<GstBuffer*> bufs = t.pullAll();
    const Eigen::MatrixXf m = toMatrix(bufs, 13);
    ASSERT_EQ(m.rows(), 50);
    EXPECT_LT(m.colwise().mean().cwiseAbs().maxCoeff(), 1e-4f);
    hf::audio::Mfcc mfcc{hf::audio::MfccOptions{}};
    Eigen::MatrixXf ref = mfcc.computeAll(x);
    hf::audio::applyUtteranceCmn(ref);
    expectMatrixNear(m, ref, 1e-4f);
}

TEST(Mfcc, RunningCmnMatchesLibrary)
{
    const std::vector<float> x = signal(32000);
    Harness t("mfcc cmn=running cmn-window=20 cvn=none");
    ASSERT_EQ(t.push(x, 640), GST_FLOW_OK);
    EXPECT_EQ(gst_harness_buffers_in_queue(t.h), 100u) << "running CMN is not delayed";
    t.eos();
    std::vector<GstBuffer*> bufs = t.pullAll();
    hf::audio::Mfcc mfcc{hf::audio::MfccOptions{}};
    Eigen::MatrixXf ref = mfcc.computeAll(x);
    hf::audio::RunningCmn cmn(13, 20);
    for (long r = 0; r < ref.rows(); ++r) {
        Eigen::VectorXf row = ref.row(r).transpose();
        cmn.apply(row.data());
        ref.row(r) = row.transpose();
    }
    expectMatrixNear(toMatrix(bufs, 13), ref, 1e-4f);
}

TEST(Mfcc, NonFiniteInputFlagsGapAndWarnsOnce)
{
    std::vector<float> x = signal(16000);
    x[5000] = std::numeric_limits<float>::quiet_NaN();   // frame 15
    x[9700] = std::numeric_limits<float>::infinity();     // frame 30
    Harness t("mfcc cmn=none");
    ASSERT_EQ(t.push(x, 333), GST_FLOW_OK);
    t.eos();
    std::vector<GstBuffer*> bufs = t.pullAll();
    ASSERT_EQ(bufs.size(), 50u);
    for (size_t k = 0; k < bufs.size(); ++k)
        EXPECT_EQ(GST_BUFFER_FLAG_IS_SET(bufs[k], GST_BUFFER_FLAG_GAP), k == 15 || k == 30) << k;
    for (GstBuffer* b : bufs) gst_buffer_unref(b);
    GstMessage* m = gst_bus_pop_filtered(t.bus, GST_MESSAGE_WARNING);
    ASSERT_NE(m, nullptr) << "no warning on the bus";
    GError* err = nullptr;
    gst_message_parse_warning(m, &err, nullptr);
    EXPECT_NE(std::string(err->message).find("NaN"), std::string::npos) << err->message;
    g_error_free(err);
    gst_message_unref(m);
    EXPECT_EQ(gst_bus_pop_filtered(t.bus, GST_MESSAGE_WARNING), nullptr) << "warned twice";
}

// The text of the first message of `type` on the harness' bus, "" if none.
std::string messageText(Harness& t, GstMessageType type)
{
    GstMessage* m = gst_bus_pop_filtered(t.bus, type);
    if (!m) return {};
    GError* e = nullptr;
    if (type == GST_MESSAGE_WARNING)
        gst_message_parse_warning(m, &e, nullptr);
    else
        gst_message_parse_error(m, &e, nullptr);
    const std::string text = e->message;
    g_error_free(e);
    gst_message_unref(m);
    return text;
}

TEST(Mfcc, UnsupportedCapsAreRefusedWithAWarningSayingWhy)
{
    const struct {
        const char* caps;
        const char* why;
    } cases[] = {
        {"audio/x-raw,format=S16LE,channels=1,rate=16000,layout=interleaved", "format=S16LE is outside F32LE"},
        {"audio/x-raw,format=F32LE,channels=2,rate=16000,layout=interleaved", "channels=2 is outside 1"},
        {"audio/x-raw,format=F32LE,channels=1,rate=4000,layout=interleaved", "rate=4000 is outside [ 8000, 96000 ]"},
        {"audio/x-raw,format=F32LE,channels=1,rate=16000", "the field layout is missing"},
        {"video/x-raw,format=GRAY8,width=4,height=4,framerate=25/1", "video/x-raw is not audio/x-raw"},
    };
    for (const auto& c : cases) {
        Harness t("mfcc", c.caps);
        const std::vector<float> x(640, 0.1f);
        EXPECT_EQ(t.push(x, 640), GST_FLOW_NOT_NEGOTIATED) << c.caps;
        const std::string warning = messageText(t, GST_MESSAGE_WARNING);
        EXPECT_NE(warning.find(c.why), std::string::npos) << c.caps << ": " << warning;
        EXPECT_EQ(messageText(t, GST_MESSAGE_WARNING), "") << "one warning per refused caps";
    }
}

// cvn: the library's normalisation (applyNormalisation), announced in the caps.
TEST(Mfcc, VarianceNormalisationMatchesLibrary)
{
    const std::vector<float> x = signal(32000);
    for (const char* mode : {"utterance", "running"}) {
        const std::string launch = std::string("mfcc cmn=") + mode + " cvn=" + mode + " cmn-window=20";
        Harness t(launch.c_str());
        ASSERT_EQ(t.push(x, 640), GST_FLOW_OK);
        t.eos();
        EXPECT_EQ(t.format().cvn, mode);
        std::vector<GstBuffer*> bufs = t.pullAll();
        const auto cmn = hf::audio::parseCmnMode(mode);
        const auto cvn = hf::audio::parseCvnMode(mode);
        const Eigen::MatrixXf ref = hf::audio::speechFeatures(x, hf::audio::MfccOptions{}, cmn, 20, cvn);
        const Eigen::MatrixXf got = toMatrix(bufs, 13);
        expectMatrixNear(got, ref, 1e-4f);
        Eigen::MatrixXf meanOnly = hf::audio::speechFeatures(x, hf::audio::MfccOptions{}, cmn, 20);
        EXPECT_GT((got - meanOnly).cwiseAbs().maxCoeff(), 0.1f) << mode << ": the variance was not normalised";
    }
    Harness plain("mfcc cvn=none");
    ASSERT_EQ(plain.push(x, 640), GST_FLOW_OK);
    plain.eos();
    EXPECT_EQ(plain.format().cvn, "none");
}

// cvn=auto (the default) normalises the variance like the mean, as the
// models hierface build makes expect: the same frames as cvn=<the cmn>.
TEST(Mfcc, DefaultVarianceNormalisationFollowsTheCmn)
{
    const std::vector<float> x = signal(32000);
    for (const char* mode : {"utterance", "running", "none"}) {
        Harness byDefault((std::string("mfcc cmn-window=20 cmn=") + mode).c_str());
        ASSERT_EQ(byDefault.push(x, 640), GST_FLOW_OK);
        byDefault.eos();
        EXPECT_EQ(byDefault.format().cvn, mode);
        std::vector<GstBuffer*> bufs = byDefault.pullAll();
        const Eigen::MatrixXf got = toMatrix(bufs, 13);
        const Eigen::MatrixXf ref = hf::audio::speechFeatures(x, hf::audio::MfccOptions{}, hf::audio::parseCmnMode(mode),
                                                              20, hf::audio::cvnLike(hf::audio::parseCmnMode(mode)));
        ASSERT_EQ(got.rows(), ref.rows()) << mode;
        expectMatrixNear(got, ref, 1e-4f);
    }
    GstElement* e = gst_element_factory_make("mfcc", nullptr);
    ASSERT_NE(e, nullptr);
    GParamSpec* spec = g_object_class_find_property(G_OBJECT_GET_CLASS(e), "cvn");
    ASSERT_NE(spec, nullptr);
    GEnumValue* def = g_enum_get_value(G_PARAM_SPEC_ENUM(spec)->enum_class, G_PARAM_SPEC_ENUM(spec)->default_value);
    ASSERT_NE(def, nullptr);
    EXPECT_STREQ(def->value_nick, "auto");
    gst_object_unref(e);
}

TEST(Mfcc, VarianceNormalisationNeedsTheSameCmnMode)
{
    Harness t("mfcc cmn=utterance cvn=running");
    const std::vector<float> x(640, 0.1f);
    EXPECT_NE(t.push(x, 640), GST_FLOW_OK);
    const std::string error = messageText(t, GST_MESSAGE_ERROR);
    EXPECT_NE(error.find("cvn=running"), std::string::npos) << error;
}

TEST(Mfcc, EmptyStreamGivesEosAndNoFrames)
{
    Harness t("mfcc");
    t.eos();
    EXPECT_EQ(gst_harness_buffers_in_queue(t.h), 0u);
    bool sawEos = false;
    while (GstEvent* e = gst_harness_try_pull_event(t.h)) {
        sawEos |= GST_EVENT_TYPE(e) == GST_EVENT_EOS;
        gst_event_unref(e);
    }
    EXPECT_TRUE(sawEos);
}

TEST(Mfcc, FlushDropsHeldDataAndRestartsNumbering)
{
    const std::vector<float> a = signal(1000, 16000, 1), b = signal(16123, 16000, 2);
    Harness t("mfcc cmn=utterance cvn=none");
    ASSERT_EQ(t.push(a, 100, 3 * GST_SECOND), GST_FLOW_OK);
    ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_flush_start()));
    ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_flush_stop(TRUE)));
    GstSegment seg;
    gst_segment_init(&seg, GST_FORMAT_TIME);
    ASSERT_TRUE(gst_harness_push_event(t.h, gst_event_new_segment(&seg)));
    ASSERT_EQ(t.push(b, 999), GST_FLOW_OK);
    t.eos();
    std::vector<GstBuffer*> bufs = t.pullAll();
    ASSERT_EQ(bufs.size(), 51u);
    EXPECT_EQ(GST_BUFFER_PTS(bufs[0]), 0u);
    EXPECT_EQ(GST_BUFFER_OFFSET(bufs[0]), 0u);
    hf::audio::Mfcc mfcc{hf::audio::MfccOptions{}};
    Eigen::MatrixXf ref = mfcc.computeAll(b);
    hf::audio::applyUtteranceCmn(ref);
    expectMatrixNear(toMatrix(bufs, 13), ref, 1e-4f);
}

TEST(Mfcc, DiscontEndsTheRun)
{
    const std::vector<float> x = signal(1000);
    Harness t("mfcc cmn=none");
    ASSERT_EQ(t.push(x, 1000), GST_FLOW_OK);  // 3 windows + 40 samples
    GstBuffer* b = gst_buffer_new_allocate(nullptr, 640 * sizeof(float), nullptr);
    gst_buffer_memset(b, 0, 0, 640 * sizeof(float));
    GST_BUFFER_PTS(b) = 5 * GST_SECOND;
    GST_BUFFER_FLAG_SET(b, GST_BUFFER_FLAG_DISCONT);
    ASSERT_EQ(gst_harness_push(t.h, b), GST_FLOW_OK);
    t.eos();
    std::vector<GstBuffer*> bufs = t.pullAll();
    ASSERT_EQ(bufs.size(), 5u);  // the 40-sample tail of the first run is dropped
    EXPECT_EQ(GST_BUFFER_PTS(bufs[2]), 40 * GST_MSECOND);
    EXPECT_EQ(GST_BUFFER_PTS(bufs[3]), 5 * GST_SECOND);
    EXPECT_TRUE(GST_BUFFER_FLAG_IS_SET(bufs[3], GST_BUFFER_FLAG_DISCONT));
    EXPECT_EQ(GST_BUFFER_PTS(bufs[4]), 5 * GST_SECOND + 20 * GST_MSECOND);
    for (GstBuffer* buf : bufs) gst_buffer_unref(buf);
}

std::string writeSpeechModel(const std::string& dir, std::string& modelId, hf::audio::SpeechModel& model)
{
    hf::audio::MfccOptions o;
    o.deltas = true;
    const hf::audio::SpeechModel fitted = [&] {
        hf::audio::Mfcc mfcc(o);
        std::vector<Eigen::MatrixXf> feats;
        for (unsigned s = 1; s <= 3; ++s) {
            Eigen::MatrixXf f = mfcc.computeAll(signal(16000, 16000, s));
            hf::audio::applyUtteranceCmn(f);
            feats.push_back(f);
        }
        return hf::audio::SpeechModel::fit(feats, o, hf::audio::CmnMode::Utterance, 0.95);
    }();
    const std::string path = dir + "/speech.hface";
    auto w = hf::io::ModelWriter::create(path);
    fitted.save(w);
    modelId = w.modelId();
    w.commit();
    model = fitted;
    return path;
}

TEST(Mfcc, OtherRatesThanTheModelsAreRefusedNamingTheRate)
{
    std::string id;
    hf::audio::SpeechModel model;
    const std::string path = writeSpeechModel(hf::test::scratchDir("mfcc-model-rate"), id, model);
    Harness t(("mfcc model=" + path).c_str(), nullptr);
    gst_harness_play(t.h);
    gst_harness_set_src_caps_str(t.h, "audio/x-raw,format=F32LE,channels=1,rate=22050,layout=interleaved");
    const std::vector<float> x(640, 0.1f);
    EXPECT_EQ(t.push(x, 640), GST_FLOW_NOT_NEGOTIATED);
    const std::string warning = messageText(t, GST_MESSAGE_WARNING);
    EXPECT_NE(warning.find("rate=22050 is outside 16000"), std::string::npos) << warning;
}

// The sink pad's CAPS query answers what the element takes: F32 mono, at
// the model's rate once the model is loaded.
TEST(Mfcc, SinkCapsQueryAnswersTheFormatAndTheModelsRate)
{
    std::string id;
    hf::audio::SpeechModel model;
    const std::string path = writeSpeechModel(hf::test::scratchDir("mfcc-model-query"), id, model);
    GstElement* e = gst_element_factory_make("mfcc", nullptr);
    ASSERT_NE(e, nullptr);
    g_object_set(e, "model", path.c_str(), nullptr);
    GstPad* sink = gst_element_get_static_pad(e, "sink");
    const auto accepts = [sink](const char* caps) {
        GstCaps* filter = gst_caps_from_string(caps);
        GstCaps* answer = gst_pad_query_caps(sink, filter);
        const bool ok = !gst_caps_is_empty(answer);
        gst_caps_unref(answer);
        gst_caps_unref(filter);
        return ok;
    };
    const char* s16 = "audio/x-raw,format=S16LE,channels=1,rate=16000,layout=interleaved";
    const char* f32at22k = "audio/x-raw,format=" GST_AUDIO_NE(F32) ",channels=1,rate=22050,layout=interleaved";
    const char* f32at16k = "audio/x-raw,format=" GST_AUDIO_NE(F32) ",channels=1,rate=16000,layout=interleaved";
    EXPECT_FALSE(accepts(s16));
    EXPECT_TRUE(accepts(f32at22k)) << "any rate before the model is loaded";
    ASSERT_NE(gst_element_set_state(e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
    EXPECT_FALSE(accepts(s16));
    EXPECT_FALSE(accepts(f32at22k)) << "the model's rate only";
    EXPECT_TRUE(accepts(f32at16k));
    gst_element_set_state(e, GST_STATE_NULL);
    EXPECT_TRUE(accepts(f32at22k)) << "any rate once the model is released";
    gst_object_unref(sink);
    gst_object_unref(e);
}

TEST(Mfcc, ModelGivesSpeechPca)
{
    std::string id;
    hf::audio::SpeechModel model;
    const std::string path = writeSpeechModel(hf::test::scratchDir("mfcc-model"), id, model);
    const std::vector<float> x = signal(12345, 16000, 9);
    Harness t(("mfcc cmn=none n-ceps=5 model=" + path).c_str(), nullptr);
    gst_harness_play(t.h);
    gst_harness_set_src_caps_str(t.h, kCaps16k);
    ASSERT_EQ(t.push(x, 4096), GST_FLOW_OK);
    t.eos();
    const hf::gst::FeaturesFormat f = t.format();
    EXPECT_EQ(f.kind, hf::gst::FeatureKind::SpeechPca);
    EXPECT_EQ(f.dims, model.modes());
    EXPECT_EQ(f.modelId, id);
    EXPECT_EQ(f.cmn, "utterance");  // the model's, not the property's
    std::vector<GstBuffer*> bufs = t.pullAll();
    const Eigen::MatrixXf got = toMatrix(bufs, model.modes());
    const Eigen::MatrixXf ref = model.apply(model.features(x)).cast<float>();
    expectMatrixNear(got, ref, 1e-3f);
}

GError* startError(const std::string& path)
{
    GstElement* e = gst_element_factory_make("mfcc", nullptr);
    GstBus* bus = gst_bus_new();
    gst_element_set_bus(e, bus);
    g_object_set(e, "model", path.c_str(), nullptr);
    EXPECT_EQ(gst_element_set_state(e, GST_STATE_PAUSED), GST_STATE_CHANGE_FAILURE);
    GstMessage* m = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
    GError* err = nullptr;
    if (m) {
        gst_message_parse_error(m, &err, nullptr);
        gst_message_unref(m);
    }
    gst_element_set_state(e, GST_STATE_NULL);
    gst_bus_set_flushing(bus, TRUE);
    gst_element_set_bus(e, nullptr);
    gst_object_unref(bus);
    gst_object_unref(e);
    return err;
}

TEST(Mfcc, MissingOrCorruptModelIsAResourceError)
{
    const std::string dir = hf::test::scratchDir("mfcc-bad-model");
    GError* err = startError(dir + "/absent.hface");
    ASSERT_NE(err, nullptr);
    EXPECT_TRUE(g_error_matches(err, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_NOT_FOUND));
    EXPECT_NE(std::string(err->message).find("absent.hface"), std::string::npos) << err->message;
    g_error_free(err);

    std::ofstream(dir + "/junk.hface") << "not an HDF5 file at all";
    err = startError(dir + "/junk.hface");
    ASSERT_NE(err, nullptr);
    EXPECT_TRUE(g_error_matches(err, GST_RESOURCE_ERROR, GST_RESOURCE_ERROR_OPEN_READ));
    EXPECT_NE(std::string(err->message).find("junk.hface"), std::string::npos) << err->message;
    g_error_free(err);
}

}  // namespace
