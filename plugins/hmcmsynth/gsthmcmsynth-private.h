// Private state of the hmcmsynth element shared by gsthmcmsynth.cpp (GObject
// glue: properties, states, loading the model) and hmcmsynth_stream.cpp
// (caps checks, holding and decoding frames, pad functions). Not installed.
#pragma once

#include "gsthmcmsynth.h"

#include "hierface/audio/speech_pca.hpp"
#include "hierface/gst/features_caps.hpp"
#include "hierface/gst/model_element.hpp"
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

struct HmcmSynthSettings {
    std::string model;
    HmcmSynthMethod method = HmcmSynthMethod::Default;
    HmcmSynthSearch search = HmcmSynthSearch::Default;
    HmcmSynthPostFilter postFilter = HmcmSynthPostFilter::Default;
    double joinWeight = kHmcmSynthModelJoinWeight;
    int beam = kHmcmSynthModelBeam;
    int maxSegment = hf::speech2face::Synthesiser::kDefaultMaxSegmentFrames;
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
    std::unique_ptr<hf::speech2face::StreamingDecoder> decoder;  // built at caps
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

// Stream state back to "nothing received" (start, stop, FLUSH_STOP).
void hmcm_synth_reset_stream(HmcmSynthPrivate* p);

// Pad functions (hmcmsynth_stream.cpp).
GstFlowReturn hmcm_synth_chain(GstPad* pad, GstObject* parent, GstBuffer* buf);
gboolean hmcm_synth_sink_event(GstPad* pad, GstObject* parent, GstEvent* event);
gboolean hmcm_synth_sink_query(GstPad* pad, GstObject* parent, GstQuery* query);
gboolean hmcm_synth_src_query(GstPad* pad, GstObject* parent, GstQuery* query);
