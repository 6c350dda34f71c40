/**
 * SECTION:element-hierrecon
 * @title: hierrecon
 *
 * Renders the face of a speaker model (thesis §9.1–9.3,
 * hf::render::Reconstructor) from appearance parameters
 * (`application/x-hierface-params`, params_caps.h: 50 Hz from keyframesrc or
 * hmcmsynth) as RGBA video: alpha is the face mask (with the virtual
 * forehead), and every buffer carries an #HfLandmarksMeta with the 68 points
 * in output pixels (confidence 1, scheme "ibug68", method "synthetic"), so
 * `hierrecon ! bgcompose` can fit the face into footage.
 *
 * Output frame k starts at segment start + k/fps (computed from k, no drift)
 * at the rate downstream asks for (25/1 when it leaves it open); its
 * parameters are linearly interpolated between the two parameter frames
 * around that time. A frame goes out as soon as the parameter frame after it
 * has arrived (latency: one parameter frame); at EOS the frames up to the
 * last parameter frame's end follow. GAP parameter buffers repeat the last
 * valid values (the node means before any).
 *
 * Every node of the stream must be in the model with the same number of
 * modes, and a `model-id` in the caps must be the model's, else the caps are
 * refused with an ERROR naming the mismatch. Model nodes the stream lacks
 * render their mean unless `keyframes`/`blink` animate them; keyframe values
 * are ADDED to the stream's values of the same node. Non-finite values are
 * replaced by the last valid ones (one WARNING per stream, counted in
 * `non-finite-values`); every mode is clamped to ±3 s.d. of the model.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 keyframesrc model=speaker.hface keyframes=data/keyframes/expressions.json ! \
 *     hierrecon model=speaker.hface ! videoconvert ! autovideosink
 * gst-launch-1.0 keyframesrc model=speaker.hface blink=true duration=10 nodes=mouth ! \
 *     hierrecon model=speaker.hface blink=true width=180 ! video/x-raw,framerate=30/1 ! videoconvert ! autovideosink
 * ]|
 */
#include "gsthierrecon.h"

#include "recon_params.hpp"
#include "recon_timeline.hpp"

#include "hierface/core/error.hpp"
#include "hierface/gst/frame_wrap.hpp"
#include "hierface/gst/landmarks_meta.h"
#include "hierface/gst/params_caps.h"
#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/render/reconstructor.hpp"
#include "hierface/synth/keyframes.hpp"

#include <gst/video/video.h>
#include <opencv2/imgproc.hpp>

#include <atomic>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>

GST_DEBUG_CATEGORY_STATIC(hier_recon_debug);
#define GST_CAT_DEFAULT hier_recon_debug

namespace {

enum { PROP_0, PROP_MODEL, PROP_KEYFRAMES, PROP_BLINK, PROP_SEED, PROP_UNSHARP, PROP_PARENT_APPROXIMATION,
       PROP_WIDTH, PROP_HEIGHT, PROP_NON_FINITE, PROP_CLAMPED };

constexpr gint64 kDefaultSeed = -1;
constexpr int kMaxSize = 16384;
constexpr double kClampSd = 3.0;  // Table 10.1 limits
constexpr int kDefaultFps = 25;

#define HR_VIDEO_CAPS                                                                          \
    "video/x-raw, format = (string) RGBA, width = (int) [ 1, 16384 ], height = (int) [ 1, 16384 ], " \
    "framerate = (fraction) [ 1/1, 1000/1 ], pixel-aspect-ratio = (fraction) 1/1"

GstStaticPadTemplate sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS(HF_PARAMS_CAPS_TEMPLATE));
GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS(HR_VIDEO_CAPS));

struct Settings {
    std::string model, keyframes;
    bool blink = false;
    gint64 seed = kDefaultSeed;
    hf::render::ReconstructOptions recon;  // unsharp, parentApproximation
    int width = 0, height = 0;
};

// The output size: the canvas, or scaled to `width`/`height` (one of them
// 0: the other keeps the canvas' aspect ratio).
cv::Size output_size(cv::Size canvas, int width, int height)
{
    if (width <= 0 && height <= 0) return canvas;
    if (width <= 0) width = std::max(1, int(std::lround(double(canvas.width) * height / canvas.height)));
    if (height <= 0) height = std::max(1, int(std::lround(double(canvas.height) * width / canvas.width)));
    return {width, height};
}

