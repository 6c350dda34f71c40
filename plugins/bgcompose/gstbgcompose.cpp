/**
 * SECTION:element-bgcompose
 * @title: bgcompose
 *
 * Puts a synthetic face into background footage (thesis §9.4): the
 * `face` stream (RGBA, alpha = face mask, from hierrecon) is fitted by a
 * similarity onto the landmarks of each `background` frame, the background
 * is warped from its own landmarks to the fitted face shape, and the face is
 * blended in with a linear feather (hf::render::Compositor).
 *
 * Both inputs carry an #HfLandmarksMeta (hierface/gst/landmarks_meta.h):
 * the background its tracked landmarks, the face buffers the face's own
 * 68-point shape in face-image pixels. The output has the background's
 * format, size and frame rate, and carries an #HfLandmarksMeta with the
 * fitted face shape (method "bgcompose"), or the background's own landmarks
 * on frames that passed through.
 *
 * Timing is by running time (GstVideoAggregator): each output frame takes
 * the background frame and the face frame that cover its start, so face
 * streams at other frame rates (50 Hz synthesis, 30 fps) neither drift nor
 * need resampling upstream.
 *
 * A background frame without landmarks, or without a face frame (or face
 * shape) at its time, or marked GST_BUFFER_FLAG_CORRUPTED (clipsrc marks the
 * grey frames decoded before a clip's first key frame), passes through
 * unchanged; such frames are counted in
 * `passed-through` and the first one logs a GST_WARNING. A frame whose
 * background warp would fold a triangle is composited without the warp and
 * counted in `folded-frames`.
 *
 * `scale-fit` (on) fits the face's scale too, for footage at another size
 * than the model's; `colour-match` (off) fits the face's brightness,
 * contrast and tint to the footage's skin at the paste border, for footage
 * under other light.
 *
 * `fade-by-confidence` (off) pastes each frame with the background
 * landmarks' confidence as its opacity, warp included (0 = the background,
 * 1 = the full paste): `hierface redub` sets it to fade the face out before
 * a head turn beyond the model's range and back in after it.
 *
 * `region` (landmark indices, e.g. "48-67,31-35,4-12") pastes only the
 * convex hull of those face points and warps only those landmarks, so the
 * footage keeps its own eyes, blinks and brows (hf::render::CompositorOptions).
 *
 * `face-eos` sets what happens when the face stream ends before the
 * background: `hold` keeps compositing the last face frame until the
 * background ends; `stop` ends the output (EOS) with the face. The output
 * always ends when the background does.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 -e clipsrc location=bg.mpg ! videoconvert ! landmarktrack ! c.background \
 *   ... ! hierrecon model=speaker.hface ! c.face \
 *   bgcompose name=c feather=10 ! videoconvert ! x264enc ! mp4mux ! filesink location=out.mp4
 * ]|
 */
#include "gstbgcompose.h"

#include "hierface/core/error.hpp"
#include "hierface/gst/frame_wrap.hpp"
#include "hierface/gst/i420_frame.hpp"
#include "hierface/gst/landmarks_meta.h"
#include "hierface/render/compositor.hpp"

#include <atomic>
#include <memory>
#include <mutex>

GST_DEBUG_CATEGORY_STATIC(bg_compose_debug);
#define GST_CAT_DEFAULT bg_compose_debug

namespace {

enum { PROP_0, PROP_FEATHER, PROP_WARP_BACKGROUND, PROP_SCALE_FIT, PROP_FACE_EOS, PROP_PASSED_THROUGH,
       PROP_FOLDED_FRAMES, PROP_REGION, PROP_COLOUR_MATCH, PROP_FADE_BY_CONFIDENCE };

enum class FaceEos { Hold = 0, Stop = 1 };

constexpr int kMaxFeather = 1000;

#define BG_FORMATS "{ BGR, RGB, BGRx, RGBx, xRGB, xBGR, BGRA, RGBA, ARGB, ABGR, I420 }"

GstStaticPadTemplate background_template = GST_STATIC_PAD_TEMPLATE(
    "background", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(BG_FORMATS)));
