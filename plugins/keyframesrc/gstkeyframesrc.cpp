/**
 * SECTION:element-keyframesrc
 * @title: keyframesrc
 *
 * Plays a keyframe file (docs/file-formats.md, "Keyframe files": keys per
 * node and mode in s.d., presets such as blink or brow-raise, automatic
 * blinking) as appearance parameters of the model's nodes, one 20 ms frame
 * per buffer (`application/x-hierface-params`, see params_caps.hpp). Values
 * are the keyframes' s.d. times each mode's standard deviation in `model`;
 * presets pick their mode and sign from the model's mode meanings.
 *
 * Frame i has PTS i/50 s and lasts 1/50 s. The stream ends (EOS) after
 * `duration` seconds: by default the last key + 1 s, or never when the file
 * has no keys and only blinks. The source is not live and seeks in TIME
 * (to the first frame at or after the seek position; forward rates only).
 *
 * The model and keyframe file are read on READY→PAUSED. A missing or
 * unreadable file, or a keyframe file with an error (reported as
 * FILE:LINE: path: sentence), is a RESOURCE error; values beyond the ±3 s.d.
 * limit are clamped and posted as one WARNING message listing them.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 keyframesrc model=speaker.hface keyframes=data/keyframes/blink.json ! fakesink dump=true
 * gst-launch-1.0 keyframesrc model=speaker.hface blink=true seed=7 duration=10 nodes=eye_l,eye_r ! fakesink
 * ]|
 */
#include "gstkeyframesrc.h"

#include "hierface/core/error.hpp"
#include "hierface/gst/params_caps.hpp"
#include "hierface/gst/model_element.hpp"
#include "hierface/animation/keyframe_player.hpp"

#include <cmath>
#include <memory>
#include <string>

GST_DEBUG_CATEGORY_STATIC(keyframe_src_debug);
#define GST_CAT_DEFAULT keyframe_src_debug

namespace {

enum { PROP_0, PROP_KEYFRAMES, PROP_MODEL, PROP_BLINK, PROP_SEED, PROP_DURATION, PROP_NODES, PROP_IGNORE_MISSING };

constexpr double kDefaultDuration = -1.0;
constexpr gint64 kDefaultSeed = -1;

struct Settings {
    std::string keyframes, model, nodes;
    bool blink = false;
    gint64 seed = kDefaultSeed;
    double duration = kDefaultDuration;
    bool ignoreMissing = false;
};

GstStaticPadTemplate src_template =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS(HF_PARAMS_CAPS_TEMPLATE));

std::vector<std::string> splitNodes(const std::string& s)
{
    std::vector<std::string> out;
    size_t b = 0;
    while (b <= s.size()) {
        const size_t e = std::min(s.find(',', b), s.size());
        std::string n = s.substr(b, e - b);
        n.erase(0, n.find_first_not_of(' '));
        n.erase(n.find_last_not_of(' ') + 1);
        if (!n.empty()) out.push_back(n);
        b = e + 1;
    }
    return out;
}

}  // namespace

struct KeyframeSrcPrivate {
    hf::gst::LockedSettings<Settings> settings;  // property values, read on READY→PAUSED

    // Streaming state: built in start(), used by create/do_seek (stream lock) and freed in stop().
    std::unique_ptr<hf::animation::KeyframePlayer> player;
    hf::gst::ParamsFormat format;
    GstCaps* caps = nullptr;  // the fixed output caps; guarded by the object lock (read in get_caps)
    gint64 frame = 0;  // next frame to produce
};

struct _GstKeyframeSrc {
    GstBaseSrc parent;
    KeyframeSrcPrivate* priv;
};

G_DEFINE_TYPE(GstKeyframeSrc, gst_keyframe_src, GST_TYPE_BASE_SRC);
GST_ELEMENT_REGISTER_DEFINE(keyframesrc, "keyframesrc", GST_RANK_NONE, GST_TYPE_KEYFRAME_SRC);

static void gst_keyframe_src_set_property(GObject* object, guint id, const GValue* value, GParamSpec* pspec)
{
    GST_KEYFRAME_SRC(object)->priv->settings.with([&](Settings& s) {
    switch (id) {
    case PROP_KEYFRAMES: s.keyframes = g_value_get_string(value) ? g_value_get_string(value) : ""; break;
    case PROP_MODEL: s.model = g_value_get_string(value) ? g_value_get_string(value) : ""; break;
    case PROP_NODES: s.nodes = g_value_get_string(value) ? g_value_get_string(value) : ""; break;
    case PROP_BLINK: s.blink = g_value_get_boolean(value); break;
    case PROP_SEED: s.seed = g_value_get_int64(value); break;
    case PROP_DURATION: s.duration = g_value_get_double(value); break;
    case PROP_IGNORE_MISSING: s.ignoreMissing = g_value_get_boolean(value); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec); break;
    }
    });
}

