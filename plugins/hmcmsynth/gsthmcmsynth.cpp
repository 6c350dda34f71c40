/**
 * SECTION:element-hmcmsynth
 * @title: hmcmsynth
 *
 * Speech-driven synthesis (thesis §5–§8, docs/method.md §8–§9): speech
 * features in (`application/x-hierface-features`, features_caps.hpp: MFCC
 * after the model's CMN from `mfcc`, or the model's speech-PCA coefficients
 * from `mfcc model=…`), the appearance parameters c of the model's
 * speech-driven nodes out (`application/x-hierface-params`, params_caps.hpp),
 * one parameter frame per input frame with the input frame's PTS and
 * duration, for `hierrecon`.
 *
 * Decoding is offline (SAM, or HMCM with the thesis or a Viterbi search
 * over the candidate trellis, then the inverse-s.d. post-filter): frames are
 * held until EOS, then decoded and pushed, then EOS is forwarded. To bound
 * memory, whenever more than `max-segment` frames are held the frames up to
 * the quietest frame of the last quarter of the first `max-segment` are
 * decoded and pushed (hf::speech2face::StreamingDecoder); the output equals
 * decoding the whole utterance at once (hf::speech2face::Synthesiser) bit
 * for bit. GAP input frames take the nearest valid frame's speech; output
 * frames carry GAP only when every input frame so far was GAP.
 *
 * Caps: kind=mfcc needs `dims` = the model's feature dims and `cmn` = the
 * model's CMN (the model's speech PCA is applied here); kind=speech-pca
 * needs `dims` = the speech PCA's modes and `model-id` = the model's id;
 * `rate` must be the model's frame rate (50/1). Otherwise the caps are
 * refused with a CORE NEGOTIATION error naming both values.
 *
 * The latency query answers `max-segment` frames (the longest hold) as the
 * minimum and no maximum when decoding offline. Behind a tee, give the
 * other branches unbounded queues (docs/platform.md).
 *
 * Live input (upstream answers LATENCY live, or `latency` set): fixed-lag
 * decoding (hf::speech2face::FixedLagDecoder): each output frame is pushed
 * as soon as it is final, once the input `latency` ms (whole frames) after
 * it has arrived; the latency query then answers that lookahead, bounded.
 * Models with utterance CMN/CVN also take running CMN/CVN features.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 clipsrc location=speech.wav ! audioconvert ! audioresample ! mfcc model=s.hface ! \
 *     hmcmsynth model=s.hface ! hierrecon model=s.hface ! videoconvert ! autovideosink
 * gst-launch-1.0 filesrc location=speech.wav ! wavparse ! audioconvert ! audioresample ! mfcc ! \
 *     hmcmsynth model=s.hface method=sam ! fakesink dump=true
 * gst-launch-1.0 autoaudiosrc ! audioconvert ! audioresample ! mfcc cmn=running cvn=running ! \
 *     hmcmsynth model=s.hface latency=150 ! hierrecon model=s.hface ! videoconvert ! autovideosink
 * ]|
 */
#include "gsthmcmsynth-private.h"

#include "hierface/core/error.hpp"
#include "hierface/gst/params_caps.hpp"

#include <numeric>

GST_DEBUG_CATEGORY(hmcm_synth_debug);
#define GST_CAT_DEFAULT hmcm_synth_debug

namespace {

namespace s2f = hf::speech2face;

enum { PROP_0, PROP_MODEL, PROP_METHOD, PROP_SEARCH, PROP_POST_FILTER, PROP_JOIN_WEIGHT, PROP_BEAM,
       PROP_MAX_SEGMENT, PROP_LATENCY, PROP_FRAMES_IN, PROP_FRAMES_OUT };

GstStaticPadTemplate sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS(HF_FEATURES_CAPS_TEMPLATE));
GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS(HF_PARAMS_CAPS_TEMPLATE));

GType register_enum(gsize* type, const char* name, const GEnumValue* values)
{
    if (g_once_init_enter(type)) g_once_init_leave(type, g_enum_register_static(name, values));
    return GType(*type);
}

