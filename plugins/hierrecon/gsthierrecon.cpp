/**
 * SECTION:element-hierrecon
 * @title: hierrecon
 *
 * Renders the face of a speaker model (thesis §9.1–9.3,
 * hf::render::Reconstructor) from appearance parameters
 * (`application/x-hierface-params`, params_caps.hpp: 50 Hz from keyframesrc or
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
#include "gsthierrecon-private.h"

#include "hierface/core/error.hpp"
#include "hierface/render/footage_scale.hpp"

#include <cmath>

GST_DEBUG_CATEGORY(hier_recon_debug);
#define GST_CAT_DEFAULT hier_recon_debug

namespace {

enum { PROP_0, PROP_MODEL, PROP_KEYFRAMES, PROP_BLINK, PROP_SEED, PROP_UNSHARP, PROP_PARENT_APPROXIMATION,
       PROP_PARENT_DETAIL, PROP_WIDTH, PROP_HEIGHT, PROP_NON_FINITE, PROP_CLAMPED };

constexpr int kMaxSize = 16384;

#define HR_VIDEO_CAPS                                                                          \
    "video/x-raw, format = (string) RGBA, width = (int) [ 1, 16384 ], height = (int) [ 1, 16384 ], " \
    "framerate = (fraction) [ 1/1, 1000/1 ], pixel-aspect-ratio = (fraction) 1/1"

GstStaticPadTemplate sink_template =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS(HF_PARAMS_CAPS_TEMPLATE));
GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS(HR_VIDEO_CAPS));

// The output size: the canvas, or scaled to `width`/`height` (one of them
// 0: the other keeps the canvas' aspect ratio).
cv::Size output_size(cv::Size canvas, int width, int height)
{
    if (width <= 0 && height <= 0) return canvas;
    if (width <= 0) width = std::max(1, int(std::lround(double(canvas.width) * height / canvas.height)));
    if (height <= 0) height = std::max(1, int(std::lround(double(canvas.height) * width / canvas.width)));
    return {width, height};
}

}  // namespace

G_DEFINE_TYPE(GstHierRecon, gst_hier_recon, GST_TYPE_ELEMENT);
GST_ELEMENT_REGISTER_DEFINE(hierrecon, "hierrecon", GST_RANK_NONE, GST_TYPE_HIER_RECON);

// ---- setup --------------------------------------------------------------

// Loads the model, the keyframes and the reconstructor; posts an ERROR.
static gboolean gst_hier_recon_start(GstHierRecon* self)
{
    HierReconPrivate* p = self->priv;
    hier_recon_reset_stream(p);
    p->nonFinite = 0;
    p->clamped = 0;
    const HierReconSettings s = p->settings.copy();  // properties may change while the files load
    if (s.model.empty()) {
        GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("No model set: hierrecon needs model=PATH."), (nullptr));
        return FALSE;
    }
    int modelDims = 0;  // every node's modes
    const auto load = [&] {
        const hf::gst::SpeakerModelFile m = hf::gst::sharedSpeakerModel(GST_OBJECT(self), s.model);
        p->model = m.model;
        p->modelId = m.modelId;
        p->recon = std::make_unique<hf::render::Reconstructor>(p->model, s.recon);
        const std::vector<hf::animation::ParamsNode> nodes = hf::animation::paramsNodes(*p->model);
        for (const auto& n : nodes) modelDims += int(n.standardDeviations.size());
        p->params = std::make_unique<hf::animation::ParamsCleaner>(nodes, hf::animation::kParamLimitSd);
    };
    if (!hf::gst::loadOrPost(GST_ELEMENT(self), load, GST_RESOURCE_ERROR_OPEN_READ, GST_RESOURCE_ERROR_READ,
                             "model=" + s.model))
        return FALSE;
    std::vector<std::string> warnings;
    try {
        namespace syn = hf::animation;
        p->keyframes.reset();
        if (!s.keyframes.empty() || s.blink || s.seed >= 0) {
            syn::Keyframes kf =
                syn::openKeyframes(s.keyframes, syn::targetsFromModel(*p->model), {}, s.blink, s.seed, "blink property");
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
    // An output of another size is drawn at its size (one warp from the
    // shape-free texture, as sharp as the texture allows, its landmarks the
    // canvas's rescaled pixel centre to pixel centre) instead of drawn at the
    // model's size and resized; only sizes beyond the reconstructor's range
    // of render scales are resized.
    {
        const cv::Size c = p->recon->canvasSize();
        const double sx = double(p->outSize.width) / c.width, sy = double(p->outSize.height) / c.height;
        if (p->outSize != c && hf::render::renderScaleInRange(sx) && hf::render::renderScaleInRange(sy))
            p->recon->setRenderSize(p->outSize);
    }
    GstCaps* caps = gst_caps_new_simple("video/x-raw", "format", G_TYPE_STRING, "RGBA", "width", G_TYPE_INT,
                                        p->outSize.width, "height", G_TYPE_INT, p->outSize.height, "framerate",
                                        GST_TYPE_FRACTION_RANGE, 1, 1, 1000, 1, "pixel-aspect-ratio",
                                        GST_TYPE_FRACTION, 1, 1, nullptr);
    p->answers.setSrcCaps(caps);
    gst_caps_unref(caps);
    // Parameters of model nodes: at most every node's modes.
    caps = gst_caps_from_string(HF_PARAMS_CAPS_TEMPLATE);
    gst_caps_set_simple(caps, "dims", GST_TYPE_INT_RANGE, 1, std::max(modelDims, 2), nullptr);
    p->answers.setSinkCaps(caps);
    gst_caps_unref(caps);
    GST_INFO_OBJECT(self, "model %s (id %s): %zu nodes, canvas %dx%d, output %dx%d, %s", s.model.c_str(),
                    p->modelId.c_str(), p->model->nodes.size(), p->recon->canvasSize().width,
                    p->recon->canvasSize().height, p->outSize.width, p->outSize.height,
                    p->keyframes ? "animated" : "no animation");
    return TRUE;
}

static void gst_hier_recon_stop(GstHierRecon* self)
{
    HierReconPrivate* p = self->priv;
    p->answers.clear();
    hier_recon_reset_stream(p);
    p->recon.reset();
    p->params.reset();
    p->keyframes.reset();
    p->model.reset();
    p->face = hf::render::FaceRender();
}

// ---- GObject / GstElement -----------------------------------------------

static GstStateChangeReturn gst_hier_recon_change_state(GstElement* element, GstStateChange transition)
{
    auto* self = GST_HIER_RECON(element);
    return hf::gst::changeModelState(element, transition, GST_ELEMENT_CLASS(gst_hier_recon_parent_class),
                                     [self] { return gst_hier_recon_start(self); },
                                     [self] { gst_hier_recon_stop(self); });
}

static void gst_hier_recon_set_property(GObject* object, guint id, const GValue* v, GParamSpec* pspec)
{
    GST_HIER_RECON(object)->priv->settings.with([&](HierReconSettings& s) {
    switch (id) {
    case PROP_MODEL: s.model = g_value_get_string(v) ? g_value_get_string(v) : ""; break;
    case PROP_KEYFRAMES: s.keyframes = g_value_get_string(v) ? g_value_get_string(v) : ""; break;
    case PROP_BLINK: s.blink = g_value_get_boolean(v); break;
    case PROP_SEED: s.seed = g_value_get_int64(v); break;
    case PROP_UNSHARP: s.recon.unsharp = g_value_get_boolean(v); break;
    case PROP_PARENT_APPROXIMATION: s.recon.parentApproximation = g_value_get_boolean(v); break;
    case PROP_PARENT_DETAIL: s.recon.parentDetailSigma = g_value_get_double(v); break;
    case PROP_WIDTH: s.width = g_value_get_int(v); break;
    case PROP_HEIGHT: s.height = g_value_get_int(v); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec); break;
    }
    });
}

static void gst_hier_recon_get_property(GObject* object, guint id, GValue* v, GParamSpec* pspec)
{
    auto* p = GST_HIER_RECON(object)->priv;
    p->settings.with([&](const HierReconSettings& s) {
    switch (id) {
    case PROP_MODEL: g_value_set_string(v, s.model.empty() ? nullptr : s.model.c_str()); break;
    case PROP_KEYFRAMES: g_value_set_string(v, s.keyframes.empty() ? nullptr : s.keyframes.c_str()); break;
    case PROP_BLINK: g_value_set_boolean(v, s.blink); break;
    case PROP_SEED: g_value_set_int64(v, s.seed); break;
    case PROP_UNSHARP: g_value_set_boolean(v, s.recon.unsharp); break;
    case PROP_PARENT_APPROXIMATION: g_value_set_boolean(v, s.recon.parentApproximation); break;
    case PROP_PARENT_DETAIL: g_value_set_double(v, s.recon.parentDetailSigma); break;
    case PROP_WIDTH: g_value_set_int(v, s.width); break;
    case PROP_HEIGHT: g_value_set_int(v, s.height); break;
    case PROP_NON_FINITE: g_value_set_uint64(v, p->nonFinite.load()); break;
    case PROP_CLAMPED: g_value_set_uint64(v, p->clamped.load()); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec); break;
    }
    });
}

static void gst_hier_recon_finalize(GObject* object)
{
    auto* p = GST_HIER_RECON(object)->priv;
    gst_clear_buffer(&p->last);
    delete p;
    G_OBJECT_CLASS(gst_hier_recon_parent_class)->finalize(object);
}

static void gst_hier_recon_init(GstHierRecon* self)
{
    self->priv = new HierReconPrivate();
    gst_segment_init(&self->priv->segment, GST_FORMAT_TIME);
    gst_video_info_init(&self->priv->info);
    hf::gst::addFilterPads(GST_ELEMENT(self), &sink_template, &src_template, {GST_DEBUG_FUNCPTR(hier_recon_chain),
                           GST_DEBUG_FUNCPTR(hier_recon_sink_event), GST_DEBUG_FUNCPTR(hier_recon_sink_query),
                           GST_DEBUG_FUNCPTR(hier_recon_src_query)}, true, &self->sinkpad, &self->srcpad);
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
            -1, G_MAXINT64, kHierReconDefaultSeed, flags));
    g_object_class_install_property(gobject, PROP_UNSHARP,
        g_param_spec_boolean("unsharp", "Unsharp", "Sharpen the face with the unsharp mask of thesis eq. 9.7",
                             d.unsharp, flags));
    g_object_class_install_property(gobject, PROP_PARENT_APPROXIMATION,
        g_param_spec_boolean("parent-approximation", "Parent approximation",
            "Project the merged texture through the root's colour models (removes seams between regions)",
            d.parentApproximation, flags));
    g_object_class_install_property(gobject, PROP_PARENT_DETAIL,
        g_param_spec_double("parent-detail", "Parent detail",
            "Sigma (px of the root's frame) of the high-pass that keeps the fine luminance the parent approximation "
            "drops, away from the regions' borders; 0 = the thesis's plain projection",
            0.0, 16.0, d.parentDetailSigma, flags));
    g_object_class_install_property(gobject, PROP_WIDTH,
        g_param_spec_int("width", "Width",
            "Output width in pixels (0: the model's canvas width, or kept in proportion to height); the face "
            "is drawn at the output's size, not resized", 0, kMaxSize, 0,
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
