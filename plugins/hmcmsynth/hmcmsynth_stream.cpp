// hmcmsynth's streaming side: the features caps checked against the model,
// frames handed to the StreamingDecoder with their timestamps kept, decoded
// rows pushed as parameter buffers, events and queries. Runs in the sink
// pad's streaming thread (queries: any thread).
#include "gsthmcmsynth-private.h"

#include "hierface/audio/feature_stream.hpp"

#include <vector>

#define GST_CAT_DEFAULT hmcm_synth_debug

namespace s2f = hf::speech2face;

void hmcm_synth_reset_stream(HmcmSynthPrivate* p)
{
    if (p->decoder) p->decoder->reset();
    p->stamps.clear();
    gst_segment_init(&p->segment, GST_FORMAT_TIME);
    p->discont = true;
}

// ---- caps ---------------------------------------------------------------

// Why `f` does not suit the model ("" when it does).
static std::string caps_mismatch(const HmcmSynthPrivate* p, const hf::gst::FeaturesFormat& f)
{
    const std::string cmn = hf::audio::cmnModeName(p->speech->cmnMode());
    if (f.kind == hf::gst::FeatureKind::Mfcc) {
        if (f.dims != p->speech->featureDims())
            return "The features have " + std::to_string(f.dims) + " values per frame, but the model's speech features "
                   "have " + std::to_string(p->speech->featureDims()) + ".";
        // Running CMN/CVN is the causal estimate of the utterance's: a model
        // trained on utterance normalisation takes it (live input).
        const bool running = cmn == "utterance" && f.cmn == "running";
        if (f.cmn != cmn && !running)
            return "The features were normalised with cmn=" + f.cmn + ", but the model's speech PCA expects cmn=" + cmn +
                   ".";
        std::string cvn = hf::audio::cvnModeName(p->speech->cvnMode());
        if (running && cvn == "utterance") cvn = "running";
        if (f.cvn != cvn)
            return "The features were normalised with cvn=" + f.cvn + ", but the model's speech PCA expects cvn=" + cvn +
                   ".";
    } else {
        if (f.dims != p->speech->modes())
            return "The speech-PCA features have " + std::to_string(f.dims) + " values per frame, but the model's "
                   "speech PCA has " + std::to_string(p->speech->modes()) + " modes.";
        if (f.modelId != p->modelId)
            return "The speech-PCA features belong to model id \"" + f.modelId + "\", but the model has id \"" +
                   p->modelId + "\".";
    }
    if (gint64(f.rateNum) * p->rateDen != gint64(p->rateNum) * f.rateDen)
        return "The features come at " + std::to_string(f.rateNum) + "/" + std::to_string(f.rateDen) +
               " frames per second, but the model's speech runs at " + std::to_string(p->rateNum) + "/" +
               std::to_string(p->rateDen) + ".";
    return {};
}

static GstFlowReturn drain(GstHmcmSynth* self);

bool hmcm_synth_fixed_lag(GstHmcmSynth* self, bool upstreamLive, int* lookahead, GstClockTime* added)
{
    HmcmSynthPrivate* p = self->priv;
    const HmcmSynthSettings s = p->settings.copy();
    const double fps = double(p->rateNum) / double(p->rateDen);
    *lookahead = s2f::lookaheadFrames(s.latencyMs, fps);
    *added = gst_util_uint64_scale(guint64(*lookahead), GST_SECOND * guint64(p->rateDen), guint64(p->rateNum));
    return s.latencySet || upstreamLive;
}

// Whether upstream answers LATENCY live (false when it does not answer).
static bool upstream_live(GstHmcmSynth* self)
{
    GstQuery* q = gst_query_new_latency();
    gboolean live = FALSE;
    if (gst_pad_peer_query(self->sinkpad, q)) gst_query_parse_latency(q, &live, nullptr, nullptr);
    gst_query_unref(q);
    return live;
}