bool same_params(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b)
{
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (a[i].size() != b[i].size() || a[i] != b[i]) return false;
    return true;
}

}  // namespace

struct HierReconPrivate {
    std::mutex lock;    // guards `settings` only
    Settings settings;  // property values, read on READY→PAUSED

    // Built on READY→PAUSED, freed on PAUSED→READY; used by the streaming
    // thread in between (pad functions), so no lock.
    std::shared_ptr<const hf::model::SpeakerModel> model;
    std::string modelId;
    std::unique_ptr<hf::render::Reconstructor> recon;
    std::unique_ptr<hf::gst::ReconParams> params;
    std::unique_ptr<hf::synth::Keyframes> keyframes;  // null: no animation
    std::vector<bool> animated;                       // per model node: driven by `keyframes`
    cv::Size outSize;
    GstCaps* srcCaps = nullptr;  // what the src pad can produce; object lock (read by queries)

    // Stream state (streaming thread).
    hf::gst::ParamsFormat format;
    bool haveFormat = false;
    GstClockTime paramsFrame = GST_SECOND / 50;  // one parameter frame (the latency)
    GstClockTime nextPts = 0;                    // for parameter buffers without a PTS
    bool negotiated = false;
    GstVideoInfo info;
    GstSegment segment;
    hf::gst::ReconTimeline timeline;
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

G_DEFINE_TYPE(GstHierRecon, gst_hier_recon, GST_TYPE_ELEMENT);
GST_ELEMENT_REGISTER_DEFINE(hierrecon, "hierrecon", GST_RANK_NONE, GST_TYPE_HIER_RECON);

// ---- setup --------------------------------------------------------------

// Loads the model, the keyframes and the reconstructor; posts an ERROR.
static gboolean gst_hier_recon_start(GstHierRecon* self)
{
    HierReconPrivate* p = self->priv;
    Settings s;  // a copy: properties may change while the files load
    {
        std::lock_guard<std::mutex> g(p->lock);
        s = p->settings;
    }
    if (s.model.empty()) {
        GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("No model set: hierrecon needs model=PATH."), (nullptr));
        return FALSE;
    }
    std::vector<std::string> warnings;
    try {
        {
            const hf::io::ModelReader reader(s.model);
            p->model = std::make_shared<const hf::model::SpeakerModel>(hf::model::SpeakerModel::load(reader));
            p->modelId = reader.modelId();
        }
        p->recon = std::make_unique<hf::render::Reconstructor>(p->model, s.recon);
        p->params = std::make_unique<hf::gst::ReconParams>(*p->model, kClampSd);
    } catch (const hf::IoError& e) {
        GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ, ("%s", e.what()), ("model=%s", s.model.c_str()));
        return FALSE;
    } catch (const std::exception& e) {
        GST_ELEMENT_ERROR(self, RESOURCE, READ, ("%s", e.what()), ("model=%s", s.model.c_str()));
        return FALSE;
    }
    try {
        namespace syn = hf::synth;
        p->keyframes.reset();
        if (!s.keyframes.empty() || s.blink || s.seed >= 0) {
            auto targets = syn::targetsFromModel(*p->model);
            syn::Keyframes kf = s.keyframes.empty() ? syn::Keyframes(std::move(targets))
                                                    : syn::loadKeyframes(s.keyframes, std::move(targets));
            if (s.blink || s.seed >= 0) {
                syn::AutoBlinkOptions b = kf.autoBlink();
                b.enabled = b.enabled || s.blink;
                if (s.seed >= 0) b.seed = std::uint64_t(s.seed);
                kf.setAutoBlink(b, "blink property");
            }
            warnings = kf.warnings();
            const std::vector<int> driven = kf.animatedTargets();
            if (!driven.empty()) {
                p->animated.assign(p->model->nodes.size(), false);
                for (int t : driven) p->animated[size_t(t)] = true;  // targets are the model's nodes, in order
                p->keyframes = std::make_unique<syn::Keyframes>(std::move(kf));
            }
        }
    } catch (const hf::IoError& e) {
        GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ, ("%s", e.what()), ("keyframes=%s", s.keyframes.c_str()));
        return FALSE;
    } catch (const std::exception& e) {
        GST_ELEMENT_ERROR(self, RESOURCE, READ, ("%s", e.what()), ("keyframes=%s", s.keyframes.c_str()));
        return FALSE;
    }
    if (!warnings.empty()) {
        std::string all;
        for (const auto& w : warnings) all += (all.empty() ? "" : "\n") + w;
        GST_ELEMENT_WARNING(self, RESOURCE, SETTINGS, ("%s", all.c_str()), (nullptr));
    }
    p->outSize = output_size(p->recon->canvasSize(), s.width, s.height);
    GstCaps* caps = gst_caps_new_simple("video/x-raw", "format", G_TYPE_STRING, "RGBA", "width", G_TYPE_INT,
                                        p->outSize.width, "height", G_TYPE_INT, p->outSize.height, "framerate",
                                        GST_TYPE_FRACTION_RANGE, 1, 1, 1000, 1, "pixel-aspect-ratio",
                                        GST_TYPE_FRACTION, 1, 1, nullptr);
    GST_OBJECT_LOCK(self);
    gst_caps_replace(&p->srcCaps, caps);
    GST_OBJECT_UNLOCK(self);
    gst_caps_unref(caps);
    GST_INFO_OBJECT(self, "model %s (id %s): %zu nodes, canvas %dx%d, output %dx%d, %s", s.model.c_str(),
                    p->modelId.c_str(), p->model->nodes.size(), p->recon->canvasSize().width,
                    p->recon->canvasSize().height, p->outSize.width, p->outSize.height,
                    p->keyframes ? "animated" : "no animation");
    return TRUE;
}

