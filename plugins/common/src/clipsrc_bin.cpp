/**
 * SECTION:element-clipsrc
 * @title: clipsrc
 *
 * Reads a media file (any container GStreamer can decode: .mpg, .mp4,
 * .mkv, .avi, .mov, .wav, ...) and exposes its first raw video stream on
 * the sometimes pad `video` and its first raw audio stream on the sometimes
 * pad `audio`. It is filesrc + decodebin with two fixes that every hierface
 * stage relies on:
 *
 * - every mpegpsdemux inside the decoder gets `ignore-scr=true`: following
 *   the SCR of GRID .mpg files makes the video PTS jump mid-clip and loses
 *   ≈400 audio samples (docs/platform.md);
 * - buffer timestamps of each stream are checked for contiguity (next PTS
 *   = PTS + duration within half a buffer); the first jump of each stream
 *   posts a GST_ELEMENT_WARNING naming the file and both timestamps;
 * - video frames a decoder could not decode (a clip cut mid-GOP starts with
 *   frames whose references are missing: libav shows them as mid grey, GRID
 *   bbizzn 12 of them) are marked GST_BUFFER_FLAG_CORRUPTED, and one
 *   GST_ELEMENT_WARNING gives their count (hierface/gst/concealed_frames.hpp).
 *
 * Further streams of a kind (a second audio track) are not exposed, and a
 * stream whose pad nobody links in pad-added (`clipsrc ! audioconvert ! …`
 * leaves `video` unlinked) is discarded. The bin handles decodebin's
 * asynchronous state change itself (async-handling): with GStreamer 1.22,
 * decodebin's late ASYNC_DONE otherwise made one gst-launch run in three
 * with an unlinked stream never post EOS. Downstream sinks still preroll.
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 clipsrc location=bbaf2n.mpg name=c c.video ! videoconvert ! autovideosink c.audio ! audioconvert ! autoaudiosink
 * gst-launch-1.0 clipsrc location=speech.wav ! audioconvert ! audioresample ! audio/x-raw,rate=16000,channels=1,format=F32LE ! mfcc ! fakesink
 * ]|
 */
#include "hierface/gst/clipsrc.h"
#include "hierface/gst/concealed_frames.hpp"

#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

GST_DEBUG_CATEGORY_STATIC(clip_src_debug);
#define GST_CAT_DEFAULT clip_src_debug

namespace {

enum { PROP_0, PROP_LOCATION };

GstStaticPadTemplate video_template =
    GST_STATIC_PAD_TEMPLATE("video", GST_PAD_SRC, GST_PAD_SOMETIMES, GST_STATIC_CAPS("video/x-raw(ANY)"));
GstStaticPadTemplate audio_template =
    GST_STATIC_PAD_TEMPLATE("audio", GST_PAD_SRC, GST_PAD_SOMETIMES, GST_STATIC_CAPS("audio/x-raw(ANY)"));

// Contiguity of one output stream; `expected` is where the next buffer
// should start.
struct StreamCheck {
    GstClipSrc* owner;
    const char* name;
    GstClockTime expected = GST_CLOCK_TIME_NONE;
    guint jumps = 0;
    void reset()
    {
        expected = GST_CLOCK_TIME_NONE;
        jumps = 0;
    }
};

// The video stream's leading run of undecodable (concealment grey) frames.
struct LeadingGrey {
    GstClipSrc* owner;
    bool done = false;    // a decodable frame was seen: nothing later is checked
    guint64 marked = 0;   // frames marked corrupted in the run
    void reset()
    {
        done = false;
        marked = 0;
    }
};

struct ClipSrcPrivate {
    explicit ClipSrcPrivate(GstClipSrc* self) : videoCheck{self, "video"}, audioCheck{self, "audio"}, leading{self} {}
    std::mutex lock;  // guards every field below
    std::string location;
    GstPad* videoPad = nullptr;  // our ghost pads, owned by the element
    GstPad* audioPad = nullptr;
    StreamCheck videoCheck, audioCheck;
    LeadingGrey leading;
    std::vector<GstElement*> discardSinks;  // fakesinks of unlinked streams, children of the bin
};

}  // namespace

struct _GstClipSrc {
    GstBin parent;
    GstElement* filesrc;    // children created in _init, owned by the bin
    GstElement* decodebin;
    ClipSrcPrivate* priv;
};

