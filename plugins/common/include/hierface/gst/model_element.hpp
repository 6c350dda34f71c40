// The skeleton shared by the elements that load a model file (hmcmsynth,
// hierrecon, mfcc with model=, keyframesrc; landmarktrack's models are
// shared in lib/track): settings under a lock, the model loaded on
// READY→PAUSED and released on PAUSED→READY, models shared through one
// process-wide cache (hf::ModelCache: canonical path, size and modification
// time), and what the pads answer from any thread (sink and src caps,
// latency) kept under a lock of its own, set when the model is loaded and
// cleared when it is released.
//
// Base classes. keyframesrc (GstBaseSrc) and landmarktrack (GstVideoFilter)
// use GStreamer base classes; their start()/stop() are the load/release.
// hmcmsynth, hierrecon and mfcc stay GstElements with their own pads:
// - hmcmsynth holds a whole utterance and pushes most of its output when it
//   drains (EOS, a new SEGMENT or STREAM_START, a caps change), and turns GAP
//   events into frames; with GstBaseTransform's submit_input_buffer /
//   generate_output those pushes would still go around the base class from
//   sink_event, its QoS would have to be disabled (late frames must not be
//   dropped), and its output caps come from the model, not from the input.
// - hierrecon makes video at a rate downstream picks and renegotiates on
//   RECONFIGURE; its frames are due by time, not per input buffer.
// - mfcc fits submit_input_buffer / generate_output (webrtcdsp's framing,
//   an adapter cut into 20 ms windows, the tail padded at EOS) and is the
//   first to convert; it is not converted yet (issue 18 keeps behaviour;
//   its timestamps, DISCONT runs and accept-caps warning need their own
//   step with the tests).
#pragma once

#include "hierface/audio/feature_stream.hpp"
#include "hierface/core/model_cache.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/speech2face/synth_model.hpp"

#include <gst/gst.h>

#include <functional>
#include <memory>
#include <mutex>
#include <string>

namespace hf::gst {

// An element's property values under a lock: the property functions write
// them, READY→PAUSED reads a copy.
template <class S>
class LockedSettings {
public:
    S copy() const
    {
        std::lock_guard<std::mutex> g(lock_);
        return s_;
    }
    // Calls f(settings) under the lock and returns its result.
    template <class F>
    auto with(F&& f) -> decltype(f(std::declval<S&>()))
    {
        std::lock_guard<std::mutex> g(lock_);
        return f(s_);
    }

private:
    mutable std::mutex lock_;  // guards s_
    S s_;
};

// What an element adds to the latency upstream reports.
struct Latency {
    GstClockTime min = 0;
    GstClockTime max = 0;       // added to upstream's maximum when that is bounded
    bool unbounded = false;     // true: no maximum (the element may hold a whole stream)
};

// What the pads answer from any thread while the model is loaded.
class PadAnswers {
public:
    PadAnswers() = default;
    PadAnswers(const PadAnswers&) = delete;
    PadAnswers& operator=(const PadAnswers&) = delete;
    ~PadAnswers() { clear(); }

    // The caps are referenced (nullptr: none); replace earlier ones.
    void setSinkCaps(GstCaps* caps);
    void setSrcCaps(GstCaps* caps);
    void setLatency(const Latency& latency);
    // Back to nothing (PAUSED→READY, finalize).
    void clear();