// The model's stored configuration with the properties that are not
// `default` applied.
s2f::SynthesisOptions synthesis_options(const s2f::SynthModel& m, const HmcmSynthSettings& s)
{
    s2f::SynthesisOptions o = m.defaults;
    if (s.method != HmcmSynthMethod::Default)
        o.method = s.method == HmcmSynthMethod::Sam   ? s2f::Method::Sam
                   : s.method == HmcmSynthMethod::Nn  ? s2f::Method::Nn
                   : s.method == HmcmSynthMethod::Mlp ? s2f::Method::Mlp
                                                      : s2f::Method::Hmcm;
    if (s.search != HmcmSynthSearch::Default)
        o.hmcm.search = s.search == HmcmSynthSearch::Thesis ? s2f::TrellisSearch::Thesis : s2f::TrellisSearch::Viterbi;
    if (s.postFilter != HmcmSynthPostFilter::Default) o.postFilter = s.postFilter == HmcmSynthPostFilter::On;
    if (s.joinWeight >= 0.0) o.hmcm.viterbi.joinWeight = s.joinWeight;
    if (s.beam > 0) o.hmcm.viterbi.beam = s.beam;
    return o;
}

// The features the model takes: MFCC of its feature dims after its CMN
// and CVN, or its own speech-PCA coefficients, at its frame rate.
GstCaps* accepted_features(const HmcmSynthPrivate* p)
{
    hf::gst::FeaturesFormat mfcc;
    mfcc.kind = hf::gst::FeatureKind::Mfcc;
    mfcc.dims = p->speech->featureDims();
    mfcc.rateNum = p->rateNum;
    mfcc.rateDen = p->rateDen;
    mfcc.cmn = hf::audio::cmnModeName(p->speech->cmnMode());
    mfcc.cvn = hf::audio::cvnModeName(p->speech->cvnMode());
    hf::gst::FeaturesFormat pca = mfcc;
    pca.kind = hf::gst::FeatureKind::SpeechPca;
    pca.dims = p->speech->modes();
    pca.cvn = "none";
    pca.modelId = p->modelId;
    GstCaps* caps = hf::gst::makeFeaturesCaps(mfcc);
    if (p->speech->cmnMode() == hf::audio::CmnMode::Utterance) {
        // Running normalisation estimates the utterance's causally: live
        // input for the same model (docs/elements.md, hmcmsynth).
        hf::gst::FeaturesFormat running = mfcc;
        running.cmn = "running";
        if (p->speech->cvnMode() == hf::audio::CvnMode::Utterance) running.cvn = "running";
        GstCaps* live = hf::gst::makeFeaturesCaps(running);
        gst_caps_append(caps, live);
    }
    GstCaps* second = hf::gst::makeFeaturesCaps(pca);
    gst_structure_remove_fields(gst_caps_get_structure(second, 0), "cmn", "cvn", nullptr);  // not checked
    gst_caps_append(caps, second);
    return caps;
}

}  // namespace

G_DEFINE_TYPE(GstHmcmSynth, gst_hmcm_synth, GST_TYPE_ELEMENT);
GST_ELEMENT_REGISTER_DEFINE(hmcmsynth, "hmcmsynth", GST_RANK_NONE, GST_TYPE_HMCM_SYNTH);

GType gst_hmcm_synth_method_get_type(void)
{
    static gsize type = 0;
    static const GEnumValue values[] = {
        {int(HmcmSynthMethod::Default), "The model's stored default method", "default"},
        {int(HmcmSynthMethod::Hmcm), "Hidden Markov coarticulation model (candidate trellis)", "hmcm"},
        {int(HmcmSynthMethod::Sam), "Speech-appearance model (per-cluster joint PCA, median filter)", "sam"},
        {int(HmcmSynthMethod::Nn), "Mean of the training frames of nearest speech context (beyond the thesis)", "nn"},
        {int(HmcmSynthMethod::Mlp), "Feed-forward networks over a wide speech context, averaged (beyond the thesis)", "mlp"},
        {0, nullptr, nullptr}};
    return register_enum(&type, "GstHmcmSynthMethod", values);
}

GType gst_hmcm_synth_search_get_type(void)
{
    static gsize type = 0;
    static const GEnumValue values[] = {
        {int(HmcmSynthSearch::Default), "The model's stored default search", "default"},
        {int(HmcmSynthSearch::Thesis), "The thesis's greedy per-column choice", "thesis"},
        {int(HmcmSynthSearch::Viterbi), "Viterbi over the trellis: target + join-weight x join costs", "viterbi"},
        {0, nullptr, nullptr}};
    return register_enum(&type, "GstHmcmSynthSearch", values);
}