static gpointer gst_clip_src_parent_class = nullptr;
static void gst_clip_src_class_init(gpointer klass, gpointer);
static void gst_clip_src_init(GTypeInstance* instance, gpointer);

GType gst_clip_src_get_type(void)
{
    static gsize type_id = 0;
    if (g_once_init_enter(&type_id)) {
        // The plugin and an executable linking the static glue both carry
        // this code; whichever copy registers first defines the type and the
        // other reuses it instead of failing on a duplicate name.
        GType t = g_type_from_name("GstClipSrc");
        if (!t) {
            t = g_type_register_static_simple(GST_TYPE_BIN, g_intern_static_string("GstClipSrc"),
                sizeof(GstClipSrcClass), gst_clip_src_class_init, sizeof(GstClipSrc), gst_clip_src_init,
                GTypeFlags(0));
        }
        g_once_init_leave(&type_id, t);
    }
    return type_id;
}

GST_ELEMENT_REGISTER_DEFINE(clipsrc, "clipsrc", GST_RANK_NONE, GST_TYPE_CLIP_SRC);

static GstPadProbeReturn check_timestamps(GstPad*, GstPadProbeInfo* info, gpointer data)
{
    auto* check = static_cast<StreamCheck*>(data);
    ClipSrcPrivate* priv = check->owner->priv;
    if (info->type & GST_PAD_PROBE_TYPE_EVENT_BOTH) {
        GstEvent* event = GST_PAD_PROBE_INFO_EVENT(info);
        const GstEventType t = GST_EVENT_TYPE(event);
        if (t == GST_EVENT_FLUSH_STOP || t == GST_EVENT_SEGMENT) {
            std::lock_guard<std::mutex> g(priv->lock);
            check->expected = GST_CLOCK_TIME_NONE;
        }
        if (t == GST_EVENT_SEGMENT) {
            // mpegpsdemux gives the MPEG-PS files our media writer makes a
            // segment time a few µs below zero, wrapped: the first frame's
            // stream time would be ≈2^64 ns (no landmark-file match).
            const GstSegment* seg = nullptr;
            gst_event_parse_segment(event, &seg);
            if (seg->format == GST_FORMAT_TIME && GST_CLOCK_TIME_IS_VALID(seg->time) && seg->time > guint64(G_MAXINT64)) {
                GstSegment fixed;
                gst_segment_copy_into(seg, &fixed);
                fixed.time = 0;
                GstEvent* replaced = gst_event_new_segment(&fixed);
                gst_event_set_seqnum(replaced, gst_event_get_seqnum(event));
                gst_event_unref(event);
                GST_PAD_PROBE_INFO_DATA(info) = replaced;
            }
        }
        return GST_PAD_PROBE_OK;
    }
    GstBuffer* buf = GST_PAD_PROBE_INFO_BUFFER(info);
    const GstClockTime pts = GST_BUFFER_PTS(buf), dur = GST_BUFFER_DURATION(buf);
    if (!GST_CLOCK_TIME_IS_VALID(pts)) return GST_PAD_PROBE_OK;
    GstClockTime expected;
    bool first_jump = false;
    {
        std::lock_guard<std::mutex> g(priv->lock);
        expected = check->expected;
        if (GST_CLOCK_TIME_IS_VALID(expected) && GST_CLOCK_TIME_IS_VALID(dur)) {
            const GstClockTime diff = pts > expected ? pts - expected : expected - pts;
            if (diff > dur / 2) first_jump = ++check->jumps == 1;
        }
        check->expected = GST_CLOCK_TIME_IS_VALID(dur) ? pts + dur : GST_CLOCK_TIME_NONE;
    }
    if (first_jump) {
        std::string location;
        {
            std::lock_guard<std::mutex> g(priv->lock);
            location = priv->location;
        }
        GST_ELEMENT_WARNING(check->owner, STREAM, DEMUX,
            ("The %s timestamps of \"%s\" jump from %" GST_TIME_FORMAT " to %" GST_TIME_FORMAT ".",
                check->name, location.c_str(), GST_TIME_ARGS(expected), GST_TIME_ARGS(pts)),
            (nullptr));
    }
    return GST_PAD_PROBE_OK;
}