static gboolean set_sink_caps(GstHmcmSynth* self, GstCaps* caps)
{
    HmcmSynthPrivate* p = self->priv;
    hf::gst::FeaturesFormat f;
    if (!hf::gst::parseFeaturesCaps(caps, f)) {
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("The feature caps are incomplete."), ("%" GST_PTR_FORMAT, caps));
        return FALSE;
    }
    const std::string why = caps_mismatch(p, f);
    if (!why.empty()) {
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("%s", why.c_str()), ("%" GST_PTR_FORMAT, caps));
        return FALSE;
    }
    if (p->haveFormat && f == p->format) return TRUE;
    if (p->haveFormat) drain(self);  // the old format's frames first
    p->format = f;
    p->haveFormat = true;
    const s2f::SpeechInput input =
        f.kind == hf::gst::FeatureKind::Mfcc ? s2f::SpeechInput::Features : s2f::SpeechInput::SpeechPca;
    int lookahead = 0;
    GstClockTime added = 0;
    p->fixedLag = hmcm_synth_fixed_lag(self, upstream_live(self), &lookahead, &added);
    try {
        if (p->fixedLag)
            p->decoder = std::make_unique<s2f::FixedLagDecoder>(*p->synthesiser, input, f.dims, lookahead);
        else
            p->decoder = std::make_unique<s2f::StreamingDecoder>(*p->synthesiser, input, f.dims);
    } catch (const std::exception& e) {
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("%s", e.what()), ("%" GST_PTR_FORMAT, caps));
        return FALSE;
    }
    GST_INFO_OBJECT(self, "%s decoding (lookahead %d frames)", p->fixedLag ? "fixed-lag" : "offline", lookahead);
    p->stamps.clear();
    GstCaps* out = p->answers.srcCaps();
    if (!out) return FALSE;
    GST_DEBUG_OBJECT(self, "features %" GST_PTR_FORMAT " -> %" GST_PTR_FORMAT, caps, out);
    const gboolean ok = gst_pad_push_event(self->srcpad, gst_event_new_caps(out));
    gst_caps_unref(out);
    return ok;
}

// ---- output -------------------------------------------------------------

// Pushes every decoded row, each with its input frame's timestamps.
static GstFlowReturn push_ready(GstHmcmSynth* self)
{
    HmcmSynthPrivate* p = self->priv;
    if (!p->decoder || p->decoder->ready() == 0) return GST_FLOW_OK;
    const Eigen::MatrixXd c = p->decoder->take();
    const bool gap = !p->decoder->anyValid();
    const gsize bytes = gsize(c.cols()) * sizeof(float);
    std::vector<float> row(size_t(c.cols()));
    GstFlowReturn ret = GST_FLOW_OK;
    for (Eigen::Index t = 0; t < c.rows(); ++t) {
        const HmcmSynthStamp stamp = p->stamps.front();
        p->stamps.pop_front();
        if (ret != GST_FLOW_OK) continue;  // downstream stopped: forget the rest
        for (Eigen::Index j = 0; j < c.cols(); ++j) row[size_t(j)] = float(c(t, j));
        GstBuffer* buf = gst_buffer_new_allocate(nullptr, bytes, nullptr);
        gst_buffer_fill(buf, 0, row.data(), bytes);
        GST_BUFFER_PTS(buf) = stamp.pts;
        GST_BUFFER_DURATION(buf) = stamp.duration;
        if (gap) GST_BUFFER_FLAG_SET(buf, GST_BUFFER_FLAG_GAP);
        if (p->discont) {
            GST_BUFFER_FLAG_SET(buf, GST_BUFFER_FLAG_DISCONT);
            p->discont = false;
        }
        ++p->framesOut;
        ret = gst_pad_push(self->srcpad, buf);
    }
    if (ret != GST_FLOW_OK) GST_DEBUG_OBJECT(self, "push: %s", gst_flow_get_name(ret));
    return ret;
}