GType gst_hmcm_synth_post_filter_get_type(void)
{
    static gsize type = 0;
    static const GEnumValue values[] = {
        {int(HmcmSynthPostFilter::Default), "As the model stores", "default"},
        {int(HmcmSynthPostFilter::On), "Smooth the output with the inverse-s.d. filter", "on"},
        {int(HmcmSynthPostFilter::Off), "No post-filter", "off"},
        {0, nullptr, nullptr}};
    return register_enum(&type, "GstHmcmSynthPostFilter", values);
}

// ---- setup --------------------------------------------------------------

// Loads /speech and /synth and builds the synthesiser; posts an ERROR.
static gboolean gst_hmcm_synth_start(GstHmcmSynth* self)
{
    HmcmSynthPrivate* p = self->priv;
    hmcm_synth_reset_stream(p);
    p->framesIn = 0;
    p->framesOut = 0;
    const HmcmSynthSettings s = p->settings.copy();  // properties may change while the model loads
    if (s.model.empty()) {
        GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("No model set: hmcmsynth needs model=PATH."), (nullptr));
        return FALSE;
    }
    const std::string detail = "model=" + s.model;
    const auto load = [&] {
        const hf::gst::SynthModelFile m = hf::gst::sharedSynthModel(GST_OBJECT(self), s.model);
        p->modelId = m.modelId;
        p->speech = m.speech;
        p->synth = m.synth;
    };
    const auto build = [&] {
        p->synthesiser = std::make_unique<s2f::Synthesiser>(*p->synth, *p->speech, synthesis_options(*p->synth, s));
        p->synthesiser->maxSegmentFrames = s.maxSegment;
    };
    if (!hf::gst::loadOrPost(GST_ELEMENT(self), load, GST_RESOURCE_ERROR_OPEN_READ, GST_RESOURCE_ERROR_READ, detail) ||
        !hf::gst::loadOrPost(GST_ELEMENT(self), build, GST_RESOURCE_ERROR_SETTINGS, GST_RESOURCE_ERROR_SETTINGS, detail))
        return FALSE;
    const hf::audio::MfccOptions& mfcc = p->speech->mfccOptions();
    const int g = std::gcd(mfcc.sampleRate, mfcc.frameShift());
    p->rateNum = mfcc.sampleRate / g;
    p->rateDen = mfcc.frameShift() / g;

    hf::gst::ParamsFormat out;
    for (size_t i = 0; i < p->synth->nodes.size(); ++i) out.nodes.push_back({p->synth->nodes[i], p->synth->nodeDims[i]});
    out.rateNum = p->rateNum;
    out.rateDen = p->rateDen;
    out.modelId = p->modelId;
    GstCaps* caps = hf::gst::makeParamsCaps(out);
    p->answers.setSrcCaps(caps);
    gst_caps_unref(caps);
    caps = accepted_features(p);
    p->answers.setSinkCaps(caps);
    gst_caps_unref(caps);
    // Offline: a frame may wait for max-segment (+ context) frames after it,
    // or for EOS on a shorter utterance; nothing bounds the maximum.
    hf::gst::Latency latency;
    latency.min = gst_util_uint64_scale(guint64(s.maxSegment + p->synthesiser->contextFrames()),
                                        GST_SECOND * guint64(p->rateDen), guint64(p->rateNum));
    latency.unbounded = true;
    p->answers.setLatency(latency);
    const s2f::SynthesisOptions& o = p->synthesiser->options();
    GST_INFO_OBJECT(self, "model %s (id %s): %zu speech-driven nodes, %d dims; %s, search %s, join weight %g, beam %d, "
                    "post-filter %s, segments of at most %d frames", s.model.c_str(), p->modelId.c_str(),
                    p->synth->nodes.size(), p->synth->outputDims(), s2f::methodName(o.method),
                    s2f::searchName(o.hmcm.search), o.hmcm.viterbi.joinWeight, o.hmcm.viterbi.beam,
                    o.postFilter ? "on" : "off", s.maxSegment);
    return TRUE;
}