static void reset_stream(HierReconPrivate* p)
{
    p->haveFormat = false;
    p->negotiated = false;
    p->format = hf::gst::ParamsFormat();
    gst_segment_init(&p->segment, GST_FORMAT_TIME);
    p->timeline.reset(0);
    p->discont = true;
    p->nextPts = 0;
    p->warnedNonFinite = p->loggedClamp = false;
    p->lastC.clear();
    gst_clear_buffer(&p->last);
}

static void gst_hier_recon_stop(GstHierRecon* self)
{
    HierReconPrivate* p = self->priv;
    reset_stream(p);
    p->recon.reset();
    p->params.reset();
    p->keyframes.reset();
    p->model.reset();
    p->face = hf::render::FaceRender();
    GST_OBJECT_LOCK(self);
    gst_clear_caps(&p->srcCaps);
    GST_OBJECT_UNLOCK(self);
}

// ---- negotiation --------------------------------------------------------

// Fixes the output caps with downstream (any rate it accepts, 25/1 when it
// leaves the rate open) and sends them.
static gboolean negotiate_output(GstHierRecon* self)
{
    HierReconPrivate* p = self->priv;
    GST_OBJECT_LOCK(self);
    GstCaps* ours = p->srcCaps ? gst_caps_ref(p->srcCaps) : nullptr;
    GST_OBJECT_UNLOCK(self);
    if (!ours) return FALSE;
    GstCaps* caps = gst_pad_peer_query_caps(self->srcpad, ours);
    gst_caps_unref(ours);
    if (gst_caps_is_empty(caps)) {
        gst_caps_unref(caps);
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION,
                          ("Downstream accepts no RGBA video of %dx%d at a frame rate between 1 and 1000 fps.",
                           p->outSize.width, p->outSize.height), (nullptr));
        return FALSE;
    }
    caps = gst_caps_truncate(caps);
    caps = gst_caps_make_writable(caps);
    gst_structure_fixate_field_nearest_fraction(gst_caps_get_structure(caps, 0), "framerate", kDefaultFps, 1);
    caps = gst_caps_fixate(caps);
    GstVideoInfo info;
    if (!gst_video_info_from_caps(&info, caps) || GST_VIDEO_INFO_FPS_N(&info) <= 0) {
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("Could not fix the output video caps."),
                          ("%" GST_PTR_FORMAT, caps));
        gst_caps_unref(caps);
        return FALSE;
    }
    GST_DEBUG_OBJECT(self, "output caps %" GST_PTR_FORMAT, caps);
    const gboolean ok = gst_pad_push_event(self->srcpad, gst_event_new_caps(caps));
    gst_caps_unref(caps);
    if (!ok) {
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("Downstream refused the output video caps."), (nullptr));
        return FALSE;
    }
    p->info = info;
    p->timeline.setRate(GST_VIDEO_INFO_FPS_N(&info), GST_VIDEO_INFO_FPS_D(&info));
    p->timeline.reset(p->segment.start, GST_CLOCK_TIME_IS_VALID(p->segment.stop) ? p->segment.stop
                                                                                  : hf::gst::ReconTimeline::kNone);
    p->negotiated = true;
    return TRUE;
}

