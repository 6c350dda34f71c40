/**
 * SECTION:element-mfcc
 * @title: mfcc
 *
 * Computes speech features of mono F32 audio, one 20 ms frame per output
 * buffer (`application/x-hierface-features`, see features_caps.hpp): MFCC
 * (hf::audio::Mfcc; optional Δ/ΔΔ) followed by cepstral mean normalisation
 * and variance normalisation (`cvn`; auto, the default, takes the CMN's
 * kind, as in the models `hierface build` makes; the caps then say
 * cvn=...), or, with `model`, the speech-PCA coefficients of that model
 * (kind=speech-pca, model-id from the file; the model's own MFCC, CMN and
 * CVN settings then replace the element's).
 *
 * 16 kHz is the default analysis rate and what speech models expect; other
 * rates (8–96 kHz) are analysed at their own rate with the same 20 ms
 * window (a model restricts the input to its own rate). Input buffers may
 * have any size: a GstAdapter cuts the windows. Frame k of a run has PTS =
 * (first buffer PTS, else segment start) + k × hop and lasts one hop; a run
 * ends at EOS, where the last partial window is zero-padded (⌈samples/hop⌉
 * frames), and at a DISCONT buffer, where held frames are sent and the
 * partial window is dropped. FLUSH_STOP drops everything held. Input
 * NaN/Inf posts one warning per stream and the affected frames carry the
 * GAP flag. Δ delays output by 2 frames (ΔΔ: 4), reported in the latency.
 *
 * cmn=utterance (the default, as for offline training) holds every frame
 * until EOS: behind a tee, give the other branch an unbounded queue
 * (max-size-buffers=0 max-size-bytes=0 max-size-time=0) or the pipeline
 * deadlocks. Use cmn=running for live input.
 *
 * Properties are applied when caps are set; `model` is loaded on
 * READY→PAUSED (a missing or unreadable file is a RESOURCE error).
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 clipsrc location=bbaf2n.mpg name=c c.audio ! audioconvert ! audioresample ! audio/x-raw,rate=16000,channels=1 ! mfcc ! fakesink dump=true c.video ! fakesink
 * gst-launch-1.0 autoaudiosrc ! audioconvert ! audioresample ! audio/x-raw,format=F32LE,rate=16000,channels=1 ! mfcc cmn=running deltas=true ! fakesink
 * gst-launch-1.0 filesrc location=speech.wav ! wavparse ! audioconvert ! audioresample ! mfcc model=speaker.hface ! fakesink
 * ]|
 */
#include "gstmfcc-private.h"
#include "hierface/core/error.hpp"
#include "hierface/gst/features_caps.hpp"

#include <gst/audio/audio.h>
#include <gst/base/gstadapter.h>

#include <mutex>
#include <string>

GST_DEBUG_CATEGORY(mfcc_debug);
#define GST_CAT_DEFAULT mfcc_debug

namespace {

using hf::audio::CmnMode;
using hf::audio::CvnMode;
const Settings kDefaults;  // the property defaults (gstmfcc-private.h)

enum {
    PROP_0, PROP_N_FILTERS, PROP_N_CEPS, PROP_LOW_FREQ, PROP_HIGH_FREQ, PROP_PRE_EMPHASIS,
    PROP_DELTAS, PROP_DELTA_DELTAS, PROP_CMN, PROP_CMN_WINDOW, PROP_CVN, PROP_MODEL
};

GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS,
    GST_STATIC_CAPS("audio/x-raw, format = (string) " GST_AUDIO_NE(F32) ", channels = (int) 1, "
                    "rate = (int) [ 8000, 96000 ], layout = (string) interleaved"));
GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS(HF_FEATURES_CAPS_TEMPLATE));

}  // namespace

G_DEFINE_TYPE(GstMfcc, gst_mfcc, GST_TYPE_ELEMENT);
GST_ELEMENT_REGISTER_DEFINE(mfcc, "mfcc", GST_RANK_NONE, GST_TYPE_MFCC);