static void gst_hmcm_synth_stop(GstHmcmSynth* self)
{
    HmcmSynthPrivate* p = self->priv;
    p->answers.clear();  // first: queries from other threads stop reading the model
    hmcm_synth_reset_stream(p);
    // The decoder belongs to the negotiated format: forget both, so that the
    // next start negotiates (and builds a decoder) again.
    p->haveFormat = false;
    p->decoder.reset();
    p->synthesiser.reset();
    p->synth.reset();
    p->speech.reset();
}

// ---- GObject / GstElement -----------------------------------------------

static GstStateChangeReturn gst_hmcm_synth_change_state(GstElement* element, GstStateChange transition)
{
    auto* self = GST_HMCM_SYNTH(element);
    return hf::gst::changeModelState(element, transition, GST_ELEMENT_CLASS(gst_hmcm_synth_parent_class),
                                     [self] { return gst_hmcm_synth_start(self); },
                                     [self] { gst_hmcm_synth_stop(self); });
}

static void gst_hmcm_synth_set_property(GObject* object, guint id, const GValue* v, GParamSpec* pspec)
{
    GST_HMCM_SYNTH(object)->priv->settings.with([&](HmcmSynthSettings& s) {
        switch (id) {
        case PROP_MODEL: s.model = g_value_get_string(v) ? g_value_get_string(v) : ""; break;
        case PROP_METHOD: s.method = HmcmSynthMethod(g_value_get_enum(v)); break;
        case PROP_SEARCH: s.search = HmcmSynthSearch(g_value_get_enum(v)); break;
        case PROP_POST_FILTER: s.postFilter = HmcmSynthPostFilter(g_value_get_enum(v)); break;
        case PROP_JOIN_WEIGHT: s.joinWeight = g_value_get_double(v); break;
        case PROP_BEAM: s.beam = g_value_get_int(v); break;
        case PROP_MAX_SEGMENT: s.maxSegment = g_value_get_int(v); break;
        case PROP_LATENCY:
            s.latencyMs = g_value_get_int(v);
            s.latencySet = true;
            break;
        default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec); break;
        }
    });
}

static void gst_hmcm_synth_get_property(GObject* object, guint id, GValue* v, GParamSpec* pspec)
{
    auto* p = GST_HMCM_SYNTH(object)->priv;
    p->settings.with([&](const HmcmSynthSettings& s) {
        switch (id) {
        case PROP_MODEL: g_value_set_string(v, s.model.empty() ? nullptr : s.model.c_str()); break;
        case PROP_METHOD: g_value_set_enum(v, int(s.method)); break;
        case PROP_SEARCH: g_value_set_enum(v, int(s.search)); break;
        case PROP_POST_FILTER: g_value_set_enum(v, int(s.postFilter)); break;
        case PROP_JOIN_WEIGHT: g_value_set_double(v, s.joinWeight); break;
        case PROP_BEAM: g_value_set_int(v, s.beam); break;
        case PROP_MAX_SEGMENT: g_value_set_int(v, s.maxSegment); break;
        case PROP_LATENCY: g_value_set_int(v, s.latencyMs); break;
        case PROP_FRAMES_IN: g_value_set_uint64(v, p->framesIn.load()); break;
        case PROP_FRAMES_OUT: g_value_set_uint64(v, p->framesOut.load()); break;
        default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec); break;
        }
    });
}

static void gst_hmcm_synth_finalize(GObject* object)
{
    delete GST_HMCM_SYNTH(object)->priv;
    G_OBJECT_CLASS(gst_hmcm_synth_parent_class)->finalize(object);
}

static void gst_hmcm_synth_init(GstHmcmSynth* self)
{
    self->priv = new HmcmSynthPrivate();
    gst_segment_init(&self->priv->segment, GST_FORMAT_TIME);
    hf::gst::addFilterPads(GST_ELEMENT(self), &sink_template, &src_template, {GST_DEBUG_FUNCPTR(hmcm_synth_chain),
                           GST_DEBUG_FUNCPTR(hmcm_synth_sink_event), GST_DEBUG_FUNCPTR(hmcm_synth_sink_query),
                           GST_DEBUG_FUNCPTR(hmcm_synth_src_query)}, true, &self->sinkpad, &self->srcpad);
}