GstStaticPadTemplate face_template = GST_STATIC_PAD_TEMPLATE(
    "face", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE("RGBA")));
GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(BG_FORMATS)));

GType bg_compose_face_eos_get_type()
{
    static GType type = 0;
    static const GEnumValue values[] = {
        {static_cast<gint>(FaceEos::Hold), "keep compositing the last face until the background ends", "hold"},
        {static_cast<gint>(FaceEos::Stop), "end the output (EOS) when the face ends", "stop"},
        {0, nullptr, nullptr}};
    if (g_once_init_enter(&type)) g_once_init_leave(&type, g_enum_register_static("GstBgComposeFaceEos", values));
    return type;
}

struct Settings {
    hf::render::CompositorOptions compositor;  // feather, warpBackground, scaleFit
    FaceEos faceEos = FaceEos::Hold;
    bool fadeByConfidence = false;  // the background meta's confidence is the paste's opacity
    std::string region;  // the `region` property's text; parsed into compositor.region in start()
};

struct BgComposePrivate {
    std::mutex lock;  // guards `settings` (property functions vs. the aggregate thread)
    Settings settings;
    // Aggregate thread only; created in start(), freed in stop().
    std::unique_ptr<hf::render::Compositor> compositor;
    cv::Mat yuv, bgBgr, outBgr, yuvRoi;  // I420 backgrounds go through BGR
    bool warned = false;
    // Read by the property getters from any thread.
    std::atomic<guint64> passedThrough{0}, folded{0};
};

bool landmarks_of(GstBuffer* buf, hf::Landmarks& out)
{
    HfLandmarksMeta* m = buf ? hf_buffer_get_landmarks_meta(buf) : nullptr;
    if (!m || m->n_points != hf::kNumLandmarks) return false;
    for (int i = 0; i < hf::kNumLandmarks; ++i) out.row(i) << m->points[2 * i], m->points[2 * i + 1];
    return out.allFinite();
}

hf::render::ChannelOrder channel_order(GstVideoFormat f)
{
    switch (f) {
    case GST_VIDEO_FORMAT_RGB: case GST_VIDEO_FORMAT_RGBx: case GST_VIDEO_FORMAT_RGBA: return {0, 1, 2};
    case GST_VIDEO_FORMAT_xRGB: case GST_VIDEO_FORMAT_ARGB: return {1, 2, 3};
    case GST_VIDEO_FORMAT_xBGR: case GST_VIDEO_FORMAT_ABGR: return {3, 2, 1};
    default: return {2, 1, 0};  // BGR, BGRx, BGRA and the internal BGR of I420
    }
}

void add_output_landmarks(GstBuffer* out, const hf::Landmarks& p, gfloat confidence, const gchar* method)
{
    gfloat xy[2 * hf::kNumLandmarks];
    for (int i = 0; i < hf::kNumLandmarks; ++i) {
        xy[2 * i] = static_cast<gfloat>(p(i, 0));
        xy[2 * i + 1] = static_cast<gfloat>(p(i, 1));
    }
    hf_buffer_add_landmarks_meta(out, xy, hf::kNumLandmarks, confidence, "ibug68", method);
}

}  // namespace

struct _GstBgCompose {
    GstVideoAggregator parent;
    GstVideoAggregatorPad* background;  // owned by the element (always pads)
    GstVideoAggregatorPad* face;
    BgComposePrivate* priv;
};

G_DEFINE_TYPE(GstBgCompose, gst_bg_compose, GST_TYPE_VIDEO_AGGREGATOR);
GST_ELEMENT_REGISTER_DEFINE(bgcompose, "bgcompose", GST_RANK_NONE, GST_TYPE_BG_COMPOSE);