static GstFlowReturn produce(GstHierRecon* self, bool draining);

static gboolean set_sink_caps(GstHierRecon* self, GstCaps* caps)
{
    HierReconPrivate* p = self->priv;
    hf::gst::ParamsFormat f;
    if (!hf::gst::parseParamsCaps(caps, f)) {
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("The parameter caps are incomplete or inconsistent."),
                          ("%" GST_PTR_FORMAT, caps));
        return FALSE;
    }
    if (!f.modelId.empty() && f.modelId != p->modelId) {
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION,
                          ("The parameters belong to model id \"%s\", but the model has id \"%s\".",
                           f.modelId.c_str(), p->modelId.c_str()), ("%" GST_PTR_FORMAT, caps));
        return FALSE;
    }
    if (p->haveFormat && f == p->format) return TRUE;
    std::vector<std::string> names;
    std::vector<int> dims;
    for (const auto& n : f.nodes) {
        names.push_back(n.name);
        dims.push_back(n.dims);
    }
    if (p->haveFormat && p->negotiated) produce(self, true);  // the old layout's frames first
    const std::string err = p->params->bind(names, dims);
    if (!err.empty()) {
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("%s", err.c_str()), ("%" GST_PTR_FORMAT, caps));
        return FALSE;
    }
    p->format = f;
    p->haveFormat = true;
    p->paramsFrame = gst_util_uint64_scale(GST_SECOND, guint64(f.rateDen), guint64(f.rateNum));
    p->timeline.clearFrames();
    p->in.resize(f.dims());
    GST_DEBUG_OBJECT(self, "parameters %" GST_PTR_FORMAT, caps);
    if (!p->negotiated) return negotiate_output(self);
    return TRUE;
}

// ---- rendering ----------------------------------------------------------

static void add_landmarks(HierReconPrivate* p, GstBuffer* buf)
{
    const cv::Size canvas = p->recon->canvasSize();
    const double sx = double(p->outSize.width) / canvas.width, sy = double(p->outSize.height) / canvas.height;
    gfloat xy[2 * hf::kNumLandmarks];
    for (int i = 0; i < hf::kNumLandmarks; ++i) {
        // Pixel centres at integer coordinates, as cv::resize maps them.
        xy[2 * i] = gfloat((p->face.shape(i, 0) + 0.5) * sx - 0.5);
        xy[2 * i + 1] = gfloat((p->face.shape(i, 1) + 0.5) * sy - 0.5);
    }
    hf_buffer_add_landmarks_meta(buf, xy, hf::kNumLandmarks, 1.0f, "ibug68", "synthetic");
}

// Renders p->c into a new buffer (stored in p->last); throws hf::Error.
static void render_frame(GstHierRecon* self)
{
    HierReconPrivate* p = self->priv;
    p->recon->render(p->c, p->face);
    GstBuffer* buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&p->info), nullptr);
    GstVideoFrame frame;
    if (!gst_video_frame_map(&frame, &p->info, buf, GST_MAP_WRITE)) {
        gst_buffer_unref(buf);
        throw hf::DataError("Could not map an output buffer.");
    }
    cv::Mat dst = hf::gst::wrapFrame(&frame);
    if (p->face.rgba.size() == dst.size())
        p->face.rgba.copyTo(dst);
    else
        cv::resize(p->face.rgba, dst, dst.size(), 0, 0,
                   dst.cols < p->face.rgba.cols ? cv::INTER_AREA : cv::INTER_LINEAR);
    gst_video_frame_unmap(&frame);
    add_landmarks(p, buf);
    gst_clear_buffer(&p->last);
    p->last = buf;
}