// Decodes and pushes everything held (EOS, a new segment or stream, caps).
static GstFlowReturn drain(GstHmcmSynth* self)
{
    HmcmSynthPrivate* p = self->priv;
    if (!p->decoder || (p->decoder->held() == 0 && p->decoder->ready() == 0)) return GST_FLOW_OK;
    GST_DEBUG_OBJECT(self, "decoding the %d frames held", p->decoder->held());
    try {
        p->decoder->finish();
    } catch (const std::exception& e) {
        GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Decoding the speech failed: %s", e.what()), (nullptr));
        return GST_FLOW_ERROR;
    }
    const GstFlowReturn ret = push_ready(self);
    p->decoder->reset();
    p->stamps.clear();
    return ret;
}

// One input frame (nullptr values: GAP); pushes what the decoder finished.
static GstFlowReturn add_frame(GstHmcmSynth* self, const float* values, GstClockTime pts, GstClockTime duration)
{
    HmcmSynthPrivate* p = self->priv;
    ++p->framesIn;
    p->stamps.push_back({pts, duration});
    try {
        p->decoder->push(values);
    } catch (const std::exception& e) {
        GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Decoding the speech at %" GST_TIME_FORMAT " failed: %s",
                                                 GST_TIME_ARGS(pts), e.what()), (nullptr));
        return GST_FLOW_ERROR;
    }
    return push_ready(self);
}

// ---- pads ---------------------------------------------------------------

GstFlowReturn hmcm_synth_chain(GstPad*, GstObject* parent, GstBuffer* buf)
{
    auto* self = GST_HMCM_SYNTH(parent);
    HmcmSynthPrivate* p = self->priv;
    if (!p->haveFormat) {
        gst_buffer_unref(buf);
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("Features arrived before their caps were accepted."), (nullptr));
        return GST_FLOW_NOT_NEGOTIATED;
    }
    const gsize want = gsize(p->format.dims) * sizeof(float);
    if (gst_buffer_get_size(buf) != want) {
        GST_ELEMENT_ERROR(self, STREAM, FORMAT, ("A feature buffer has %zu bytes; the caps say %zu (%d floats).",
                                                 gst_buffer_get_size(buf), want, p->format.dims), (nullptr));
        gst_buffer_unref(buf);
        return GST_FLOW_ERROR;
    }
    GstClockTime duration = GST_BUFFER_DURATION(buf);
    if (!GST_CLOCK_TIME_IS_VALID(duration))
        duration = gst_util_uint64_scale(GST_SECOND, guint64(p->format.rateDen), guint64(p->format.rateNum));
    GstFlowReturn ret;
    if (GST_BUFFER_FLAG_IS_SET(buf, GST_BUFFER_FLAG_GAP)) {
        ret = add_frame(self, nullptr, GST_BUFFER_PTS(buf), duration);
    } else {
        GstMapInfo map;
        if (!gst_buffer_map(buf, &map, GST_MAP_READ)) {
            gst_buffer_unref(buf);
            GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Could not map a feature buffer."), (nullptr));
            return GST_FLOW_ERROR;
        }
        // Buffers from GStreamer's allocators are aligned for floats.
        ret = add_frame(self, reinterpret_cast<const float*>(map.data), GST_BUFFER_PTS(buf), duration);
        gst_buffer_unmap(buf, &map);
    }
    gst_buffer_unref(buf);
    return ret;
}