static void gst_bg_compose_set_property(GObject* object, guint id, const GValue* value, GParamSpec* pspec)
{
    auto* self = GST_BG_COMPOSE(object);
    std::lock_guard<std::mutex> guard(self->priv->lock);
    Settings& s = self->priv->settings;
    switch (id) {
    case PROP_FEATHER: s.compositor.feather = g_value_get_int(value); break;
    case PROP_WARP_BACKGROUND: s.compositor.warpBackground = g_value_get_boolean(value); break;
    case PROP_SCALE_FIT: s.compositor.scaleFit = g_value_get_boolean(value); break;
    case PROP_COLOUR_MATCH: s.compositor.matchColour = g_value_get_boolean(value); break;
    case PROP_FADE_BY_CONFIDENCE: s.fadeByConfidence = g_value_get_boolean(value); break;
    case PROP_FACE_EOS:
        s.faceEos = static_cast<FaceEos>(g_value_get_enum(value));
        g_object_set(self->face, "repeat-after-eos", s.faceEos == FaceEos::Hold, nullptr);
        break;
    case PROP_REGION: s.region = g_value_get_string(value) ? g_value_get_string(value) : ""; break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
    }
}

static void gst_bg_compose_get_property(GObject* object, guint id, GValue* value, GParamSpec* pspec)
{
    auto* p = GST_BG_COMPOSE(object)->priv;
    std::lock_guard<std::mutex> guard(p->lock);
    const Settings& s = p->settings;
    switch (id) {
    case PROP_FEATHER: g_value_set_int(value, s.compositor.feather); break;
    case PROP_WARP_BACKGROUND: g_value_set_boolean(value, s.compositor.warpBackground); break;
    case PROP_SCALE_FIT: g_value_set_boolean(value, s.compositor.scaleFit); break;
    case PROP_COLOUR_MATCH: g_value_set_boolean(value, s.compositor.matchColour); break;
    case PROP_FADE_BY_CONFIDENCE: g_value_set_boolean(value, s.fadeByConfidence); break;
    case PROP_FACE_EOS: g_value_set_enum(value, static_cast<gint>(s.faceEos)); break;
    case PROP_PASSED_THROUGH: g_value_set_uint64(value, p->passedThrough.load()); break;
    case PROP_FOLDED_FRAMES: g_value_set_uint64(value, p->folded.load()); break;
    case PROP_REGION: g_value_set_string(value, s.region.c_str()); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
    }
}

static gboolean gst_bg_compose_start(GstAggregator* agg)
{
    auto* self = GST_BG_COMPOSE(agg);
    auto* p = self->priv;
    hf::render::CompositorOptions o;
    try {
        {
            std::lock_guard<std::mutex> guard(p->lock);
            p->settings.compositor.region = hf::render::parseRegion(p->settings.region);
            o = p->settings.compositor;
        }
        p->compositor = std::make_unique<hf::render::Compositor>(o);
    } catch (const std::exception& e) {
        GST_ELEMENT_ERROR(self, LIBRARY, SETTINGS, ("%s", e.what()), (nullptr));
        return FALSE;
    }
    p->passedThrough = 0;
    p->folded = 0;
    p->warned = false;
    return GST_AGGREGATOR_CLASS(gst_bg_compose_parent_class)->start(agg);
}

static gboolean gst_bg_compose_stop(GstAggregator* agg)
{
    auto* p = GST_BG_COMPOSE(agg)->priv;
    p->compositor.reset();
    p->yuv.release();
    p->bgBgr.release();
    p->outBgr.release();
    p->yuvRoi.release();
    return GST_AGGREGATOR_CLASS(gst_bg_compose_parent_class)->stop(agg);
}