GType gst_mfcc_cmn_get_type(void)
{
    static gsize type = 0;
    static const GEnumValue values[] = {
        {int(CmnMode::None), "No normalisation", "none"},
        {int(CmnMode::Utterance), "Subtract the mean of the whole stream (holds all frames until EOS)", "utterance"},
        {int(CmnMode::Running), "Subtract the mean of the last cmn-window frames (live)", "running"},
        {0, nullptr, nullptr}};
    if (g_once_init_enter(&type)) g_once_init_leave(&type, g_enum_register_static("GstMfccCmn", values));
    return type;
}

GType gst_mfcc_cvn_get_type(void)
{
    static gsize type = 0;
    static const GEnumValue values[] = {
        {int(CvnMode::None), "No variance normalisation", "none"},
        {int(CvnMode::Utterance), "Divide by the s.d. of the whole stream (with cmn=utterance)", "utterance"},
        {int(CvnMode::Running), "Divide by the s.d. of the last cmn-window speech frames (with cmn=running)", "running"},
        {kCvnAuto, "The kind of the cmn: utterance with cmn=utterance, running with cmn=running, none with cmn=none",
         "auto"},
        {0, nullptr, nullptr}};
    if (g_once_init_enter(&type)) g_once_init_leave(&type, g_enum_register_static("GstMfccCvn", values));
    return type;
}

static GstFlowReturn gst_mfcc_chain(GstPad*, GstObject* parent, GstBuffer* buf)
{
    auto* self = GST_MFCC(parent);
    MfccPrivate* p = self->priv;
    if (!p->stream) {
        gst_buffer_unref(buf);
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, (nullptr), ("audio arrived before caps"));
        return GST_FLOW_NOT_NEGOTIATED;
    }
    GstFlowReturn ret = GST_FLOW_OK;
    if (GST_BUFFER_IS_DISCONT(buf) && p->samples > 0) {
        gst_adapter_clear(p->adapter);  // the partial window is not padded
        p->samples = guint64(p->windows) * guint64(p->stream->frameShift());
        ret = gst_mfcc_end_run(self);
    }
    if (p->samples == 0)
        p->base = GST_BUFFER_PTS_IS_VALID(buf) ? GST_BUFFER_PTS(buf) : p->segment.start;
    p->samples += gst_buffer_get_size(buf) / sizeof(float);
    gst_adapter_push(p->adapter, buf);
    const GstFlowReturn r = gst_mfcc_process(self, false);
    return ret != GST_FLOW_OK ? ret : r;
}

static gboolean set_caps(GstMfcc* self, GstCaps* caps)
{
    MfccPrivate* p = self->priv;
    GstAudioInfo info;
    if (!gst_audio_info_from_caps(&info, caps)) return FALSE;  // cannot happen within the template
    const int rate = GST_AUDIO_INFO_RATE(&info);
    if (p->stream && p->samples > 0) gst_mfcc_end_run(self);  // a rate change ends the run
    Settings s;
    {
        std::lock_guard<std::mutex> g(p->lock);
        s = p->settings;
    }
    const auto& model = p->model.model;
    if (model && model->mfccOptions().sampleRate != rate) {
        GST_ELEMENT_ERROR(self, STREAM, FORMAT, ("The speech model \"%s\" expects %d Hz audio, not %d Hz.",
            s.model.c_str(), model->mfccOptions().sampleRate, rate), (nullptr));
        return FALSE;
    }
    try {
        s.mfcc.sampleRate = rate;
        p->stream = model ? std::make_unique<hf::audio::FeatureStream>(model)
                          : std::make_unique<hf::audio::FeatureStream>(
                                s.mfcc, s.cmn, s.cmnWindow, s.cvn == kCvnAuto ? hf::audio::cvnLike(s.cmn) : CvnMode(s.cvn));
    } catch (const std::exception& e) {
        GST_ELEMENT_ERROR(self, LIBRARY, SETTINGS, ("Invalid mfcc settings: %s", e.what()), (nullptr));
        return FALSE;
    }
    p->rate = rate;
    gst_mfcc_reset_run(p);
    // The analysis window and the Δ lookahead; utterance CMN holds the stream.
    const guint64 samples = guint64(p->stream->frameLength()) +
                            guint64(p->stream->lookahead()) * guint64(p->stream->frameShift());
    const GstClockTime ours = gst_util_uint64_scale(samples, GST_SECOND, rate);
    p->answers.setLatency({ours, ours, p->stream->cmn() == CmnMode::Utterance});
    hf::gst::FeaturesFormat fmt;
    fmt.kind = model ? hf::gst::FeatureKind::SpeechPca : hf::gst::FeatureKind::Mfcc;
    fmt.dims = p->stream->dims();
    p->stream->frameRate(fmt.rateNum, fmt.rateDen);
    fmt.cmn = hf::audio::cmnModeName(p->stream->cmn());
    fmt.cvn = hf::audio::cvnModeName(p->stream->cvn());
    if (model) fmt.modelId = p->model.modelId;
    GstCaps* out = hf::gst::makeFeaturesCaps(fmt);
    GST_DEBUG_OBJECT(self, "output caps %" GST_PTR_FORMAT, out);
    const gboolean ok = gst_pad_push_event(self->srcpad, gst_event_new_caps(out));
    gst_caps_unref(out);
    return ok;
}