static void warn_leading_grey(GstClipSrc* self, guint64 n)
{
    std::string location;
    {
        std::lock_guard<std::mutex> g(self->priv->lock);
        location = self->priv->location;
    }
    GST_ELEMENT_WARNING(self, STREAM, DECODE,
        ("The first %" G_GUINT64_FORMAT " video frames of \"%s\" cannot be decoded (grey: their reference "
         "frames are missing); they are marked corrupted.", n, location.c_str()),
        (nullptr));
}

// Marks the video stream's leading concealment-grey frames corrupted; the
// first decodable frame (or EOS) ends the run and posts the count.
static GstPadProbeReturn mark_leading_grey(GstPad* pad, GstPadProbeInfo* info, gpointer data)
{
    auto* run = static_cast<LeadingGrey*>(data);
    ClipSrcPrivate* priv = run->owner->priv;
    if (info->type & GST_PAD_PROBE_TYPE_EVENT_BOTH) {
        const GstEventType t = GST_EVENT_TYPE(GST_PAD_PROBE_INFO_EVENT(info));
        guint64 ended = 0;
        {
            std::lock_guard<std::mutex> g(priv->lock);
            if (t == GST_EVENT_FLUSH_STOP) run->reset();  // a seek to the start meets the same frames again
            if (t == GST_EVENT_EOS && !run->done) {
                run->done = true;
                ended = run->marked;
            }
        }
        if (ended) warn_leading_grey(run->owner, ended);
        return GST_PAD_PROBE_OK;
    }
    {
        std::lock_guard<std::mutex> g(priv->lock);
        if (run->done) return GST_PAD_PROBE_OK;
    }
    GstBuffer* buf = GST_PAD_PROBE_INFO_BUFFER(info);
    GstCaps* caps = gst_pad_get_current_caps(pad);
    GstVideoInfo vi;
    bool grey = false;
    if (caps && gst_video_info_from_caps(&vi, caps)) {
        GstVideoFrame frame;
        if (gst_video_frame_map(&frame, &vi, buf, GST_MAP_READ)) {
            grey = hf::gst::concealedFraction(&frame) >= hf::gst::kConcealedFraction;
            gst_video_frame_unmap(&frame);
        }
    }
    if (caps) gst_caps_unref(caps);
    if (grey) {
        buf = gst_buffer_make_writable(buf);
        GST_BUFFER_FLAG_SET(buf, GST_BUFFER_FLAG_CORRUPTED);
        GST_PAD_PROBE_INFO_DATA(info) = buf;
    }
    guint64 ended = 0;
    {
        std::lock_guard<std::mutex> g(priv->lock);
        if (grey) {
            ++run->marked;
        } else {
            run->done = true;
            ended = run->marked;
        }
    }
    if (ended) warn_leading_grey(run->owner, ended);
    return GST_PAD_PROBE_OK;
}

// A stream nobody linked in pad-added (gst-launch "clipsrc ! audioconvert"
// leaves `video` unlinked) goes to an internal fakesink, so decodebin never
// sees NOT_LINKED and the bin's EOS does not wait for a pad nobody reads.
static void discard_stream(GstClipSrc* self, GstPad* decoder_pad, GstPad* ghost)
{
    GST_INFO_OBJECT(self, "nobody linked %s, discarding it", GST_PAD_NAME(ghost));
    GstElement* sink = gst_element_factory_make("fakesink", nullptr);
    g_object_set(sink, "sync", FALSE, "async", FALSE, nullptr);
    {
        std::lock_guard<std::mutex> g(self->priv->lock);
        GstPad*& slot = ghost == self->priv->videoPad ? self->priv->videoPad : self->priv->audioPad;
        slot = nullptr;
        self->priv->discardSinks.push_back(sink);
    }
    gst_pad_set_active(ghost, FALSE);
    gst_element_remove_pad(GST_ELEMENT(self), ghost);
    gst_bin_add(GST_BIN(self), sink);
    GstPad* sink_pad = gst_element_get_static_pad(sink, "sink");
    gst_pad_link(decoder_pad, sink_pad);
    gst_object_unref(sink_pad);
    gst_element_sync_state_with_parent(sink);
}

