// hierrecon's streaming side: parameter caps checked against the model,
// output caps fixed with downstream, parameter frames cleaned and queued on
// the timeline, output frames rendered and pushed, events and queries.
// Runs in the sink pad's streaming thread (queries: any thread).
#include "gsthierrecon-private.h"

#include "hierface/core/error.hpp"
#include "hierface/core/landmark_playback.hpp"
#include "hierface/gst/frame_wrap.hpp"
#include "hierface/gst/landmarks_meta.h"

#include <opencv2/imgproc.hpp>

#define GST_CAT_DEFAULT hier_recon_debug

namespace {

bool same_params(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b)
{
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (a[i].size() != b[i].size() || a[i] != b[i]) return false;
    return true;
}

}  // namespace

void hier_recon_reset_stream(HierReconPrivate* p)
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


// ---- negotiation --------------------------------------------------------

// Fixes the output caps with downstream (any rate it accepts, the nearest
// to preferN/preferD) and sends them. `renegotiating`: the stream is
// running, so the timeline continues at the new rate from the next frame's
// time instead of restarting.
static gboolean negotiate_output(GstHierRecon* self, int preferN = kHierReconDefaultFps, int preferD = 1,
                                 bool renegotiating = false)
{
    HierReconPrivate* p = self->priv;
    GstCaps* ours = p->answers.srcCaps();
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
    gst_structure_fixate_field_nearest_fraction(gst_caps_get_structure(caps, 0), "framerate", preferN, preferD);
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
    if (renegotiating) {
        p->timeline.changeRate(GST_VIDEO_INFO_FPS_N(&info), GST_VIDEO_INFO_FPS_D(&info));
        gst_clear_buffer(&p->last);  // its duration and size belong to the old caps
    } else {
        p->timeline.setRate(GST_VIDEO_INFO_FPS_N(&info), GST_VIDEO_INFO_FPS_D(&info));
        p->timeline.reset(p->segment.start, GST_CLOCK_TIME_IS_VALID(p->segment.stop) ? p->segment.stop
                                                                                      : hf::animation::ParamsTimeline::kNone);
    }
    p->negotiated = true;
    return TRUE;
}

// Downstream asked to renegotiate (a RECONFIGURE event, e.g. a capsfilter
// changed): keeps the current caps when they are still accepted, else
// moves to the accepted rate nearest the current one.
static gboolean renegotiate_if_asked(GstHierRecon* self)
{
    HierReconPrivate* p = self->priv;
    if (!p->negotiated || !gst_pad_check_reconfigure(self->srcpad)) return TRUE;
    GstCaps* current = gst_pad_get_current_caps(self->srcpad);
    const bool keep = current && gst_pad_peer_query_accept_caps(self->srcpad, current);
    if (current) gst_caps_unref(current);
    if (keep) return TRUE;
    GST_INFO_OBJECT(self, "downstream asked for other caps: renegotiating");
    return negotiate_output(self, GST_VIDEO_INFO_FPS_N(&p->info), GST_VIDEO_INFO_FPS_D(&p->info), true);
}

static GstFlowReturn produce(GstHierRecon* self, bool draining);

static gboolean set_sink_caps(GstHierRecon* self, GstCaps* caps)
{
    HierReconPrivate* p = self->priv;
    hf::gst::ParamsFormat f;
    std::string why;
    if (!hf::gst::parseParamsCaps(caps, f, &why)) {
        GST_ELEMENT_ERROR(self, CORE, NEGOTIATION, ("The parameter caps are refused: %s.", why.c_str()),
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
    p->answers.setLatency({p->paramsFrame, p->paramsFrame, false});  // a frame waits for the one after it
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
    const hf::Landmarks points =
        hf::rescaleLandmarks(p->face.shape, canvas.width, canvas.height, p->outSize.width, p->outSize.height);
    gfloat xy[2 * hf::kNumLandmarks];
    for (int i = 0; i < hf::kNumLandmarks; ++i) {
        xy[2 * i] = gfloat(points(i, 0));
        xy[2 * i + 1] = gfloat(points(i, 1));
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

static GstFlowReturn push_frame(GstHierRecon* self, const hf::animation::ParamsTimeline::OutputFrame& f)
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
    hf::animation::ParamsTimeline::OutputFrame f;
    if (!renegotiate_if_asked(self)) return GST_FLOW_NOT_NEGOTIATED;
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
                                "clamped-values)", hf::animation::kParamLimitSd, GST_TIME_ARGS(pts));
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

GstFlowReturn hier_recon_chain(GstPad*, GstObject* parent, GstBuffer* buf)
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

gboolean hier_recon_sink_event(GstPad* pad, GstObject* parent, GstEvent* event)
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
        if (!hf::gst::timeSegment(GST_ELEMENT(self), event, "hierrecon needs parameters", seg)) {
            gst_event_unref(event);
            return FALSE;
        }
        produce(self, true);  // a non-flushing segment change: the old segment's tail
        p->segment = seg;
        p->timeline.reset(seg.start, GST_CLOCK_TIME_IS_VALID(seg.stop) ? seg.stop : hf::animation::ParamsTimeline::kNone);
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

// At most the model's dims (any layout: ACCEPT_CAPS answers the template,
// so a node mismatch is named by set_sink_caps).
gboolean hier_recon_sink_query(GstPad* pad, GstObject* parent, GstQuery* query)
{
    return hf::gst::answerFilterSinkQuery(pad, parent, query, GST_HIER_RECON(parent)->priv->answers);
}

// A frame waits for the parameter frame after it (20 ms before caps).
gboolean hier_recon_src_query(GstPad* pad, GstObject* parent, GstQuery* query)
{
    auto* self = GST_HIER_RECON(parent);
    return hf::gst::answerFilterSrcQuery(pad, parent, query, self->priv->answers, self->sinkpad,
                                         {GST_SECOND / 50, GST_SECOND / 50, false});
}