static gboolean gst_mfcc_sink_event(GstPad* pad, GstObject* parent, GstEvent* event)
{
    auto* self = GST_MFCC(parent);
    MfccPrivate* p = self->priv;
    switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_CAPS: {
        GstCaps* caps;
        gst_event_parse_caps(event, &caps);
        const gboolean ok = set_caps(self, caps);
        gst_event_unref(event);
        return ok;
    }
    case GST_EVENT_SEGMENT: {
        gst_event_copy_segment(event, &p->segment);
        if (p->segment.format != GST_FORMAT_TIME) gst_segment_init(&p->segment, GST_FORMAT_TIME);
        GstEvent* seg = gst_event_new_segment(&p->segment);
        gst_event_set_seqnum(seg, gst_event_get_seqnum(event));
        gst_event_unref(event);
        return gst_pad_push_event(self->srcpad, seg);
    }
    case GST_EVENT_EOS:
        gst_mfcc_end_run(self);
        break;
    case GST_EVENT_FLUSH_STOP:
        gst_mfcc_reset_run(p);
        gst_segment_init(&p->segment, GST_FORMAT_TIME);
        p->warnedNonFinite = false;
        break;
    default:
        break;
    }
    return gst_pad_event_default(pad, parent, event);
}

// The audio the sink pad takes: the template, at the model's rate when a
// model is loaded (it fixes the analysis rate).
static GstCaps* sink_caps(GstMfcc* self, GstPad* pad)
{
    GstCaps* caps = self->priv->answers.sinkCaps();
    return caps ? caps : gst_pad_get_pad_template_caps(pad);
}

// Why fixed `caps` lie outside `allowed` (one structure): the media type or
// the first field that is missing or out of range; "" when they do not.
static std::string refusal(const GstCaps* caps, const GstCaps* allowed)
{
    const GstStructure* s = gst_caps_get_structure(caps, 0);
    const GstStructure* a = gst_caps_get_structure(allowed, 0);
    if (!gst_structure_has_name(s, gst_structure_get_name(a)))
        return std::string(gst_structure_get_name(s)) + " is not " + gst_structure_get_name(a);
    for (int i = 0; i < gst_structure_n_fields(a); ++i) {
        const char* field = gst_structure_nth_field_name(a, guint(i));
        const GValue* want = gst_structure_get_value(a, field);
        const GValue* have = gst_structure_get_value(s, field);
        if (!have) return std::string("the field ") + field + " is missing";
        if (gst_value_intersect(nullptr, have, want)) continue;  // `have` is fixed: it lies inside `want`
        gchar* h = gst_value_serialize(have);
        gchar* w = gst_value_serialize(want);
        const std::string why = std::string(field) + "=" + (h ? h : "?") + " is outside " + (w ? w : "?");
        g_free(h);
        g_free(w);
        return why;
    }
    return {};
}

