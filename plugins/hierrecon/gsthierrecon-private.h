// Private state of the hierrecon element shared by gsthierrecon.cpp (GObject
// glue: properties, states, loading the model) and hierrecon_stream.cpp
// (negotiation, rendering, pad functions). Not installed.
#pragma once

#include "gsthierrecon.h"
#include "hierface/gst/model_element.hpp"
#include "hierface/gst/params_caps.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/render/reconstructor.hpp"
#include "hierface/animation/keyframes.hpp"
#include "hierface/animation/params_cleaner.hpp"
#include "hierface/animation/params_timeline.hpp"

#include <gst/video/video.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

GST_DEBUG_CATEGORY_EXTERN(hier_recon_debug);

constexpr gint64 kHierReconDefaultSeed = -1;
constexpr int kHierReconDefaultFps = 25;

struct HierReconSettings {
    std::string model, keyframes;
    bool blink = false;
    gint64 seed = kHierReconDefaultSeed;
    hf::render::ReconstructOptions recon;  // unsharp, parentApproximation
    int width = 0, height = 0;
};

struct HierReconPrivate {
    hf::gst::LockedSettings<HierReconSettings> settings;  // property values, read on READY→PAUSED
    // Sink caps (the model's dims), src caps (what it can produce) and the
    // latency (one parameter frame, set at caps) for queries from any thread;
    // its own lock; cleared on PAUSED→READY.
    hf::gst::PadAnswers answers;

    // Built on READY→PAUSED, freed on PAUSED→READY; used by the streaming
    // thread in between (pad functions), so no lock.
    std::shared_ptr<const hf::model::SpeakerModel> model;
    std::string modelId;
    std::unique_ptr<hf::render::Reconstructor> recon;
    std::unique_ptr<hf::animation::ParamsCleaner> params;
    std::unique_ptr<hf::animation::Keyframes> keyframes;  // null: no animation
    std::vector<bool> animated;                       // per model node: driven by `keyframes`
    cv::Size outSize;

    // Stream state (streaming thread).
    hf::gst::ParamsFormat format;
    bool haveFormat = false;
    GstClockTime paramsFrame = GST_SECOND / 50;  // one parameter frame (also in `answers`: the latency)
    GstClockTime nextPts = 0;                    // for parameter buffers without a PTS
    bool negotiated = false;
    GstVideoInfo info;
    GstSegment segment;
    hf::animation::ParamsTimeline timeline;
    bool discont = true;
    bool warnedNonFinite = false, loggedClamp = false;

    // Per-frame scratch, reused (no allocation per frame once sizes settle).
    Eigen::VectorXf in, values;
    std::vector<Eigen::VectorXd> animation, c, lastC;
    hf::render::FaceRender face;
    GstBuffer* last = nullptr;  // the last rendered buffer: repeated when c is unchanged

    std::atomic<guint64> nonFinite{0}, clamped{0};  // read by the property getters
};

struct _GstHierRecon {
    GstElement parent;
    GstPad* sinkpad;
    GstPad* srcpad;
    HierReconPrivate* priv;
};

// Stream state back to "nothing received" (READY→PAUSED, PAUSED→READY).
void hier_recon_reset_stream(HierReconPrivate* p);

// Pad functions (hierrecon_stream.cpp).
GstFlowReturn hier_recon_chain(GstPad* pad, GstObject* parent, GstBuffer* buf);
gboolean hier_recon_sink_event(GstPad* pad, GstObject* parent, GstEvent* event);
gboolean hier_recon_sink_query(GstPad* pad, GstObject* parent, GstQuery* query);
gboolean hier_recon_src_query(GstPad* pad, GstObject* parent, GstQuery* query);