gboolean hmcm_synth_sink_event(GstPad* pad, GstObject* parent, GstEvent* event)
{
    auto* self = GST_HMCM_SYNTH(parent);
    HmcmSynthPrivate* p = self->priv;
    switch (GST_EVENT_TYPE(event)) {
    case GST_EVENT_CAPS: {
        GstCaps* caps;
        gst_event_parse_caps(event, &caps);
        const gboolean ok = set_sink_caps(self, caps);
        gst_event_unref(event);
        return ok;
    }
    case GST_EVENT_SEGMENT: {
        GstSegment seg;
        if (!hf::gst::timeSegment(GST_ELEMENT(self), event, "hmcmsynth needs features", seg)) {
            gst_event_unref(event);
            return FALSE;
        }
        drain(self);  // the held frames belong to the old segment
        p->segment = seg;
        p->discont = true;
        break;  // forwarded as it is: output frames keep the input times
    }
    case GST_EVENT_STREAM_START:
        drain(self);
        p->discont = true;
        break;
    case GST_EVENT_GAP: {
        // Gap frames for the interval, so the output keeps one frame per 20 ms.
        GstClockTime ts, duration;
        gst_event_parse_gap(event, &ts, &duration);
        gst_event_unref(event);
        if (!p->haveFormat || !GST_CLOCK_TIME_IS_VALID(ts) || !GST_CLOCK_TIME_IS_VALID(duration)) return TRUE;
        const GstClockTime frame = gst_util_uint64_scale(GST_SECOND, guint64(p->format.rateDen), guint64(p->format.rateNum));
        for (GstClockTime t = ts; t < ts + duration; t += frame)
            if (add_frame(self, nullptr, t, frame) != GST_FLOW_OK) break;
        return TRUE;
    }
    case GST_EVENT_EOS:
        drain(self);
        GST_INFO_OBJECT(self, "EOS after %" G_GUINT64_FORMAT " frames in, %" G_GUINT64_FORMAT " out", p->framesIn.load(),
                        p->framesOut.load());
        break;
    case GST_EVENT_FLUSH_STOP:
        hmcm_synth_reset_stream(p);  // held frames are dropped
        break;
    default:
        break;
    }
    return gst_pad_event_default(pad, parent, event);
}

// The features the model takes; ACCEPT_CAPS answers the template, so a
// CAPS event that does not suit the model is named by set_sink_caps.
gboolean hmcm_synth_sink_query(GstPad* pad, GstObject* parent, GstQuery* query)
{
    return hf::gst::answerFilterSinkQuery(pad, parent, query, GST_HMCM_SYNTH(parent)->priv->answers);
}

gboolean hmcm_synth_src_query(GstPad* pad, GstObject* parent, GstQuery* query)
{
    auto* self = GST_HMCM_SYNTH(parent);
    HmcmSynthPrivate* p = self->priv;
    if (GST_QUERY_TYPE(query) == GST_QUERY_LATENCY) {
        // Fixed-lag (upstream live, or latency= set): the lookahead, bounded.
        // Offline: the answer stored at start (the longest hold; before the
        // model, max-segment frames at the usual 50 Hz), never bounded.
        if (!gst_pad_peer_query(self->sinkpad, query)) return FALSE;
        gboolean live;
        GstClockTime min, max;
        gst_query_parse_latency(query, &live, &min, &max);
        hf::gst::Latency ours;
        ours.unbounded = true;
        int lookahead = 0;
        GstClockTime added = 0;
        if (hmcm_synth_fixed_lag(self, live, &lookahead, &added)) {
            ours = {added, added, false};
        } else if (!p->answers.latency(ours)) {
            const int frames = p->settings.with([](const HmcmSynthSettings& s) { return s.maxSegment; });
            ours.min = gst_util_uint64_scale(guint64(frames), GST_SECOND, 50);
        }
        min += ours.min;
        max = ours.unbounded ? GST_CLOCK_TIME_NONE : GST_CLOCK_TIME_IS_VALID(max) ? max + ours.max : max;
        gst_query_set_latency(query, live, min, max);
        GST_DEBUG_OBJECT(self, "latency: live %d, min %" GST_TIME_FORMAT ", max %" GST_TIME_FORMAT, live,
                         GST_TIME_ARGS(min), GST_TIME_ARGS(max));
        return TRUE;
    }
    hf::gst::Latency before;
    before.unbounded = true;
    return hf::gst::answerFilterSrcQuery(pad, parent, query, p->answers, self->sinkpad, before);
}