static gboolean gst_mfcc_sink_query(GstPad* pad, GstObject* parent, GstQuery* query)
{
    auto* self = GST_MFCC(parent);
    if (GST_QUERY_TYPE(query) == GST_QUERY_CAPS) return hf::gst::answerSinkCapsQuery(query, pad, self->priv->answers);
    if (GST_QUERY_TYPE(query) == GST_QUERY_ALLOCATION) return FALSE;  // our output is not audio
    const gboolean ok = gst_pad_query_default(pad, parent, query);
    if (GST_QUERY_TYPE(query) == GST_QUERY_ACCEPT_CAPS) {
        // The default answer stands; a refusal also says why, once per caps
        // (the core drops a refused CAPS event without telling us).
        gboolean accepted = TRUE;
        gst_query_parse_accept_caps_result(query, &accepted);
        GstCaps* caps = nullptr;
        gst_query_parse_accept_caps(query, &caps);
        if (!accepted && caps && gst_caps_is_fixed(caps)) {
            GstCaps* allowed = sink_caps(self, pad);
            const std::string why = refusal(caps, allowed);
            gst_caps_unref(allowed);
            gchar* text = gst_caps_to_string(caps);
            bool first;
            {
                std::lock_guard<std::mutex> g(self->priv->lock);
                first = self->priv->lastRefusedCaps != text;
                self->priv->lastRefusedCaps = text;
            }
            if (first)
                GST_ELEMENT_WARNING(self, CORE, NEGOTIATION, ("mfcc refuses the caps %s: %s.", text, why.c_str()),
                                    ("mfcc takes mono F32 interleaved audio at 8000-96000 Hz, at the model's rate "
                                     "when model is set"));
            g_free(text);
        }
    }
    return ok;
}

static gboolean gst_mfcc_src_query(GstPad* pad, GstObject* parent, GstQuery* query)
{
    auto* self = GST_MFCC(parent);
    MfccPrivate* p = self->priv;
    if (GST_QUERY_TYPE(query) == GST_QUERY_CAPS) return hf::gst::answerSrcCapsQuery(query, pad, p->answers);
    if (GST_QUERY_TYPE(query) == GST_QUERY_LATENCY) {
        hf::gst::Latency ours;  // nothing before caps
        p->answers.latency(ours);
        return hf::gst::answerLatencyQuery(query, self->sinkpad, ours);
    }
    return gst_pad_query_default(pad, parent, query);
}

static gboolean load_model(GstMfcc* self)
{
    MfccPrivate* p = self->priv;
    std::string path;
    {
        std::lock_guard<std::mutex> g(p->lock);
        path = p->settings.model;
    }
    p->model = {};
    if (path.empty()) return TRUE;
    try {
        p->model = hf::gst::sharedSpeechModel(GST_OBJECT(self), path);
    } catch (const hf::IoError& e) {
        GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("Could not open the speech model \"%s\".", path.c_str()),
            ("%s", e.what()));
        return FALSE;
    } catch (const std::exception& e) {
        GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ, ("Could not read the speech model \"%s\".", path.c_str()),
            ("%s", e.what()));
        return FALSE;
    }
    GstCaps* caps = gst_pad_get_pad_template_caps(self->sinkpad);
    caps = gst_caps_make_writable(caps);
    gst_caps_set_simple(caps, "rate", G_TYPE_INT, p->model.model->mfccOptions().sampleRate, nullptr);
    p->answers.setSinkCaps(caps);
    gst_caps_unref(caps);
    GST_INFO_OBJECT(self, "speech model %s: %d modes", path.c_str(), p->model.model->modes());
    return TRUE;
}

static GstStateChangeReturn gst_mfcc_change_state(GstElement* element, GstStateChange transition)
{
    auto* self = GST_MFCC(element);
    MfccPrivate* p = self->priv;
    const auto start = [self, p] {
        if (!load_model(self)) return false;
        gst_segment_init(&p->segment, GST_FORMAT_TIME);
        p->warnedNonFinite = false;
        return true;
    };
    const auto stop = [p] {
        p->answers.clear();
        gst_mfcc_reset_run(p);
        p->stream.reset();
        p->model = {};
    };
    return hf::gst::changeModelState(element, transition, GST_ELEMENT_CLASS(gst_mfcc_parent_class), start, stop);
}