static void gst_hmcm_synth_class_init(GstHmcmSynthClass* klass)
{
    GST_DEBUG_CATEGORY_INIT(hmcm_synth_debug, "hmcmsynth", 0, "hierface speech-driven synthesis");
    auto* gobject = G_OBJECT_CLASS(klass);
    auto* element = GST_ELEMENT_CLASS(klass);
    gobject->set_property = gst_hmcm_synth_set_property;
    gobject->get_property = gst_hmcm_synth_get_property;
    gobject->finalize = gst_hmcm_synth_finalize;
    element->change_state = GST_DEBUG_FUNCPTR(gst_hmcm_synth_change_state);

    const HmcmSynthSettings d;
    const auto flags = GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY);
    const auto readOnly = GParamFlags(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS);
    const auto add = [gobject](guint id, GParamSpec* spec) { g_object_class_install_property(gobject, id, spec); };
    add(PROP_MODEL, g_param_spec_string("model", "Model",
        "Speaker model with /speech and /synth (.hface, required; hierface synth trains /synth)", nullptr, flags));
    add(PROP_METHOD, g_param_spec_enum("method", "Method", "Synthesis method (default: the model's stored one)",
        GST_TYPE_HMCM_SYNTH_METHOD, int(d.method), flags));
    add(PROP_SEARCH, g_param_spec_enum("search", "Search", "HMCM trellis search (default: the model's stored one)",
        GST_TYPE_HMCM_SYNTH_SEARCH, int(d.search), flags));
    add(PROP_POST_FILTER, g_param_spec_enum("post-filter", "Post-filter",
        "Inverse-s.d. smoothing of the output (default: as the model stores)", GST_TYPE_HMCM_SYNTH_POST_FILTER,
        int(d.postFilter), flags));
    add(PROP_JOIN_WEIGHT, g_param_spec_double("join-weight", "Join weight",
        "Viterbi search: weight of the join cost against the target cost (-1: the model's stored value)",
        kHmcmSynthModelJoinWeight, G_MAXDOUBLE, d.joinWeight, flags));
    add(PROP_BEAM, g_param_spec_int("beam", "Beam",
        "Viterbi search: partial paths kept per frame (0: the model's stored value)", 0, G_MAXINT, d.beam, flags));
    add(PROP_MAX_SEGMENT, g_param_spec_int("max-segment", "Maximum segment",
        "Frames held before a segment is decoded (cut at the quietest frame of its last quarter); bounds memory "
        "and is the element's latency", 8, G_MAXINT, d.maxSegment, flags));
    add(PROP_LATENCY, g_param_spec_int("latency", "Latency",
        "Fixed-lag decoding: each output frame is final and pushed once the speech this many ms after it has "
        "arrived. Used when upstream is live (LATENCY query) or when set; otherwise decoding is offline "
        "(max-segment)", kHmcmSynthMinLatencyMs, kHmcmSynthMaxLatencyMs, d.latencyMs, flags));
    add(PROP_FRAMES_IN, g_param_spec_uint64("frames-in", "Frames in", "Feature frames received (since READY→PAUSED)",
        0, G_MAXUINT64, 0, readOnly));
    add(PROP_FRAMES_OUT, g_param_spec_uint64("frames-out", "Frames out", "Parameter frames pushed (since READY→PAUSED)",
        0, G_MAXUINT64, 0, readOnly));

    gst_element_class_add_static_pad_template(element, &sink_template);
    gst_element_class_add_static_pad_template(element, &src_template);
    gst_element_class_set_static_metadata(element, "Speech-driven face synthesis", "Filter/Converter",
        "Turns speech features into the appearance parameters of a speaker model's speech-driven nodes "
        "(SAM, HMCM, nn or MLP; offline per utterance, or fixed-lag for live input)", "hierface project");
    gst_type_mark_as_plugin_api(GST_TYPE_HMCM_SYNTH_METHOD, GstPluginAPIFlags(0));
    gst_type_mark_as_plugin_api(GST_TYPE_HMCM_SYNTH_SEARCH, GstPluginAPIFlags(0));
    gst_type_mark_as_plugin_api(GST_TYPE_HMCM_SYNTH_POST_FILTER, GstPluginAPIFlags(0));
}