static void on_pad_added(GstElement*, GstPad* pad, gpointer data)
{
    auto* self = GST_CLIP_SRC(data);
    GstCaps* caps = gst_pad_get_current_caps(pad);
    if (!caps) caps = gst_pad_query_caps(pad, nullptr);
    const char* media = gst_caps_is_empty(caps) ? "" : gst_structure_get_name(gst_caps_get_structure(caps, 0));
    const bool video = g_str_equal(media, "video/x-raw"), audio = g_str_equal(media, "audio/x-raw");
    GST_DEBUG_OBJECT(self, "decoder pad %s:%s with %" GST_PTR_FORMAT, GST_DEBUG_PAD_NAME(pad), caps);
    gst_caps_unref(caps);
    if (!video && !audio) return;

    ClipSrcPrivate* priv = self->priv;
    GstStaticPadTemplate* templ = video ? &video_template : &audio_template;
    StreamCheck* check = video ? &priv->videoCheck : &priv->audioCheck;
    GstPad* ghost = nullptr;
    {
        std::lock_guard<std::mutex> g(priv->lock);
        GstPad*& slot = video ? priv->videoPad : priv->audioPad;
        if (slot) {
            GST_INFO_OBJECT(self, "ignoring a further %s stream", templ->name_template);
            return;
        }
        GstPadTemplate* t = gst_static_pad_template_get(templ);
        ghost = gst_ghost_pad_new_from_template(templ->name_template, pad, t);
        gst_object_unref(t);
        slot = ghost;
        check->reset();
        if (video) priv->leading.reset();
    }
    // Before the timestamp check: it only reads the buffer, this one may
    // replace it by a writable copy.
    if (video)
        gst_pad_add_probe(pad,
            GstPadProbeType(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM |
                            GST_PAD_PROBE_TYPE_EVENT_FLUSH),
            mark_leading_grey, &priv->leading, nullptr);
    gst_pad_add_probe(pad,
        GstPadProbeType(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM |
                        GST_PAD_PROBE_TYPE_EVENT_FLUSH),
        check_timestamps, check, nullptr);
    gst_pad_set_active(ghost, TRUE);
    gst_element_add_pad(GST_ELEMENT(self), ghost);  // applications link in pad-added
    if (!gst_pad_is_linked(ghost)) discard_stream(self, pad, ghost);
}

static void on_no_more_pads(GstElement*, gpointer data)
{
    gst_element_no_more_pads(GST_ELEMENT(data));
}

static void gst_clip_src_deep_element_added(GstBin* bin, GstBin* sub_bin, GstElement* child)
{
    // Any demuxer offering ignore-scr (mpegpsdemux) gets it before it sees data.
    if (g_object_class_find_property(G_OBJECT_GET_CLASS(child), "ignore-scr")) {
        GST_INFO_OBJECT(bin, "setting ignore-scr=true on %s", GST_OBJECT_NAME(child));
        g_object_set(child, "ignore-scr", TRUE, nullptr);
    }
    GST_BIN_CLASS(gst_clip_src_parent_class)->deep_element_added(bin, sub_bin, child);
}

// Back to the state of _init: the next clip exposes its own pads.
static void remove_stream_outputs(GstClipSrc* self)
{
    GstPad* pads[2];
    std::vector<GstElement*> sinks;
    {
        std::lock_guard<std::mutex> g(self->priv->lock);
        pads[0] = self->priv->videoPad;
        pads[1] = self->priv->audioPad;
        self->priv->videoPad = self->priv->audioPad = nullptr;
        sinks.swap(self->priv->discardSinks);
    }
    for (GstPad* p : pads) {
        if (!p) continue;
        gst_pad_set_active(p, FALSE);
        gst_element_remove_pad(GST_ELEMENT(self), p);
    }
    for (GstElement* e : sinks) {
        gst_element_set_state(e, GST_STATE_NULL);
        gst_bin_remove(GST_BIN(self), e);
    }
}

static GstStateChangeReturn gst_clip_src_change_state(GstElement* element, GstStateChange transition)
{
    auto* self = GST_CLIP_SRC(element);
    if (transition == GST_STATE_CHANGE_NULL_TO_READY) {
        std::lock_guard<std::mutex> g(self->priv->lock);
        const std::string& path = self->priv->location;
        if (path.empty()) {
            GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("No file name specified for reading."),
                ("set the location property"));
            return GST_STATE_CHANGE_FAILURE;
        }
        // filesrc's own message ("Resource not found.") does not name the file.
        std::error_code ec;
        if (!std::filesystem::exists(path, ec)) {
            GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("The file \"%s\" does not exist.", path.c_str()),
                (nullptr));
            return GST_STATE_CHANGE_FAILURE;
        }
    }
    const GstStateChangeReturn ret =
        GST_ELEMENT_CLASS(gst_clip_src_parent_class)->change_state(element, transition);
    if (transition == GST_STATE_CHANGE_PAUSED_TO_READY) remove_stream_outputs(self);
    return ret;
}