static GstFlowReturn push_frame(GstHierRecon* self, const hf::gst::ReconTimeline::OutputFrame& f)
{
    HierReconPrivate* p = self->priv;
    try {
        const std::vector<Eigen::VectorXd>* animation = nullptr;
        if (p->keyframes) {
            const guint64 st = gst_segment_to_stream_time(&p->segment, GST_FORMAT_TIME, f.pts);
            p->keyframes->evaluate(double(GST_CLOCK_TIME_IS_VALID(st) ? st : f.pts) / GST_SECOND, p->animation);
            animation = &p->animation;
        }
        const std::int64_t clamped = p->params->assemble(p->values, animation, p->animated, p->c);
        if (clamped > 0) p->clamped += guint64(clamped);
        if (!p->last || !same_params(p->c, p->lastC)) {
            render_frame(self);
            p->lastC = p->c;
        }
    } catch (const std::exception& e) {
        GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Rendering the frame at %" GST_TIME_FORMAT " failed: %s",
                                                 GST_TIME_ARGS(f.pts), e.what()), (nullptr));
        return GST_FLOW_ERROR;
    }
    // A shallow copy: an unchanged face shares the pixels of the last render.
    GstBuffer* out = gst_buffer_copy(p->last);
    GST_BUFFER_PTS(out) = f.pts;
    GST_BUFFER_DTS(out) = GST_CLOCK_TIME_NONE;
    GST_BUFFER_DURATION(out) = f.duration;
    GST_BUFFER_OFFSET(out) = guint64(f.index);
    GST_BUFFER_OFFSET_END(out) = guint64(f.index + 1);
    if (p->discont) {
        GST_BUFFER_FLAG_SET(out, GST_BUFFER_FLAG_DISCONT);
        p->discont = false;
    }
    return gst_pad_push(self->srcpad, out);
}

// Pushes every output frame that is due.
static GstFlowReturn produce(GstHierRecon* self, bool draining)
{
    HierReconPrivate* p = self->priv;
    if (!p->negotiated) return GST_FLOW_OK;
    hf::gst::ReconTimeline::OutputFrame f;
    while (p->timeline.next(draining, f, p->values)) {
        const GstFlowReturn ret = push_frame(self, f);
        if (ret != GST_FLOW_OK) return ret;
    }
    return GST_FLOW_OK;
}

// Adds one parameter frame (GAP: the last valid values) and pushes what is due.
static GstFlowReturn add_params(GstHierRecon* self, GstClockTime pts, GstClockTime duration, GstBuffer* buf)
{
    HierReconPrivate* p = self->priv;
    if (!GST_CLOCK_TIME_IS_VALID(pts)) pts = p->nextPts;
    if (!GST_CLOCK_TIME_IS_VALID(duration) || duration == 0) duration = p->paramsFrame;
    if (!buf || GST_BUFFER_FLAG_IS_SET(buf, GST_BUFFER_FLAG_GAP)) {
        p->in = p->params->lastValid();
    } else {
        const gsize want = gsize(p->params->streamDims()) * sizeof(float);
        if (gst_buffer_get_size(buf) != want) {
            GST_ELEMENT_ERROR(self, STREAM, FORMAT, ("A parameter buffer has %zu bytes; the caps say %zu (%d floats).",
                                                     gst_buffer_get_size(buf), want, p->params->streamDims()),
                              (nullptr));
            return GST_FLOW_ERROR;
        }
        gst_buffer_extract(buf, 0, p->in.data(), want);
        const auto counts = p->params->clean(p->in);
        if (counts.nonFinite > 0) {
            const guint64 total = (p->nonFinite += guint64(counts.nonFinite));
            if (!p->warnedNonFinite) {
                p->warnedNonFinite = true;
                GST_ELEMENT_WARNING(self, STREAM, FORMAT,
                                    ("Non-finite parameters at %" GST_TIME_FORMAT
                                     ": replaced by the last valid values (counted in non-finite-values).",
                                     GST_TIME_ARGS(pts)),
                                    ("%" G_GINT64_FORMAT " values in this frame", counts.nonFinite));
            } else {
                GST_LOG_OBJECT(self, "%" G_GUINT64_FORMAT " non-finite values so far", total);
            }
        }
        if (counts.clamped > 0) {
            p->clamped += guint64(counts.clamped);
            if (!p->loggedClamp) {
                p->loggedClamp = true;
                GST_INFO_OBJECT(self, "parameters beyond ±%g s.d. at %" GST_TIME_FORMAT " clamped (counted in "
                                "clamped-values)", kClampSd, GST_TIME_ARGS(pts));
            }
        }
    }
    p->nextPts = pts + duration;
    if (!p->timeline.push(pts, duration, p->in)) {
        GST_WARNING_OBJECT(self, "parameter frame at %" GST_TIME_FORMAT " goes back in time: dropped",
                           GST_TIME_ARGS(pts));
        return GST_FLOW_OK;
    }
    return produce(self, false);
}

// ---- pads ---------------------------------------------------------------