static void gst_keyframe_src_get_property(GObject* object, guint id, GValue* value, GParamSpec* pspec)
{
    GST_KEYFRAME_SRC(object)->priv->settings.with([&](const Settings& s) {
    switch (id) {
    case PROP_KEYFRAMES: g_value_set_string(value, s.keyframes.empty() ? nullptr : s.keyframes.c_str()); break;
    case PROP_MODEL: g_value_set_string(value, s.model.empty() ? nullptr : s.model.c_str()); break;
    case PROP_NODES: g_value_set_string(value, s.nodes.empty() ? nullptr : s.nodes.c_str()); break;
    case PROP_BLINK: g_value_set_boolean(value, s.blink); break;
    case PROP_SEED: g_value_set_int64(value, s.seed); break;
    case PROP_DURATION: g_value_set_double(value, s.duration); break;
    case PROP_IGNORE_MISSING: g_value_set_boolean(value, s.ignoreMissing); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec); break;
    }
    });
}

// Start of frame i (also the stream time after i frames) at the params rate.
static GstClockTime frame_start(gint64 i)
{
    return gst_util_uint64_scale(guint64(i) * guint64(hf::gst::kParamsRateDen), GST_SECOND,
                                 guint64(hf::gst::kParamsRateNum));
}

// Loads the model and the keyframes into a player; throws hf::Error.
static std::unique_ptr<hf::animation::KeyframePlayer> build_player(GstObject* self, const Settings& s,
                                                                   std::string& modelId,
                                                                   std::vector<std::string>& warnings)
{
    namespace syn = hf::animation;
    std::vector<syn::KeyframeTarget> targets;
    {
        // Shared with hierrecon (and other keyframesrc) of the process.
        const hf::gst::SpeakerModelFile m = hf::gst::sharedSpeakerModel(self, s.model);
        targets = syn::targetsFromModel(*m.model);
        modelId = m.modelId;
    }
    syn::KeyframeOptions ko;
    ko.ignoreMissingNodes = s.ignoreMissing;
    syn::Keyframes kf = syn::openKeyframes(s.keyframes, std::move(targets), ko, s.blink, s.seed, "blink property");
    warnings = kf.warnings();
    syn::KeyframePlayerOptions po;
    po.nodes = splitNodes(s.nodes);
    po.duration = s.duration;
    po.rateNum = hf::gst::kParamsRateNum;
    po.rateDen = hf::gst::kParamsRateDen;
    return std::make_unique<syn::KeyframePlayer>(std::move(kf), po);
}

static gboolean gst_keyframe_src_start(GstBaseSrc* base)
{
    auto* self = GST_KEYFRAME_SRC(base);
    KeyframeSrcPrivate* p = self->priv;
    const Settings s = p->settings.copy();  // properties may change while the files load
    if (s.model.empty()) {
        GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("No model set: keyframesrc needs model=PATH."), (nullptr));
        return FALSE;
    }
    if (s.keyframes.empty() && !s.blink) {
        GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("Nothing to play: set keyframes=PATH and/or blink=true."),
                          (nullptr));
        return FALSE;
    }
    std::vector<std::string> warnings;
    try {
        std::string modelId;
        p->player = build_player(GST_OBJECT(self), s, modelId, warnings);
        p->format = hf::gst::ParamsFormat();
        const auto names = p->player->outputNames();
        const auto dims = p->player->outputDims();
        for (size_t i = 0; i < names.size(); ++i) p->format.nodes.push_back({names[i], dims[i]});
        p->format.modelId = modelId;
    } catch (const hf::IoError& e) {
        GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ, ("%s", e.what()), (nullptr));
        return FALSE;
    } catch (const hf::Error& e) {
        GST_ELEMENT_ERROR(self, RESOURCE, READ, ("%s", e.what()), (nullptr));
        return FALSE;
    } catch (const std::exception& e) {
        GST_ELEMENT_ERROR(self, LIBRARY, FAILED, ("keyframesrc failed to start: %s", e.what()), (nullptr));
        return FALSE;
    }
    if (!warnings.empty()) {
        std::string all;
        for (const auto& w : warnings) all += (all.empty() ? "" : "\n") + w;
        GST_ELEMENT_WARNING(self, RESOURCE, SETTINGS, ("%s", all.c_str()), (nullptr));
    }
    GstCaps* caps = hf::gst::makeParamsCaps(p->format);
    GST_OBJECT_LOCK(self);
    gst_caps_replace(&p->caps, caps);
    GST_OBJECT_UNLOCK(self);
    gst_caps_unref(caps);
    p->frame = 0;
    const gint64 n = p->player->frameCount();
    base->segment.duration = n < 0 ? GST_CLOCK_TIME_NONE : frame_start(n);
    GST_DEBUG_OBJECT(self, "caps %" GST_PTR_FORMAT ", %" G_GINT64_FORMAT " frames", p->caps, n);
    return TRUE;
}