// The face pad takes RGBA of any size and rate, whatever downstream wants:
// GstVideoAggregator's default would restrict it to the output caps.
static gboolean gst_bg_compose_sink_query(GstAggregator* agg, GstAggregatorPad* pad, GstQuery* query)
{
    auto* self = GST_BG_COMPOSE(agg);
    if (GST_VIDEO_AGGREGATOR_PAD(pad) == self->face) {
        if (GST_QUERY_TYPE(query) == GST_QUERY_CAPS) {
            GstCaps* filter = nullptr;
            gst_query_parse_caps(query, &filter);
            GstCaps* templ = gst_pad_get_pad_template_caps(GST_PAD(pad));
            GstCaps* caps = filter ? gst_caps_intersect_full(filter, templ, GST_CAPS_INTERSECT_FIRST) : gst_caps_ref(templ);
            gst_query_set_caps_result(query, caps);
            gst_caps_unref(caps);
            gst_caps_unref(templ);
            return TRUE;
        }
        if (GST_QUERY_TYPE(query) == GST_QUERY_ACCEPT_CAPS) {
            GstCaps* caps = nullptr;
            gst_query_parse_accept_caps(query, &caps);
            GstCaps* templ = gst_pad_get_pad_template_caps(GST_PAD(pad));
            gst_query_set_accept_caps_result(query, gst_caps_is_subset(caps, templ));
            gst_caps_unref(templ);
            return TRUE;
        }
    }
    return GST_AGGREGATOR_CLASS(gst_bg_compose_parent_class)->sink_query(agg, pad, query);
}

// Output caps are the background's, so wait for them.
static GstFlowReturn gst_bg_compose_update_src_caps(GstAggregator* agg, GstCaps* caps, GstCaps** ret)
{
    auto* self = GST_BG_COMPOSE(agg);
    GST_OBJECT_LOCK(self);
    const bool known = self->background->info.finfo &&
                       GST_VIDEO_INFO_FORMAT(&self->background->info) != GST_VIDEO_FORMAT_UNKNOWN;
    GST_OBJECT_UNLOCK(self);
    if (!known) return GST_AGGREGATOR_FLOW_NEED_DATA;
    return GST_AGGREGATOR_CLASS(gst_bg_compose_parent_class)->update_src_caps(agg, caps, ret);
}

static GstCaps* gst_bg_compose_update_caps(GstVideoAggregator* vagg, GstCaps* downstream)
{
    auto* self = GST_BG_COMPOSE(vagg);
    GST_OBJECT_LOCK(self);
    GstVideoInfo info = self->background->info;
    GST_OBJECT_UNLOCK(self);
    GstCaps* bg = gst_video_info_to_caps(&info);
    if (GST_VIDEO_INFO_FPS_N(&info) <= 0) {
        // GstVideoAggregator needs a frame duration; 25 fps is its own default.
        GST_WARNING_OBJECT(self, "background has no fixed frame rate; producing 25 fps");
        gst_caps_set_simple(bg, "framerate", GST_TYPE_FRACTION, 25, 1, nullptr);
    }
    GstCaps* out = gst_caps_intersect(bg, downstream);
    gst_caps_unref(bg);
    GST_DEBUG_OBJECT(self, "output caps %" GST_PTR_FORMAT, out);
    return out;
}

// No output before the background starts; EOS when it ends, or with the
// face when face-eos=stop.
static GstFlowReturn gst_bg_compose_create_output_buffer(GstVideoAggregator* vagg, GstBuffer** outbuf)
{
    auto* self = GST_BG_COMPOSE(vagg);
    *outbuf = nullptr;
    if (!gst_video_aggregator_pad_has_current_buffer(self->background))
        return gst_aggregator_pad_is_eos(GST_AGGREGATOR_PAD(self->background)) ? GST_FLOW_EOS : GST_FLOW_OK;
    FaceEos mode;
    {
        std::lock_guard<std::mutex> guard(self->priv->lock);
        mode = self->priv->settings.faceEos;
    }
    if (mode == FaceEos::Stop && !gst_video_aggregator_pad_has_current_buffer(self->face) &&
        gst_aggregator_pad_is_eos(GST_AGGREGATOR_PAD(self->face))) {
        GST_INFO_OBJECT(self, "face stream ended and face-eos=stop: ending the output");
        return GST_FLOW_EOS;
    }
    return GST_VIDEO_AGGREGATOR_CLASS(gst_bg_compose_parent_class)->create_output_buffer(vagg, outbuf);
}