static void gst_clip_src_set_property(GObject* object, guint id, const GValue* value, GParamSpec* pspec)
{
    auto* self = GST_CLIP_SRC(object);
    switch (id) {
    case PROP_LOCATION: {
        GstState state;
        GST_OBJECT_LOCK(self);
        state = GST_STATE(self);
        GST_OBJECT_UNLOCK(self);
        if (state > GST_STATE_READY) {
            GST_WARNING_OBJECT(self, "location can only be changed in the NULL or READY state");
            return;
        }
        const char* s = g_value_get_string(value);
        {
            std::lock_guard<std::mutex> g(self->priv->lock);
            self->priv->location = s ? s : "";
        }
        g_object_set(self->filesrc, "location", s, nullptr);
        break;
    }
    default:
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
    }
}

static void gst_clip_src_get_property(GObject* object, guint id, GValue* value, GParamSpec* pspec)
{
    auto* self = GST_CLIP_SRC(object);
    switch (id) {
    case PROP_LOCATION: {
        std::lock_guard<std::mutex> g(self->priv->lock);
        g_value_set_string(value, self->priv->location.empty() ? nullptr : self->priv->location.c_str());
        break;
    }
    default:
        G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
    }
}

static void gst_clip_src_finalize(GObject* object)
{
    delete GST_CLIP_SRC(object)->priv;
    G_OBJECT_CLASS(gst_clip_src_parent_class)->finalize(object);
}

static void gst_clip_src_init(GTypeInstance* instance, gpointer)
{
    auto* self = reinterpret_cast<GstClipSrc*>(instance);
    self->priv = new ClipSrcPrivate(self);
    self->filesrc = gst_element_factory_make("filesrc", "source");
    self->decodebin = gst_element_factory_make("decodebin", "decoder");
    if (!self->filesrc || !self->decodebin) {
        // Only a broken GStreamer install lacks these core elements; the
        // state change will then fail with "no element" errors downstream.
        g_critical("clipsrc: filesrc or decodebin is missing (gstreamer1.0-plugins-base)");
        return;
    }
    gst_bin_add_many(GST_BIN(self), self->filesrc, self->decodebin, nullptr);
    gst_element_link(self->filesrc, self->decodebin);
    g_signal_connect(self->decodebin, "pad-added", G_CALLBACK(on_pad_added), self);
    g_signal_connect(self->decodebin, "no-more-pads", G_CALLBACK(on_no_more_pads), self);
    GST_OBJECT_FLAG_SET(self, GST_ELEMENT_FLAG_SOURCE);
    // decodebin's own ASYNC_DONE reaching the pipeline after it went to
    // PLAYING left gst-launch pipelines without their EOS (10 runs in 30);
    // the downstream sinks still make the pipeline preroll.
    g_object_set(self, "async-handling", TRUE, nullptr);
}

static void gst_clip_src_class_init(gpointer klass, gpointer)
{
    gst_clip_src_parent_class = g_type_class_peek_parent(klass);
    GST_DEBUG_CATEGORY_INIT(clip_src_debug, "clipsrc", 0, "hierface media reader");

    auto* gobject_class = G_OBJECT_CLASS(klass);
    gobject_class->set_property = gst_clip_src_set_property;
    gobject_class->get_property = gst_clip_src_get_property;
    gobject_class->finalize = gst_clip_src_finalize;
    g_object_class_install_property(gobject_class, PROP_LOCATION,
        g_param_spec_string("location", "Location",
            "Path of the media file to read (changeable in NULL and READY only)", nullptr,
            GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_READY)));

    auto* element_class = GST_ELEMENT_CLASS(klass);
    element_class->change_state = GST_DEBUG_FUNCPTR(gst_clip_src_change_state);
    gst_element_class_add_static_pad_template(element_class, &video_template);
    gst_element_class_add_static_pad_template(element_class, &audio_template);
    gst_element_class_set_static_metadata(element_class, "hierface clip source", "Source/Bin",
        "Decodes a media file to raw video and audio with contiguous timestamps "
        "(MPEG-PS read with ignore-scr)",
        "hierface project");

    GST_BIN_CLASS(klass)->deep_element_added = GST_DEBUG_FUNCPTR(gst_clip_src_deep_element_added);
}