static GstFlowReturn gst_hier_recon_chain(GstPad*, GstObject* parent, GstBuffer* buf)
{
    auto* self = GST_HIER_RECON(parent);
    HierReconPrivate* p = self->priv;
    if (!p->haveFormat || !p->negotiated) {
        gst_buffer_unref(buf);
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("Parameters arrived before their caps were accepted."), (nullptr));
        return GST_FLOW_NOT_NEGOTIATED;
    }
    const GstFlowReturn ret = add_params(self, GST_BUFFER_PTS(buf), GST_BUFFER_DURATION(buf), buf);
    gst_buffer_unref(buf);
    return ret;
}

static gboolean gst_hier_recon_sink_event(GstPad* pad, GstObject* parent, GstEvent* event)
{
    auto* self = GST_HIER_RECON(parent);
    HierReconPrivate* p = self->priv;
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
        gst_event_copy_segment(event, &seg);
        if (seg.format != GST_FORMAT_TIME) {
            GST_ELEMENT_ERROR(self, STREAM, FORMAT, ("hierrecon needs parameters in a TIME segment, not %s.",
                                                     gst_format_get_name(seg.format)), (nullptr));
            gst_event_unref(event);
            return FALSE;
        }
        produce(self, true);  // a non-flushing segment change: the old segment's tail
        p->segment = seg;
        p->timeline.reset(seg.start, GST_CLOCK_TIME_IS_VALID(seg.stop) ? seg.stop : hf::gst::ReconTimeline::kNone);
        p->nextPts = seg.start;
        p->discont = true;
        GST_DEBUG_OBJECT(self, "segment %" GST_SEGMENT_FORMAT, &seg);
        break;  // forwarded as it is: same times, TIME format
    }
    case GST_EVENT_GAP: {
        GstClockTime ts, duration;
        gst_event_parse_gap(event, &ts, &duration);
        gst_event_unref(event);
        if (p->haveFormat && p->negotiated) add_params(self, ts, duration, nullptr);
        return TRUE;
    }
    case GST_EVENT_EOS:
        produce(self, true);
        GST_INFO_OBJECT(self, "EOS after %" G_GINT64_FORMAT " frames; %" G_GUINT64_FORMAT " non-finite, %"
                        G_GUINT64_FORMAT " clamped values", p->timeline.produced(), p->nonFinite.load(),
                        p->clamped.load());
        break;
    case GST_EVENT_FLUSH_STOP:
        gst_segment_init(&p->segment, GST_FORMAT_TIME);
        p->timeline.reset(0);
        p->nextPts = 0;
        p->discont = true;
        break;
    case GST_EVENT_STREAM_START:
        p->warnedNonFinite = p->loggedClamp = false;
        break;
    default:
        break;
    }
    return gst_pad_event_default(pad, parent, event);
}

static gboolean answer_caps(GstQuery* query, GstCaps* caps)
{
    GstCaps* filter;
    gst_query_parse_caps(query, &filter);
    if (filter) {
        GstCaps* c = gst_caps_intersect_full(filter, caps, GST_CAPS_INTERSECT_FIRST);
        gst_caps_unref(caps);
        caps = c;
    }
    gst_query_set_caps_result(query, caps);
    gst_caps_unref(caps);
    return TRUE;
}

static gboolean gst_hier_recon_sink_query(GstPad* pad, GstObject* parent, GstQuery* query)
{
    switch (GST_QUERY_TYPE(query)) {
    case GST_QUERY_CAPS:
        // Any parameter layout: a mismatch is reported by name on the CAPS
        // event instead of failing as an anonymous empty intersection.
        return answer_caps(query, gst_pad_get_pad_template_caps(pad));
    case GST_QUERY_ALLOCATION: return FALSE;  // our output is video, not parameters
    default: return gst_pad_query_default(pad, parent, query);
    }
}

static gboolean gst_hier_recon_src_query(GstPad* pad, GstObject* parent, GstQuery* query)
{
    auto* self = GST_HIER_RECON(parent);
    HierReconPrivate* p = self->priv;
    switch (GST_QUERY_TYPE(query)) {
    case GST_QUERY_CAPS: {
        GstCaps* caps = gst_pad_get_current_caps(pad);
        if (!caps) {
            GST_OBJECT_LOCK(self);
            if (p->srcCaps) caps = gst_caps_ref(p->srcCaps);
            GST_OBJECT_UNLOCK(self);
        }
        return answer_caps(query, caps ? caps : gst_pad_get_pad_template_caps(pad));
    }
    case GST_QUERY_LATENCY: {
        if (!gst_pad_peer_query(self->sinkpad, query)) return FALSE;
        gboolean live;
        GstClockTime min, max;
        gst_query_parse_latency(query, &live, &min, &max);
        // A frame waits for the parameter frame after it.
        min += p->paramsFrame;
        if (GST_CLOCK_TIME_IS_VALID(max)) max += p->paramsFrame;
        gst_query_set_latency(query, live, min, max);
        return TRUE;
    }
    default: return gst_pad_query_default(pad, parent, query);
    }
}