    GstCaps* sinkCaps() const;  // a new reference, or nullptr
    GstCaps* srcCaps() const;   // a new reference, or nullptr
    bool latency(Latency& out) const;  // false: none set

private:
    mutable std::mutex lock_;  // guards every field below
    GstCaps* sink_ = nullptr;
    GstCaps* src_ = nullptr;
    Latency latency_;
    bool haveLatency_ = false;
};

// The change_state of a model element: `load` (posts its own ERROR and
// returns false on failure) before the parent's READY→PAUSED, `release`
// after the parent's PAUSED→READY.
GstStateChangeReturn changeModelState(GstElement* element, GstStateChange transition, GstElementClass* parentClass,
                                      const std::function<bool()>& load, const std::function<void()>& release);

// The pad functions of a one-in, one-out element with hand-made pads.
struct FilterPadFunctions {
    GstPadChainFunction chain;
    GstPadEventFunction sinkEvent;
    GstPadQueryFunction sinkQuery;
    GstPadQueryFunction srcQuery;
};
// Adds an always sink pad and an always src pad (fixed caps: the element
// decides them) from the templates, with `f`; stores them in *sink, *src.
// `acceptTemplate`: the sink pad accepts caps by its template (ACCEPT_CAPS),
// so a CAPS event within the template reaches the element, which names a
// mismatch with its model, while its CAPS query (answerSinkCapsQuery)
// answers what the model takes; else ACCEPT_CAPS follows the CAPS query.
void addFilterPads(GstElement* element, GstStaticPadTemplate* sinkTemplate, GstStaticPadTemplate* srcTemplate,
                   const FilterPadFunctions& f, bool acceptTemplate, GstPad** sink, GstPad** src);

// Runs `load`; an hf::IoError it throws posts a RESOURCE `ioCode` ERROR,
// any other exception a RESOURCE `otherCode` ERROR, both with the
// exception's sentence as the message and `detail` as the debug text.
// Returns false when it threw.
bool loadOrPost(GstElement* element, const std::function<void()>& load, GstResourceError ioCode,
                GstResourceError otherCode, const std::string& detail);

// The CAPS query of a sink pad: what the element accepts now (`answers`'
// sink caps, else the pad template) intersected with the query's filter.
// An empty answer to a filter within the template is logged with the caps
// the element takes, so the refusal is named in the debug log.
gboolean answerSinkCapsQuery(GstQuery* query, GstPad* pad, const PadAnswers& answers);
// The CAPS query of a source pad whose caps the element decides: the pad's
// current caps, else `answers`' src caps, else the template.
gboolean answerSrcCapsQuery(GstQuery* query, GstPad* pad, const PadAnswers& answers);
// The LATENCY query of a src pad: upstream's answer (through `sinkpad`)
// plus `ours`. Returns false when upstream does not answer.
gboolean answerLatencyQuery(GstQuery* query, GstPad* sinkpad, const Latency& ours);

// The segment of a SEGMENT event. A segment in another format than TIME
// posts a STREAM FORMAT error ("<needs> in a TIME segment, not <format>.")
// and returns false.
bool timeSegment(GstElement* element, GstEvent* event, const char* needs, GstSegment& segment);

// The query functions of a filter's pads. Sink: CAPS by
// answerSinkCapsQuery, ALLOCATION refused (the output is another kind of
// data than the input), the rest by default. Src: CAPS by
// answerSrcCapsQuery, LATENCY by answerLatencyQuery with `answers`'
// latency (else `before`, the answer before the model or caps), the rest by
// default.
gboolean answerFilterSinkQuery(GstPad* pad, GstObject* parent, GstQuery* query, const PadAnswers& answers);
gboolean answerFilterSrcQuery(GstPad* pad, GstObject* parent, GstQuery* query, const PadAnswers& answers,
                              GstPad* sinkpad, const Latency& before);

// ---- models shared by the elements of a process --------------------------
// Each loads through hf::ModelCache (the latest load stays in memory) and
// logs whether it loaded or shared the file at INFO level of the
// `hfmodelcache` debug category. Throw what the library's loaders throw.

// A speaker model with its file's model id (hierrecon, keyframesrc).
struct SpeakerModelFile {
    std::shared_ptr<const hf::model::SpeakerModel> model;
    std::string modelId;
};
SpeakerModelFile sharedSpeakerModel(GstObject* element, const std::string& path);

// A speech model (/speech) with its file's model id (mfcc, hmcmsynth).
hf::audio::SpeechModelFile sharedSpeechModel(GstObject* element, const std::string& path);

// /speech and /synth of one file (hmcmsynth).
struct SynthModelFile {
    std::shared_ptr<const hf::audio::SpeechModel> speech;
    std::shared_ptr<const hf::speech2face::SynthModel> synth;
    std::string modelId;
};
SynthModelFile sharedSynthModel(GstObject* element, const std::string& path);

}  // namespace hf::gst
