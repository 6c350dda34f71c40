// Private state of the hmcmsynth element shared by gsthmcmsynth.cpp (GObject
// glue: properties, states, loading the model) and hmcmsynth_stream.cpp
// (caps checks, holding and decoding frames, pad functions). Not installed.
#pragma once

#include "gsthmcmsynth.h"

#include "hierface/audio/speech_pca.hpp"
#include "hierface/gst/features_caps.hpp"
#include "hierface/gst/model_element.hpp"
#include "hierface/speech2face/fixed_lag_decoder.hpp"
#include "hierface/speech2face/streaming_decoder.hpp"
#include "hierface/speech2face/synth_model.hpp"

#include <atomic>
#include <deque>
#include <memory>
#include <string>

GST_DEBUG_CATEGORY_EXTERN(hmcm_synth_debug);

// Enum property values; Default = the model's stored configuration.
enum class HmcmSynthMethod { Default = 0, Hmcm = 1, Sam = 2, Nn = 3, Mlp = 4 };
enum class HmcmSynthSearch { Default = 0, Thesis = 1, Viterbi = 2 };
enum class HmcmSynthPostFilter { Default = 0, On = 1, Off = 2 };
constexpr double kHmcmSynthModelJoinWeight = -1.0;  // join-weight: the model's
constexpr int kHmcmSynthModelBeam = 0;               // beam: the model's
// latency= (ms): the range a live face is useful in (below 60 ms the
// filters' own lags leave the speech no future; above 300 ms speech and
// face drift apart visibly), and the target as default.
constexpr int kHmcmSynthMinLatencyMs = 60, kHmcmSynthMaxLatencyMs = 300, kHmcmSynthDefaultLatencyMs = 150;

struct HmcmSynthSettings {
    std::string model;
    HmcmSynthMethod method = HmcmSynthMethod::Default;
    HmcmSynthSearch search = HmcmSynthSearch::Default;
    HmcmSynthPostFilter postFilter = HmcmSynthPostFilter::Default;
    double joinWeight = kHmcmSynthModelJoinWeight;
    int beam = kHmcmSynthModelBeam;
    int maxSegment = hf::speech2face::Synthesiser::kDefaultMaxSegmentFrames;
    int latencyMs = kHmcmSynthDefaultLatencyMs;
    bool latencySet = false;  // latency= given: fixed-lag even when upstream is not live
};

// One input frame's timing, kept until its output goes out.
struct HmcmSynthStamp {
    GstClockTime pts, duration;
};

struct HmcmSynthPrivate {
    hf::gst::LockedSettings<HmcmSynthSettings> settings;  // property values, read on READY→PAUSED
    // Sink and src caps and the latency for queries from any thread: set on
    // READY→PAUSED, cleared on PAUSED→READY; its own lock.
    hf::gst::PadAnswers answers;

    // Loaded on READY→PAUSED, freed on PAUSED→READY; used by the streaming
    // thread in between, so no lock (queries read `answers` instead).
    std::string modelId;
    std::shared_ptr<const hf::audio::SpeechModel> speech;  // shared with the process-wide cache
    std::shared_ptr<const hf::speech2face::SynthModel> synth;
    std::unique_ptr<hf::speech2face::Synthesiser> synthesiser;
    int rateNum = 50, rateDen = 1;  // the model's speech frame rate

    // Stream state (streaming thread).
    hf::gst::FeaturesFormat format;
    bool haveFormat = false;
    // Built at caps: a StreamingDecoder (offline), or a FixedLagDecoder
    // when upstream is live or latency= was set.
    std::unique_ptr<hf::speech2face::FrameDecoder> decoder;
    bool fixedLag = false;
    std::deque<HmcmSynthStamp> stamps;  // one per input frame not output yet
    GstSegment segment;
    bool discont = true;

    std::atomic<guint64> framesIn{0}, framesOut{0};  // read by the property getters
};

struct _GstHmcmSynth {
    GstElement parent;
    GstPad* sinkpad;
    GstPad* srcpad;
    HmcmSynthPrivate* priv;
};

// Whether the decoding is fixed-lag: latency= set, or upstream answers
// LATENCY live. Sets *lookahead (frames) and *added (what hmcmsynth adds to
// upstream's latency) from the settings and the model's frame rate.
bool hmcm_synth_fixed_lag(GstHmcmSynth* self, bool upstreamLive, int* lookahead, GstClockTime* added);

// Stream state back to "nothing received" (start, stop, FLUSH_STOP).
void hmcm_synth_reset_stream(HmcmSynthPrivate* p);

// Pad functions (hmcmsynth_stream.cpp).
GstFlowReturn hmcm_synth_chain(GstPad* pad, GstObject* parent, GstBuffer* buf);
gboolean hmcm_synth_sink_event(GstPad* pad, GstObject* parent, GstEvent* event);
gboolean hmcm_synth_sink_query(GstPad* pad, GstObject* parent, GstQuery* query);
gboolean hmcm_synth_src_query(GstPad* pad, GstObject* parent, GstQuery* query);