// ---- GObject / GstElement -----------------------------------------------

static GstStateChangeReturn gst_hier_recon_change_state(GstElement* element, GstStateChange transition)
{
    auto* self = GST_HIER_RECON(element);
    if (transition == GST_STATE_CHANGE_READY_TO_PAUSED) {
        reset_stream(self->priv);
        self->priv->nonFinite = 0;
        self->priv->clamped = 0;
        if (!gst_hier_recon_start(self)) return GST_STATE_CHANGE_FAILURE;
    }
    const GstStateChangeReturn ret = GST_ELEMENT_CLASS(gst_hier_recon_parent_class)->change_state(element, transition);
    if (transition == GST_STATE_CHANGE_PAUSED_TO_READY) gst_hier_recon_stop(self);
    return ret;
}

static void gst_hier_recon_set_property(GObject* object, guint id, const GValue* v, GParamSpec* pspec)
{
    auto* p = GST_HIER_RECON(object)->priv;
    std::lock_guard<std::mutex> g(p->lock);
    Settings& s = p->settings;
    switch (id) {
    case PROP_MODEL: s.model = g_value_get_string(v) ? g_value_get_string(v) : ""; break;
    case PROP_KEYFRAMES: s.keyframes = g_value_get_string(v) ? g_value_get_string(v) : ""; break;
    case PROP_BLINK: s.blink = g_value_get_boolean(v); break;
    case PROP_SEED: s.seed = g_value_get_int64(v); break;
    case PROP_UNSHARP: s.recon.unsharp = g_value_get_boolean(v); break;
    case PROP_PARENT_APPROXIMATION: s.recon.parentApproximation = g_value_get_boolean(v); break;
    case PROP_WIDTH: s.width = g_value_get_int(v); break;
    case PROP_HEIGHT: s.height = g_value_get_int(v); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec); break;
    }
}

static void gst_hier_recon_get_property(GObject* object, guint id, GValue* v, GParamSpec* pspec)
{
    auto* p = GST_HIER_RECON(object)->priv;
    std::lock_guard<std::mutex> g(p->lock);
    const Settings& s = p->settings;
    switch (id) {
    case PROP_MODEL: g_value_set_string(v, s.model.empty() ? nullptr : s.model.c_str()); break;
    case PROP_KEYFRAMES: g_value_set_string(v, s.keyframes.empty() ? nullptr : s.keyframes.c_str()); break;
    case PROP_BLINK: g_value_set_boolean(v, s.blink); break;
    case PROP_SEED: g_value_set_int64(v, s.seed); break;
    case PROP_UNSHARP: g_value_set_boolean(v, s.recon.unsharp); break;
    case PROP_PARENT_APPROXIMATION: g_value_set_boolean(v, s.recon.parentApproximation); break;
    case PROP_WIDTH: g_value_set_int(v, s.width); break;
    case PROP_HEIGHT: g_value_set_int(v, s.height); break;
    case PROP_NON_FINITE: g_value_set_uint64(v, p->nonFinite.load()); break;
    case PROP_CLAMPED: g_value_set_uint64(v, p->clamped.load()); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec); break;
    }
}

static void gst_hier_recon_finalize(GObject* object)
{
    auto* p = GST_HIER_RECON(object)->priv;
    gst_clear_buffer(&p->last);
    gst_clear_caps(&p->srcCaps);
    delete p;
    G_OBJECT_CLASS(gst_hier_recon_parent_class)->finalize(object);
}