// Copies the background; its own landmarks (if any) go to `keep` for the
// output meta, attached once the output frame is unmapped (a mapped buffer
// is not writable).
static void pass_through(GstBgCompose* self, GstVideoFrame* bg, GstVideoFrame* out, const char* why,
                         HfLandmarksMeta** keep)
{
    auto* p = self->priv;
    gst_video_frame_copy(out, bg);
    const guint64 n = ++p->passedThrough;
    if (!p->warned) {
        p->warned = true;
        GST_WARNING_OBJECT(self, "%s: the background passes through unchanged (counted in passed-through)", why);
    } else {
        GST_LOG_OBJECT(self, "%s (%" G_GUINT64_FORMAT " frames passed through)", why, n);
    }
    *keep = hf_buffer_get_landmarks_meta(bg->buffer);
}

static GstFlowReturn gst_bg_compose_aggregate_frames(GstVideoAggregator* vagg, GstBuffer* outbuf)
{
    auto* self = GST_BG_COMPOSE(vagg);
    auto* p = self->priv;
    GstVideoFrame* bg = gst_video_aggregator_pad_get_prepared_frame(self->background);
    GstVideoFrame* face = gst_video_aggregator_pad_get_prepared_frame(self->face);
    if (!bg) return GST_FLOW_OK;  // a gap buffer: nothing to show

    GstVideoFrame out;
    if (!gst_video_frame_map(&out, &vagg->info, outbuf, GST_MAP_WRITE)) {
        GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Could not map the output buffer."), (nullptr));
        return GST_FLOW_ERROR;
    }
    hf::Landmarks bgLm, faceShape, outShape;
    HfLandmarksMeta* keep = nullptr;
    bool composited = false;
    GstFlowReturn ret = GST_FLOW_OK;
    if (GST_BUFFER_FLAG_IS_SET(bg->buffer, GST_BUFFER_FLAG_CORRUPTED)) {
        // Grey garbage decoded without its reference frames (clipsrc marks
        // them): whatever landmarks it carries, it has no face to replace.
        pass_through(self, bg, &out, "background frame marked corrupted (not decodable)", &keep);
    } else if (!landmarks_of(bg->buffer, bgLm)) {
        pass_through(self, bg, &out, "background frame without landmarks", &keep);
    } else if (!face || !landmarks_of(face->buffer, faceShape)) {
        pass_through(self, bg, &out, face ? "face frame without its shape meta" : "no face frame at this time", &keep);
    } else {
        hf::render::CompositorOptions o;
        double opacity = 1.0;
        {
            std::lock_guard<std::mutex> guard(p->lock);
            o = p->settings.compositor;
            if (p->settings.fadeByConfidence) opacity = hf_buffer_get_landmarks_meta(bg->buffer)->confidence;
        }
        try {
            if (o.feather != p->compositor->options().feather ||
                o.warpBackground != p->compositor->options().warpBackground ||
                o.scaleFit != p->compositor->options().scaleFit ||
                o.matchColour != p->compositor->options().matchColour)
                p->compositor->setOptions(o);
            const cv::Mat faceMat = hf::gst::wrapFrame(face);
            const GstVideoFormat fmt = GST_VIDEO_FRAME_FORMAT(bg);
            hf::render::ComposeResult r;
            if (fmt == GST_VIDEO_FORMAT_I420) {
                if (GST_VIDEO_FRAME_WIDTH(bg) % 2 || GST_VIDEO_FRAME_HEIGHT(bg) % 2)
                    throw hf::InvalidArgument("An I420 background needs an even width and height; "
                                              "convert it to BGR with videoconvert before bgcompose.");
                hf::gst::i420ToBgr(bg, p->yuv, p->bgBgr);
                r = p->compositor->compose(p->bgBgr, bgLm, faceMat, faceShape, p->outBgr, {}, opacity);
                gst_video_frame_copy(&out, bg);  // outside r.touched stays bit-identical
                const cv::Rect t = hf::gst::evenAligned(r.touched, p->bgBgr.size());
                if (!t.empty()) hf::gst::writeBgrRegionToI420(p->outBgr, t, p->yuvRoi, &out);
            } else {
                const cv::Mat bgMat = hf::gst::wrapFrame(bg);
                cv::Mat outMat = hf::gst::wrapFrame(&out);
                r = p->compositor->compose(bgMat, bgLm, faceMat, faceShape, outMat, channel_order(fmt), opacity);
            }
            if (r.folded) {
                ++p->folded;
                GST_DEBUG_OBJECT(self, "background warp would fold at %" GST_TIME_FORMAT "; not warped",
                                 GST_TIME_ARGS(GST_BUFFER_PTS(outbuf)));
            }
            outShape = r.shape;
            composited = true;
        } catch (const std::exception& e) {
            GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Compositing the frame at %" GST_TIME_FORMAT " failed: %s",
                                                     GST_TIME_ARGS(GST_BUFFER_PTS(outbuf)), e.what()), (nullptr));
            ret = GST_FLOW_ERROR;
        }
    }
    gst_video_frame_unmap(&out);
    if (composited) {
        add_output_landmarks(outbuf, outShape, 1.0f, "bgcompose");
    } else if (keep && keep->n_points == hf::kNumLandmarks) {
        hf_buffer_add_landmarks_meta(outbuf, keep->points, keep->n_points, keep->confidence,
                                     g_quark_to_string(keep->scheme), g_quark_to_string(keep->method));
    }
    return ret;
}