static gboolean gst_keyframe_src_stop(GstBaseSrc* base)
{
    KeyframeSrcPrivate* p = GST_KEYFRAME_SRC(base)->priv;
    p->player.reset();
    GST_OBJECT_LOCK(base);
    gst_clear_caps(&p->caps);
    GST_OBJECT_UNLOCK(base);
    p->frame = 0;
    return TRUE;
}

static GstCaps* gst_keyframe_src_get_caps(GstBaseSrc* base, GstCaps* filter)
{
    KeyframeSrcPrivate* p = GST_KEYFRAME_SRC(base)->priv;
    GstCaps* caps = nullptr;
    GST_OBJECT_LOCK(base);
    if (p->caps) caps = gst_caps_ref(p->caps);
    GST_OBJECT_UNLOCK(base);
    if (!caps) caps = gst_pad_get_pad_template_caps(GST_BASE_SRC_PAD(base));
    if (filter) {
        GstCaps* c = gst_caps_intersect_full(filter, caps, GST_CAPS_INTERSECT_FIRST);
        gst_caps_unref(caps);
        caps = c;
    }
    return caps;
}

static gboolean gst_keyframe_src_is_seekable(GstBaseSrc*) { return TRUE; }

static gboolean gst_keyframe_src_do_seek(GstBaseSrc* base, GstSegment* segment)
{
    KeyframeSrcPrivate* p = GST_KEYFRAME_SRC(base)->priv;
    if (segment->rate < 0 || !p->player) return FALSE;  // no reverse playback
    p->frame = p->player->frameAt(double(segment->start) / GST_SECOND);
    segment->position = frame_start(p->frame);
    GST_DEBUG_OBJECT(base, "seek to frame %" G_GINT64_FORMAT, p->frame);
    return TRUE;
}

static GstFlowReturn gst_keyframe_src_create(GstBaseSrc* base, guint64, guint, GstBuffer** out)
{
    auto* self = GST_KEYFRAME_SRC(base);
    KeyframeSrcPrivate* p = self->priv;
    if (!p->player) return GST_FLOW_FLUSHING;
    const gint64 n = p->player->frameCount();
    const GstClockTime pts = frame_start(p->frame);
    if ((n >= 0 && p->frame >= n) || (GST_CLOCK_TIME_IS_VALID(base->segment.stop) && pts >= base->segment.stop))
        return GST_FLOW_EOS;
    const int dims = p->player->dims();
    GstBuffer* buf = gst_buffer_new_allocate(nullptr, gsize(dims) * sizeof(float), nullptr);
    GstMapInfo map;
    gst_buffer_map(buf, &map, GST_MAP_WRITE);
    try {
        p->player->frame(p->frame, reinterpret_cast<float*>(map.data));
    } catch (const std::exception& e) {
        gst_buffer_unmap(buf, &map);
        gst_buffer_unref(buf);
        GST_ELEMENT_ERROR(self, LIBRARY, FAILED, ("Keyframe evaluation failed: %s", e.what()), (nullptr));
        return GST_FLOW_ERROR;
    }
    gst_buffer_unmap(buf, &map);
    GST_BUFFER_PTS(buf) = pts;
    GST_BUFFER_DURATION(buf) = frame_start(p->frame + 1) - pts;
    GST_BUFFER_OFFSET(buf) = guint64(p->frame);
    GST_BUFFER_OFFSET_END(buf) = guint64(p->frame + 1);
    if (p->frame == 0) GST_BUFFER_FLAG_SET(buf, GST_BUFFER_FLAG_DISCONT);
    ++p->frame;
    *out = buf;
    return GST_FLOW_OK;
}