static void gst_hier_recon_init(GstHierRecon* self)
{
    self->priv = new HierReconPrivate();
    gst_segment_init(&self->priv->segment, GST_FORMAT_TIME);
    gst_video_info_init(&self->priv->info);
    self->sinkpad = gst_pad_new_from_static_template(&sink_template, "sink");
    gst_pad_set_chain_function(self->sinkpad, GST_DEBUG_FUNCPTR(gst_hier_recon_chain));
    gst_pad_set_event_function(self->sinkpad, GST_DEBUG_FUNCPTR(gst_hier_recon_sink_event));
    gst_pad_set_query_function(self->sinkpad, GST_DEBUG_FUNCPTR(gst_hier_recon_sink_query));
    gst_element_add_pad(GST_ELEMENT(self), self->sinkpad);
    self->srcpad = gst_pad_new_from_static_template(&src_template, "src");
    gst_pad_set_query_function(self->srcpad, GST_DEBUG_FUNCPTR(gst_hier_recon_src_query));
    gst_pad_use_fixed_caps(self->srcpad);
    gst_element_add_pad(GST_ELEMENT(self), self->srcpad);
}

static void gst_hier_recon_class_init(GstHierReconClass* klass)
{
    GST_DEBUG_CATEGORY_INIT(hier_recon_debug, "hierrecon", 0, "hierface face reconstruction");
    auto* gobject = G_OBJECT_CLASS(klass);
    auto* element = GST_ELEMENT_CLASS(klass);
    gobject->set_property = gst_hier_recon_set_property;
    gobject->get_property = gst_hier_recon_get_property;
    gobject->finalize = gst_hier_recon_finalize;
    element->change_state = GST_DEBUG_FUNCPTR(gst_hier_recon_change_state);

    const hf::render::ReconstructOptions d;
    const auto flags = GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY);
    const auto readOnly = GParamFlags(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS);
    g_object_class_install_property(gobject, PROP_MODEL,
        g_param_spec_string("model", "Model", "Speaker model to render (.hface, required)", nullptr, flags));
    g_object_class_install_property(gobject, PROP_KEYFRAMES,
        g_param_spec_string("keyframes", "Keyframes",
            "Keyframe file (JSON, docs/file-formats.md) animating eyes/brows at each output frame's stream time; "
            "its values are ADDED to the stream's values of the same node", nullptr, flags));
    g_object_class_install_property(gobject, PROP_BLINK,
        g_param_spec_boolean("blink", "Blink",
            "Blink automatically (log-normal intervals, mean 4 s; also enabled by the keyframe file's auto-blink)",
            FALSE, flags));
    g_object_class_install_property(gobject, PROP_SEED,
        g_param_spec_int64("seed", "Seed",
            "Seed of automatic blinking (-1: the keyframe file's auto-blink seed, else 0); same seed, same blinks",
            -1, G_MAXINT64, kDefaultSeed, flags));
    g_object_class_install_property(gobject, PROP_UNSHARP,
        g_param_spec_boolean("unsharp", "Unsharp", "Sharpen the face with the unsharp mask of thesis eq. 9.7",
                             d.unsharp, flags));
    g_object_class_install_property(gobject, PROP_PARENT_APPROXIMATION,
        g_param_spec_boolean("parent-approximation", "Parent approximation",
            "Project the merged texture through the root's colour models (removes seams between regions)",
            d.parentApproximation, flags));
    g_object_class_install_property(gobject, PROP_WIDTH,
        g_param_spec_int("width", "Width",
            "Output width in pixels (0: the model's canvas width, or kept in proportion to height)", 0, kMaxSize, 0,
            flags));
    g_object_class_install_property(gobject, PROP_HEIGHT,
        g_param_spec_int("height", "Height",
            "Output height in pixels (0: the model's canvas height, or kept in proportion to width)", 0, kMaxSize, 0,
            flags));
    g_object_class_install_property(gobject, PROP_NON_FINITE,
        g_param_spec_uint64("non-finite-values", "Non-finite values",
            "NaN/Inf parameter values replaced by the last valid ones (since READY→PAUSED)", 0, G_MAXUINT64, 0,
            readOnly));
    g_object_class_install_property(gobject, PROP_CLAMPED,
        g_param_spec_uint64("clamped-values", "Clamped values",
            "Parameter values clamped to ±3 s.d. of the model (since READY→PAUSED)", 0, G_MAXUINT64, 0, readOnly));

    gst_element_class_add_static_pad_template(element, &sink_template);
    gst_element_class_add_static_pad_template(element, &src_template);
    gst_element_class_set_static_metadata(element, "Talking-head face reconstruction", "Filter/Converter/Video",
        "Renders a speaker model's face (RGBA + landmarks meta) from appearance parameters, with optional "
        "keyframed or automatic eye and brow animation", "hierface project");
}