static void gst_bg_compose_finalize(GObject* object)
{
    delete GST_BG_COMPOSE(object)->priv;
    G_OBJECT_CLASS(gst_bg_compose_parent_class)->finalize(object);
}

static void gst_bg_compose_class_init(GstBgComposeClass* klass)
{
    GST_DEBUG_CATEGORY_INIT(bg_compose_debug, "bgcompose", 0, "hierface background addition");
    auto* gobject = G_OBJECT_CLASS(klass);
    auto* element = GST_ELEMENT_CLASS(klass);
    auto* agg = GST_AGGREGATOR_CLASS(klass);
    auto* vagg = GST_VIDEO_AGGREGATOR_CLASS(klass);
    gobject->set_property = gst_bg_compose_set_property;
    gobject->get_property = gst_bg_compose_get_property;
    gobject->finalize = gst_bg_compose_finalize;

    const hf::render::CompositorOptions d;
    const auto flags = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS);
    const auto playing = static_cast<GParamFlags>(flags | GST_PARAM_MUTABLE_PLAYING);
    const auto readOnly = static_cast<GParamFlags>(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS);
    g_object_class_install_property(gobject, PROP_FEATHER,
        g_param_spec_int("feather", "Feather", "Linear blend over this many face-image pixels inward from the "
                         "face mask border (0 = hard edge)", 0, kMaxFeather, d.feather, playing));
    g_object_class_install_property(gobject, PROP_WARP_BACKGROUND,
        g_param_spec_boolean("warp-background", "Warp background",
                             "Warp the background from its landmarks to the fitted face shape", d.warpBackground,
                             playing));
    g_object_class_install_property(gobject, PROP_SCALE_FIT,
        g_param_spec_boolean("scale-fit", "Scale fit",
                             "Fit scale as well as rotation and translation (footage at another size than the "
                             "model's; render the face at that size with hierrecon width/height)", d.scaleFit,
                             playing));
    g_object_class_install_property(gobject, PROP_COLOUR_MATCH,
        g_param_spec_boolean("colour-match", "Colour match",
                             "Fit the face's brightness, contrast and tint to the footage's skin along the inside of "
                             "the paste border (footage under other light than the model's)", d.matchColour,
                             playing));
    g_object_class_install_property(gobject, PROP_FADE_BY_CONFIDENCE,
        g_param_spec_boolean("fade-by-confidence", "Fade by confidence",
                             "Paste with the background landmarks' confidence (0..1) as the opacity, warp included "
                             "(fades before head turns the model cannot follow)", FALSE, playing));
    g_object_class_install_property(gobject, PROP_FACE_EOS,
        g_param_spec_enum("face-eos", "Face EOS", "What to do when the face stream ends before the background",
                          bg_compose_face_eos_get_type(), static_cast<gint>(FaceEos::Hold),
                          static_cast<GParamFlags>(flags | GST_PARAM_MUTABLE_READY)));
    g_object_class_install_property(gobject, PROP_REGION,
        g_param_spec_string("region", "Region",
                            "Paste only the convex hull of these face landmarks and warp only them, e.g. "
                            "\"48-67,31-35,4-12\" (model 2's mouth node; hierface redub --print-region prints a "
                            "model's); empty or \"face\": the whole face", "",
                            static_cast<GParamFlags>(flags | GST_PARAM_MUTABLE_READY)));
    g_object_class_install_property(gobject, PROP_PASSED_THROUGH,
        g_param_spec_uint64("passed-through", "Passed through",
                            "Background frames output unchanged (no landmarks, or no face at their time)", 0,
                            G_MAXUINT64, 0, readOnly));
    g_object_class_install_property(gobject, PROP_FOLDED_FRAMES,
        g_param_spec_uint64("folded-frames", "Folded frames",
                            "Frames composited without the background warp because it would fold", 0, G_MAXUINT64,
                            0, readOnly));

    gst_element_class_add_static_pad_template_with_gtype(element, &background_template, GST_TYPE_VIDEO_AGGREGATOR_PAD);
    gst_element_class_add_static_pad_template_with_gtype(element, &face_template, GST_TYPE_VIDEO_AGGREGATOR_PAD);
    gst_element_class_add_static_pad_template_with_gtype(element, &src_template, GST_TYPE_AGGREGATOR_PAD);
    gst_element_class_set_static_metadata(element, "Talking-head background addition", "Filter/Editor/Video/Compositor",
                                          "Fits, feathers and pastes a synthetic face into background footage "
                                          "with tracked landmarks", "hierface project");

    agg->start = GST_DEBUG_FUNCPTR(gst_bg_compose_start);
    agg->stop = GST_DEBUG_FUNCPTR(gst_bg_compose_stop);
    agg->sink_query = GST_DEBUG_FUNCPTR(gst_bg_compose_sink_query);
    agg->update_src_caps = GST_DEBUG_FUNCPTR(gst_bg_compose_update_src_caps);
    vagg->update_caps = GST_DEBUG_FUNCPTR(gst_bg_compose_update_caps);
    vagg->create_output_buffer = GST_DEBUG_FUNCPTR(gst_bg_compose_create_output_buffer);
    vagg->aggregate_frames = GST_DEBUG_FUNCPTR(gst_bg_compose_aggregate_frames);
    gst_type_mark_as_plugin_api(bg_compose_face_eos_get_type(), static_cast<GstPluginAPIFlags>(0));
}

static void gst_bg_compose_init(GstBgCompose* self)
{
    self->priv = new BgComposePrivate();
    auto* klass = GST_ELEMENT_GET_CLASS(self);
    auto make_pad = [&](const char* name) {
        auto* pad = GST_VIDEO_AGGREGATOR_PAD(g_object_new(GST_TYPE_VIDEO_AGGREGATOR_PAD, "name", name, "direction",
                                                          GST_PAD_SINK, "template",
                                                          gst_element_class_get_pad_template(klass, name), nullptr));
        gst_element_add_pad(GST_ELEMENT(self), GST_PAD(pad));
        return pad;
    };
    self->background = make_pad("background");
    self->face = make_pad("face");
    g_object_set(self->face, "repeat-after-eos", TRUE, nullptr);  // face-eos=hold
}