static gboolean gst_keyframe_src_query(GstBaseSrc* base, GstQuery* query)
{
    KeyframeSrcPrivate* p = GST_KEYFRAME_SRC(base)->priv;
    if (GST_QUERY_TYPE(query) == GST_QUERY_DURATION && p->player) {
        GstFormat fmt;
        gst_query_parse_duration(query, &fmt, nullptr);
        if (fmt == GST_FORMAT_TIME) {
            const gint64 n = p->player->frameCount();
            gst_query_set_duration(query, fmt, n < 0 ? -1 : gint64(frame_start(n)));
            return TRUE;
        }
    }
    return GST_BASE_SRC_CLASS(gst_keyframe_src_parent_class)->query(base, query);
}

static void gst_keyframe_src_finalize(GObject* object)
{
    auto* p = GST_KEYFRAME_SRC(object)->priv;
    gst_clear_caps(&p->caps);
    delete p;
    G_OBJECT_CLASS(gst_keyframe_src_parent_class)->finalize(object);
}

static void gst_keyframe_src_class_init(GstKeyframeSrcClass* klass)
{
    GST_DEBUG_CATEGORY_INIT(keyframe_src_debug, "keyframesrc", 0, "hierface keyframe animation source");
    auto* gobject = G_OBJECT_CLASS(klass);
    auto* element = GST_ELEMENT_CLASS(klass);
    auto* base = GST_BASE_SRC_CLASS(klass);
    gobject->set_property = gst_keyframe_src_set_property;
    gobject->get_property = gst_keyframe_src_get_property;
    gobject->finalize = gst_keyframe_src_finalize;
    const auto flags = GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY);

    g_object_class_install_property(gobject, PROP_KEYFRAMES,
        g_param_spec_string("keyframes", "Keyframes",
            "Keyframe file (JSON, docs/file-formats.md); optional when blink=true", nullptr, flags));
    g_object_class_install_property(gobject, PROP_MODEL,
        g_param_spec_string("model", "Model",
            "Speaker model (.hface, required): node s.d. and mode meanings", nullptr, flags));
    g_object_class_install_property(gobject, PROP_BLINK,
        g_param_spec_boolean("blink", "Blink",
            "Blink automatically (log-normal intervals, mean 4 s; also enabled by the file's auto-blink)", FALSE,
            flags));
    g_object_class_install_property(gobject, PROP_SEED,
        g_param_spec_int64("seed", "Seed",
            "Seed of automatic blinking (-1: the file's auto-blink seed, else 0); same seed, same blinks",
            -1, G_MAXINT64, kDefaultSeed, flags));
    g_object_class_install_property(gobject, PROP_DURATION,
        g_param_spec_double("duration", "Duration",
            "Seconds to play (-1: the last key + 1 s, or forever with only automatic blinking)", -1.0, 1e9,
            kDefaultDuration, flags));
    g_object_class_install_property(gobject, PROP_NODES,
        g_param_spec_string("nodes", "Nodes",
            "Comma list of nodes to output, in that order (default: every animated node, model order)", nullptr,
            flags));
    g_object_class_install_property(gobject, PROP_IGNORE_MISSING,
        g_param_spec_boolean("ignore-missing-nodes", "Ignore missing nodes",
            "Skip (with a warning) presets and tracks naming nodes the model lacks, instead of failing", FALSE,
            flags));

    gst_element_class_set_static_metadata(element, "Keyframe animation source", "Source/Generic",
        "Appearance parameters from keyframes, presets and automatic blinking", "hierface project");
    gst_element_class_add_static_pad_template(element, &src_template);

    base->start = GST_DEBUG_FUNCPTR(gst_keyframe_src_start);
    base->stop = GST_DEBUG_FUNCPTR(gst_keyframe_src_stop);
    base->get_caps = GST_DEBUG_FUNCPTR(gst_keyframe_src_get_caps);
    base->is_seekable = GST_DEBUG_FUNCPTR(gst_keyframe_src_is_seekable);
    base->do_seek = GST_DEBUG_FUNCPTR(gst_keyframe_src_do_seek);
    base->create = GST_DEBUG_FUNCPTR(gst_keyframe_src_create);
    base->query = GST_DEBUG_FUNCPTR(gst_keyframe_src_query);
}

static void gst_keyframe_src_init(GstKeyframeSrc* self)
{
    self->priv = new KeyframeSrcPrivate();
    gst_base_src_set_format(GST_BASE_SRC(self), GST_FORMAT_TIME);
    gst_base_src_set_live(GST_BASE_SRC(self), FALSE);
}