static void gst_mfcc_set_property(GObject* object, guint id, const GValue* v, GParamSpec* pspec)
{
    MfccPrivate* p = GST_MFCC(object)->priv;
    std::lock_guard<std::mutex> g(p->lock);
    Settings& s = p->settings;
    switch (id) {
    case PROP_N_FILTERS: s.mfcc.numFilters = g_value_get_int(v); break;
    case PROP_N_CEPS: s.mfcc.numCeps = g_value_get_int(v); break;
    case PROP_LOW_FREQ: s.mfcc.lowFreq = g_value_get_double(v); break;
    case PROP_HIGH_FREQ: s.mfcc.highFreq = g_value_get_double(v); break;
    case PROP_PRE_EMPHASIS: s.mfcc.preEmphasis = g_value_get_double(v); break;
    case PROP_DELTAS: s.mfcc.deltas = g_value_get_boolean(v); break;
    case PROP_DELTA_DELTAS: s.mfcc.deltaDeltas = g_value_get_boolean(v); break;
    case PROP_CMN: s.cmn = CmnMode(g_value_get_enum(v)); break;
    case PROP_CMN_WINDOW: s.cmnWindow = g_value_get_int(v); break;
    case PROP_CVN: s.cvn = g_value_get_enum(v); break;
    case PROP_MODEL: s.model = g_value_get_string(v) ? g_value_get_string(v) : ""; break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
    }
}

static void gst_mfcc_get_property(GObject* object, guint id, GValue* v, GParamSpec* pspec)
{
    MfccPrivate* p = GST_MFCC(object)->priv;
    std::lock_guard<std::mutex> g(p->lock);
    const Settings& s = p->settings;
    switch (id) {
    case PROP_N_FILTERS: g_value_set_int(v, s.mfcc.numFilters); break;
    case PROP_N_CEPS: g_value_set_int(v, s.mfcc.numCeps); break;
    case PROP_LOW_FREQ: g_value_set_double(v, s.mfcc.lowFreq); break;
    case PROP_HIGH_FREQ: g_value_set_double(v, s.mfcc.highFreq); break;
    case PROP_PRE_EMPHASIS: g_value_set_double(v, s.mfcc.preEmphasis); break;
    case PROP_DELTAS: g_value_set_boolean(v, s.mfcc.deltas); break;
    case PROP_DELTA_DELTAS: g_value_set_boolean(v, s.mfcc.deltaDeltas); break;
    case PROP_CMN: g_value_set_enum(v, int(s.cmn)); break;
    case PROP_CMN_WINDOW: g_value_set_int(v, s.cmnWindow); break;
    case PROP_CVN: g_value_set_enum(v, s.cvn); break;
    case PROP_MODEL: g_value_set_string(v, s.model.empty() ? nullptr : s.model.c_str()); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
    }
}

static void gst_mfcc_finalize(GObject* object)
{
    auto* self = GST_MFCC(object);
    g_object_unref(self->priv->adapter);
    delete self->priv;
    G_OBJECT_CLASS(gst_mfcc_parent_class)->finalize(object);
}

static void gst_mfcc_init(GstMfcc* self)
{
    self->priv = new MfccPrivate();
    self->priv->adapter = gst_adapter_new();
    gst_segment_init(&self->priv->segment, GST_FORMAT_TIME);
    // ACCEPT_CAPS follows the CAPS query: a refusal (the model's rate) is
    // named by the warning of gst_mfcc_sink_query.
    hf::gst::addFilterPads(GST_ELEMENT(self), &sink_template, &src_template, {GST_DEBUG_FUNCPTR(gst_mfcc_chain),
                           GST_DEBUG_FUNCPTR(gst_mfcc_sink_event), GST_DEBUG_FUNCPTR(gst_mfcc_sink_query),
                           GST_DEBUG_FUNCPTR(gst_mfcc_src_query)}, false, &self->sinkpad, &self->srcpad);
}

