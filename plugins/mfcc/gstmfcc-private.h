// Private state of the mfcc element shared by gstmfcc.cpp (GObject glue:
// properties, pads, events, states) and mfcc_framing.cpp (windows in,
// timestamped feature buffers out). Not installed.
#pragma once

#include "hierface/audio/feature_stream.hpp"
#include "gstmfcc.h"
#include "hierface/gst/model_element.hpp"

#include <gst/base/gstadapter.h>

#include <mutex>
#include <string>
#include <vector>

// The cvn property's extra value: the CVN of the cmn's kind (the default,
// as for the models `hierface build` makes; hf::audio::cvnLike).
constexpr int kCvnAuto = 3;

// The element's properties; their defaults (the GParamSpec defaults too)
// are these: MfccOptions' and RunningCmn's, and utterance CMN as for
// offline training.
struct Settings {
    hf::audio::MfccOptions mfcc;
    hf::audio::CmnMode cmn = hf::audio::CmnMode::Utterance;
    int cvn = kCvnAuto;  // a hf::audio::CvnMode, or kCvnAuto
    int cmnWindow = hf::audio::RunningCmn::kDefaultWindowFrames;
    std::string model;
};

struct MfccPrivate {
    std::mutex lock;    // guards `settings` and `lastRefusedCaps` only
    Settings settings;  // property values, read at caps and READY→PAUSED
    std::string lastRefusedCaps;  // of the last refused ACCEPT_CAPS query (its warning is posted once)
    // The sink caps (the model's rate, set on READY→PAUSED) and the latency
    // (set at caps) for queries from any thread; its own lock; cleared on
    // PAUSED→READY.
    hf::gst::PadAnswers answers;

    // Streaming state: used with the sink pad's stream lock held (chain,
    // serialized events) or in change_state while the pads are inactive.
    hf::audio::SpeechModelFile model;                  // loaded at READY→PAUSED
    std::unique_ptr<hf::audio::FeatureStream> stream;  // built at caps
    GstAdapter* adapter = nullptr;
    int rate = 0;
    GstSegment segment;
    GstClockTime base = GST_CLOCK_TIME_NONE;  // time of sample 0 of the run
    guint64 samples = 0;                      // samples of the run
    long windows = 0;                         // windows analysed in the run
    bool discont = true, warnedNonFinite = false;
    std::vector<hf::audio::FeatureFrame> ready;
};

struct _GstMfcc {
    GstElement parent;
    GstPad* sinkpad;
    GstPad* srcpad;
    MfccPrivate* priv;
};

// mfcc_framing.cpp; all require the sink pad's stream lock (or inactive pads).
// Starts a new run: frame numbers and timestamps restart at the next buffer.
void gst_mfcc_reset_run(MfccPrivate* p);
// Analyses every complete window in the adapter and pushes the frames; at
// the end of a run also the zero-padded tail and every held frame.
GstFlowReturn gst_mfcc_process(GstMfcc* self, bool end_of_run);
// gst_mfcc_process(self, true) (if configured), then gst_mfcc_reset_run.
GstFlowReturn gst_mfcc_end_run(GstMfcc* self);