static void gst_mfcc_class_init(GstMfccClass* klass)
{
    GST_DEBUG_CATEGORY_INIT(mfcc_debug, "mfcc", 0, "hierface speech features");
    auto* gc = G_OBJECT_CLASS(klass);
    gc->set_property = gst_mfcc_set_property;
    gc->get_property = gst_mfcc_get_property;
    gc->finalize = gst_mfcc_finalize;
    const auto flags = GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY);
    const auto add = [gc](guint id, GParamSpec* spec) { g_object_class_install_property(gc, id, spec); };
    add(PROP_N_FILTERS, g_param_spec_int("n-filters", "Mel filters", "Number of triangular mel filters", 1, 256,
        kDefaults.mfcc.numFilters, flags));
    add(PROP_N_CEPS, g_param_spec_int("n-ceps", "Cepstra", "Cepstra kept per frame, c0 included (<= n-filters)",
        1, 256, kDefaults.mfcc.numCeps, flags));
    add(PROP_LOW_FREQ, g_param_spec_double("low-freq", "Low frequency", "Lowest mel filter edge in Hz",
        0.0, 48000.0, kDefaults.mfcc.lowFreq, flags));
    add(PROP_HIGH_FREQ, g_param_spec_double("high-freq", "High frequency",
        "Highest mel filter edge in Hz (0 = Nyquist)", 0.0, 48000.0, kDefaults.mfcc.highFreq, flags));
    add(PROP_PRE_EMPHASIS, g_param_spec_double("pre-emphasis", "Pre-emphasis",
        "Pre-emphasis coefficient k of y[n] = x[n] - k x[n-1] (0 = off)", 0.0, 1.0, kDefaults.mfcc.preEmphasis, flags));
    add(PROP_DELTAS, g_param_spec_boolean("deltas", "Deltas",
        "Append deltas (regression over +-2 frames; delays output by 2 frames)", kDefaults.mfcc.deltas, flags));
    add(PROP_DELTA_DELTAS, g_param_spec_boolean("delta-deltas", "Delta-deltas",
        "Also append delta-deltas (needs deltas; delays output by 4 frames)", kDefaults.mfcc.deltaDeltas, flags));
    add(PROP_CMN, g_param_spec_enum("cmn", "CMN", "Cepstral mean normalisation (utterance holds all frames until EOS)",
        GST_TYPE_MFCC_CMN, int(kDefaults.cmn), flags));
    add(PROP_CMN_WINDOW, g_param_spec_int("cmn-window", "CMN window", "Frames averaged by cmn=running (and cvn=running)",
        1, G_MAXINT, kDefaults.cmnWindow, flags));
    add(PROP_CVN, g_param_spec_enum("cvn", "CVN",
        "Cepstral variance normalisation per coefficient after the CMN (none, or the cmn's kind; auto: the cmn's "
        "kind, as in the models hierface build makes)", GST_TYPE_MFCC_CVN, kDefaults.cvn, flags));
    add(PROP_MODEL, g_param_spec_string("model", "Speech model",
        "Path of a .hface model: output its speech-PCA coefficients (kind=speech-pca) computed with the model's "
        "MFCC, CMN and CVN settings, which replace the properties above", nullptr, flags));

    auto* ec = GST_ELEMENT_CLASS(klass);
    ec->change_state = GST_DEBUG_FUNCPTR(gst_mfcc_change_state);
    gst_element_class_add_static_pad_template(ec, &sink_template);
    gst_element_class_add_static_pad_template(ec, &src_template);
    gst_element_class_set_static_metadata(ec, "hierface speech features", "Filter/Analyzer/Audio",
        "Computes 50 Hz MFCC or speech-PCA features of mono audio", "hierface project");
    gst_type_mark_as_plugin_api(GST_TYPE_MFCC_CMN, GstPluginAPIFlags(0));
    gst_type_mark_as_plugin_api(GST_TYPE_MFCC_CVN, GstPluginAPIFlags(0));
}
