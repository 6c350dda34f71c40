/**
 * SECTION:element-landmarktrack
 * @title: landmarktrack
 *
 * Finds the 68 iBUG landmarks of the face in every video frame and attaches
 * them to the buffer as an #HfLandmarksMeta (hierface/gst/landmarks_meta.h:
 * points in pixels, confidence, scheme, method), plus a
 * #GstVideoRegionOfInterestMeta of type "face" (with a "landmarktrack"
 * parameter holding confidence and method) for other elements. The video
 * itself passes unchanged unless `draw=true`.
 *
 * Methods (hf::track::LandmarkTracker): `dlib` (detector every
 * `detect-interval` frames and when the confidence drops, shape predictor
 * in between), `dsm` (the thesis tracker from the `/tracker` group of
 * `model`, re-initialised from dlib) and `hybrid` (dlib places, DSM
 * refines). With `landmark-file` no tracking runs: the frames of a landmark
 * file are matched to buffers by timestamp (nearest within half a frame)
 * and scaled to the negotiated size.
 *
 * A frame without a face passes without metas; the first one posts a
 * warning (never an error). A missing or corrupt predictor, model or
 * landmark file fails the READY→PAUSED change with a RESOURCE error naming
 * the path.
 *
 * With `post-messages=true` each frame posts an element message
 * "landmarktrack": timestamp, stream-time (guint64 ns), frame (int), found
 * (boolean), confidence (double), method (string) and, with a face,
 * points (GstValueArray of 136 floats x0, y0, ...).
 *
 * ## Example launch lines
 * |[
 * gst-launch-1.0 clipsrc location=bbaf2n.mpg ! videoconvert ! landmarktrack draw=true ! videoconvert ! videoscale ! video/x-raw,width=720,height=576 ! autovideosink
 * gst-launch-1.0 clipsrc location=bbaf2n.mpg ! videoconvert ! landmarktrack landmark-out=bbaf2n.landmarks ! fakesink
 * ]|
 */
#include "gstlandmarktrack.h"

#include "hierface/core/error.hpp"
#include "hierface/core/landmark_file.hpp"
#include "hierface/core/landmark_playback.hpp"
#include "hierface/gst/frame_wrap.hpp"
#include "hierface/gst/landmarks_meta.h"
#include "hierface/track/landmark_tracker.hpp"

#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

GST_DEBUG_CATEGORY_STATIC(landmark_track_debug);
#define GST_CAT_DEFAULT landmark_track_debug

namespace {

enum { PROP_0, PROP_METHOD, PROP_PREDICTOR, PROP_MODEL, PROP_LANDMARK_FILE, PROP_LANDMARK_OUT,
       PROP_DETECT_INTERVAL, PROP_DRAW, PROP_POST_MESSAGES };

constexpr int kMaxDetectInterval = 10000;

#define FORMATS "{ GRAY8, RGB, BGR, RGBx, BGRx, xRGB, xBGR, RGBA, BGRA, ARGB, ABGR }"

GType landmark_track_method_get_type()
{
    static GType type = 0;
    static const GEnumValue values[] = {
        {static_cast<gint>(hf::track::TrackMethod::Dlib), "dlib face detector + shape predictor", "dlib"},
        {static_cast<gint>(hf::track::TrackMethod::Dsm), "thesis DSM tracker (model with /tracker)", "dsm"},
        {static_cast<gint>(hf::track::TrackMethod::Hybrid), "dlib, refined by the DSM tracker", "hybrid"},
        {0, nullptr, nullptr}};
    if (g_once_init_enter(&type)) g_once_init_leave(&type, g_enum_register_static("GstLandmarkTrackMethod", values));
    return type;
}

struct Settings {
    hf::track::TrackMethod method = hf::track::TrackMethod::Dlib;
    std::string predictor = hf::track::kDefaultPredictorPath;
    std::string model, landmarkFile, landmarkOut;
    int detectInterval = hf::track::DlibOptions{}.detectInterval;
    bool draw = false, postMessages = false;
};

struct LandmarkTrackPrivate {
    std::mutex lock;    // guards `settings` (property functions vs. start/streaming)
    Settings settings;
    // Streaming state: set in start(), used by the streaming thread, freed in stop().
    Settings active;
    std::unique_ptr<hf::track::LandmarkTracker> tracker;
    std::optional<hf::LandmarkTrack> input;  // landmark-file
    hf::LandmarkTrack output;                // landmark-out (its size: the negotiated one)
    cv::Mat gray;
    int frame = 0;
    bool warned = false;
};

}  // namespace

struct _GstLandmarkTrack {
    GstVideoFilter parent;
    LandmarkTrackPrivate* priv;
};

G_DEFINE_TYPE(GstLandmarkTrack, gst_landmark_track, GST_TYPE_VIDEO_FILTER);
GST_ELEMENT_REGISTER_DEFINE(landmarktrack, "landmarktrack", GST_RANK_NONE, GST_TYPE_LANDMARK_TRACK);

static void gst_landmark_track_set_property(GObject* object, guint id, const GValue* value, GParamSpec* pspec)
{
    auto* p = GST_LANDMARK_TRACK(object)->priv;
    std::lock_guard<std::mutex> guard(p->lock);
    Settings& s = p->settings;
    auto str = [value] { const gchar* v = g_value_get_string(value); return std::string(v ? v : ""); };
    switch (id) {
    case PROP_METHOD: s.method = static_cast<hf::track::TrackMethod>(g_value_get_enum(value)); break;
    case PROP_PREDICTOR: s.predictor = str(); break;
    case PROP_MODEL: s.model = str(); break;
    case PROP_LANDMARK_FILE: s.landmarkFile = str(); break;
    case PROP_LANDMARK_OUT: s.landmarkOut = str(); break;
    case PROP_DETECT_INTERVAL: s.detectInterval = g_value_get_int(value); break;
    case PROP_DRAW: s.draw = g_value_get_boolean(value); break;
    case PROP_POST_MESSAGES: s.postMessages = g_value_get_boolean(value); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
    }
}

static void gst_landmark_track_get_property(GObject* object, guint id, GValue* value, GParamSpec* pspec)
{
    auto* p = GST_LANDMARK_TRACK(object)->priv;
    std::lock_guard<std::mutex> guard(p->lock);
    const Settings& s = p->settings;
    auto str = [value](const std::string& v) { g_value_set_string(value, v.empty() ? nullptr : v.c_str()); };
    switch (id) {
    case PROP_METHOD: g_value_set_enum(value, static_cast<gint>(s.method)); break;
    case PROP_PREDICTOR: str(s.predictor); break;
    case PROP_MODEL: str(s.model); break;
    case PROP_LANDMARK_FILE: str(s.landmarkFile); break;
    case PROP_LANDMARK_OUT: str(s.landmarkOut); break;
    case PROP_DETECT_INTERVAL: g_value_set_int(value, s.detectInterval); break;
    case PROP_DRAW: g_value_set_boolean(value, s.draw); break;
    case PROP_POST_MESSAGES: g_value_set_boolean(value, s.postMessages); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec);
    }
}

static gboolean gst_landmark_track_start(GstBaseTransform* trans)
{
    auto* self = GST_LANDMARK_TRACK(trans);
    auto* p = self->priv;
    {
        std::lock_guard<std::mutex> guard(p->lock);
        p->active = p->settings;
    }
    const Settings& s = p->active;
    p->frame = 0;
    p->warned = false;
    p->output = hf::LandmarkTrack{};
    try {
        if (!s.landmarkFile.empty()) {
            p->input = hf::readLandmarkFile(s.landmarkFile);
        } else {
            hf::track::TrackerOptions o;
            o.method = s.method;
            o.dlib.predictorPath = s.predictor;
            o.dlib.detectInterval = s.detectInterval;
            o.modelPath = s.model;
            p->tracker = std::make_unique<hf::track::LandmarkTracker>(o);
        }
    } catch (const hf::IoError& e) {
        GST_ELEMENT_ERROR(self, RESOURCE, NOT_FOUND, ("%s", e.what()), (nullptr));
        return FALSE;
    } catch (const std::exception& e) {
        GST_ELEMENT_ERROR(self, RESOURCE, OPEN_READ, ("%s", e.what()), (nullptr));
        return FALSE;
    }
    return TRUE;
}

static gboolean gst_landmark_track_stop(GstBaseTransform* trans)
{
    auto* p = GST_LANDMARK_TRACK(trans)->priv;
    p->tracker.reset();
    p->input.reset();
    p->output = hf::LandmarkTrack{};
    p->gray.release();
    return TRUE;
}

static gboolean gst_landmark_track_set_info(GstVideoFilter* filter, GstCaps*, GstVideoInfo* in, GstCaps*, GstVideoInfo*)
{
    auto* p = GST_LANDMARK_TRACK(filter)->priv;
    hf::LandmarkTrack& out = p->output;
    out.width = GST_VIDEO_INFO_WIDTH(in);
    out.height = GST_VIDEO_INFO_HEIGHT(in);
    out.fpsNum = GST_VIDEO_INFO_FPS_N(in) > 0 ? GST_VIDEO_INFO_FPS_N(in) : 25;
    out.fpsDen = GST_VIDEO_INFO_FPS_N(in) > 0 ? GST_VIDEO_INFO_FPS_D(in) : 1;
    if (p->tracker) p->tracker->reset();
    return TRUE;
}

// The landmark-file frame for stream time t (hf::faceAt), scaled to the
// negotiated size.
static hf::track::FrameResult frame_from_file(LandmarkTrackPrivate* p, double t)
{
    hf::track::FrameResult r;
    r.points.setConstant(std::nan(""));
    const hf::LandmarkFrame* f = hf::faceAt(*p->input, t);
    if (!f) return r;
    r.found = true;
    r.confidence = f->confidence;
    r.method = f->method;
    r.points = hf::rescaleLandmarks(f->points, p->input->width, p->input->height, p->output.width, p->output.height);
    return r;
}

static void attach_metas(GstBuffer* buf, const hf::track::FrameResult& r, int width, int height)
{
    gfloat xy[2 * hf::kNumLandmarks];
    for (int i = 0; i < hf::kNumLandmarks; ++i) {
        xy[2 * i] = static_cast<gfloat>(r.points(i, 0));
        xy[2 * i + 1] = static_cast<gfloat>(r.points(i, 1));
    }
    hf_buffer_add_landmarks_meta(buf, xy, hf::kNumLandmarks, static_cast<gfloat>(r.confidence), "ibug68", r.method.c_str());
    const cv::Rect2d b = r.box.area() > 0 ? r.box
                                          : cv::Rect2d(r.points.col(0).minCoeff(), r.points.col(1).minCoeff(),
                                                       r.points.col(0).maxCoeff() - r.points.col(0).minCoeff(),
                                                       r.points.col(1).maxCoeff() - r.points.col(1).minCoeff());
    const cv::Rect box = cv::Rect(b) & cv::Rect(0, 0, width, height);
    if (box.area() <= 0) return;
    GstVideoRegionOfInterestMeta* roi = gst_buffer_add_video_region_of_interest_meta(buf, "face", box.x, box.y,
                                                                                     box.width, box.height);
    gst_video_region_of_interest_meta_add_param(
        roi, gst_structure_new("landmarktrack", "confidence", G_TYPE_DOUBLE, r.confidence, "method", G_TYPE_STRING,
                               r.method.c_str(), nullptr));
}

static void post_frame_message(GstLandmarkTrack* self, const hf::track::FrameResult& r, GstClockTime pts,
                               GstClockTime streamTime, int frame)
{
    GstStructure* s = gst_structure_new("landmarktrack", "timestamp", G_TYPE_UINT64, pts, "stream-time", G_TYPE_UINT64,
                                        streamTime, "frame", G_TYPE_INT, frame, "found", G_TYPE_BOOLEAN, r.found,
                                        "confidence", G_TYPE_DOUBLE, r.confidence, "method", G_TYPE_STRING,
                                        r.method.c_str(), nullptr);
    if (r.found) {
        GValue array = G_VALUE_INIT, v = G_VALUE_INIT;
        gst_value_array_init(&array, 2 * hf::kNumLandmarks);
        g_value_init(&v, G_TYPE_FLOAT);
        for (int i = 0; i < hf::kNumLandmarks; ++i)
            for (int c = 0; c < 2; ++c) {
                g_value_set_float(&v, static_cast<gfloat>(r.points(i, c)));
                gst_value_array_append_value(&array, &v);
            }
        gst_structure_take_value(s, "points", &array);
        g_value_unset(&v);
    }
    gst_element_post_message(GST_ELEMENT(self), gst_message_new_element(GST_OBJECT(self), s));
}

static GstFlowReturn gst_landmark_track_transform_frame_ip(GstVideoFilter* filter, GstVideoFrame* frame)
{
    auto* self = GST_LANDMARK_TRACK(filter);
    auto* p = self->priv;
    bool draw, post;
    {
        std::lock_guard<std::mutex> guard(p->lock);  // live properties
        draw = p->settings.draw;
        post = p->settings.postMessages;
    }
    const GstClockTime pts = GST_BUFFER_PTS(frame->buffer);
    const GstClockTime st = GST_CLOCK_TIME_IS_VALID(pts)
                                ? gst_segment_to_stream_time(&GST_BASE_TRANSFORM(filter)->segment, GST_FORMAT_TIME, pts)
                                : GST_CLOCK_TIME_NONE;
    const double t = GST_CLOCK_TIME_IS_VALID(st) ? static_cast<double>(st) / GST_SECOND
                                                 : static_cast<double>(p->frame) * p->output.fpsDen / p->output.fpsNum;
    const int index = p->frame++;
    hf::track::FrameResult r;
    try {
        if (GST_BUFFER_FLAG_IS_SET(frame->buffer, GST_BUFFER_FLAG_CORRUPTED)) {
            // Grey garbage before the first key frame (clipsrc marks it): no
            // face, and the tracker starts afresh on the first real frame.
            if (!p->input) p->tracker->reset();
        } else if (p->input) {
            r = frame_from_file(p, t);
        } else {
            hf::gst::frameToGray(frame, p->gray);
            r = p->tracker->process(p->gray);
        }
        if (r.found && draw) {
            cv::Mat view = hf::gst::wrapFrame(frame);
            hf::track::drawLandmarks(view, r.points, view.channels() == 1 ? cv::Scalar(255) : cv::Scalar(0, 255, 0, 255));
        }
    } catch (const std::exception& e) {
        GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Frame %d (%.3f s): %s", index, t, e.what()), (nullptr));
        return GST_FLOW_ERROR;
    }
    if (r.found) {
        attach_metas(frame->buffer, r, GST_VIDEO_FRAME_WIDTH(frame), GST_VIDEO_FRAME_HEIGHT(frame));
    } else if (!p->warned) {
        p->warned = true;
        GST_ELEMENT_WARNING(self, STREAM, FAILED, ("No face in frame %d (%.3f s); frames without a face pass without landmarks.", index, t),
                            ("further frames without a face are logged at INFO level only"));
    } else {
        GST_INFO_OBJECT(self, "no face in frame %d (%.3f s)", index, t);
    }
    if (post) post_frame_message(self, r, pts, st, index);
    if (!p->active.landmarkOut.empty()) p->output.frames.push_back(hf::track::toLandmarkFrame(r, index, t));
    return GST_FLOW_OK;
}

static gboolean gst_landmark_track_sink_event(GstBaseTransform* trans, GstEvent* event)
{
    auto* self = GST_LANDMARK_TRACK(trans);
    auto* p = self->priv;
    if (GST_EVENT_TYPE(event) == GST_EVENT_STREAM_START || GST_EVENT_TYPE(event) == GST_EVENT_FLUSH_STOP) {
        if (p->tracker) p->tracker->reset();
    } else if (GST_EVENT_TYPE(event) == GST_EVENT_EOS && !p->active.landmarkOut.empty()) {
        try {
            hf::LandmarkTrack& out = p->output;
            const std::string& path = p->active.landmarkOut;
            out.clip = p->input ? p->input->clip : path.substr(path.find_last_of('/') + 1);
            hf::keepLastPass(out);  // a seeked stream: the frames of the last pass
            hf::writeLandmarkFile(path, out);
        } catch (const std::exception& e) {
            GST_ELEMENT_ERROR(self, RESOURCE, WRITE, ("%s", e.what()), (nullptr));
        }
    }
    return GST_BASE_TRANSFORM_CLASS(gst_landmark_track_parent_class)->sink_event(trans, event);
}

static void gst_landmark_track_finalize(GObject* object)
{
    delete GST_LANDMARK_TRACK(object)->priv;
    G_OBJECT_CLASS(gst_landmark_track_parent_class)->finalize(object);
}

static void gst_landmark_track_class_init(GstLandmarkTrackClass* klass)
{
    GST_DEBUG_CATEGORY_INIT(landmark_track_debug, "landmarktrack", 0, "hierface landmark tracking");
    auto* gobject = G_OBJECT_CLASS(klass);
    auto* element = GST_ELEMENT_CLASS(klass);
    auto* trans = GST_BASE_TRANSFORM_CLASS(klass);
    auto* video = GST_VIDEO_FILTER_CLASS(klass);
    gobject->set_property = gst_landmark_track_set_property;
    gobject->get_property = gst_landmark_track_get_property;
    gobject->finalize = gst_landmark_track_finalize;
    const Settings d;
    const auto flags = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS);
    const auto ready = static_cast<GParamFlags>(flags | GST_PARAM_MUTABLE_READY);
    g_object_class_install_property(gobject, PROP_METHOD,
        g_param_spec_enum("method", "Method", "Tracking method", landmark_track_method_get_type(),
                          static_cast<gint>(d.method), ready));
    g_object_class_install_property(gobject, PROP_PREDICTOR,
        g_param_spec_string("predictor", "Predictor", "dlib 68-point shape predictor file", d.predictor.c_str(), ready));
    g_object_class_install_property(gobject, PROP_MODEL,
        g_param_spec_string("model", "Model", "Speaker model (.hface) with a /tracker group, for dsm and hybrid",
                            nullptr, ready));
    g_object_class_install_property(gobject, PROP_LANDMARK_FILE,
        g_param_spec_string("landmark-file", "Landmark file",
                            "Read precomputed landmarks (matched by timestamp) instead of tracking", nullptr, ready));
    g_object_class_install_property(gobject, PROP_LANDMARK_OUT,
        g_param_spec_string("landmark-out", "Landmark output",
                            "Write every frame's landmarks to this landmark file at EOS (atomically)", nullptr, ready));
    g_object_class_install_property(gobject, PROP_DETECT_INTERVAL,
        g_param_spec_int("detect-interval", "Detect interval",
                         "Run the face detector every N frames (and whenever the confidence drops)", 1,
                         kMaxDetectInterval, d.detectInterval, ready));
    g_object_class_install_property(gobject, PROP_DRAW,
        g_param_spec_boolean("draw", "Draw", "Draw the landmarks into the video", d.draw,
                             static_cast<GParamFlags>(flags | GST_PARAM_MUTABLE_PLAYING)));
    g_object_class_install_property(gobject, PROP_POST_MESSAGES,
        g_param_spec_boolean("post-messages", "Post messages", "Post an element message per frame", d.postMessages,
                             static_cast<GParamFlags>(flags | GST_PARAM_MUTABLE_PLAYING)));
    GstCaps* caps = gst_caps_from_string(GST_VIDEO_CAPS_MAKE(FORMATS));
    gst_element_class_add_pad_template(element, gst_pad_template_new("sink", GST_PAD_SINK, GST_PAD_ALWAYS, caps));
    gst_element_class_add_pad_template(element, gst_pad_template_new("src", GST_PAD_SRC, GST_PAD_ALWAYS, caps));
    gst_caps_unref(caps);
    gst_element_class_set_static_metadata(element, "Facial landmark tracker", "Filter/Analyzer/Video",
                                          "Attaches the 68 iBUG facial landmarks of each frame as a meta",
                                          "hierface project");
    trans->start = GST_DEBUG_FUNCPTR(gst_landmark_track_start);
    trans->stop = GST_DEBUG_FUNCPTR(gst_landmark_track_stop);
    trans->sink_event = GST_DEBUG_FUNCPTR(gst_landmark_track_sink_event);
    video->set_info = GST_DEBUG_FUNCPTR(gst_landmark_track_set_info);
    video->transform_frame_ip = GST_DEBUG_FUNCPTR(gst_landmark_track_transform_frame_ip);
    gst_type_mark_as_plugin_api(landmark_track_method_get_type(), static_cast<GstPluginAPIFlags>(0));
}

static void gst_landmark_track_init(GstLandmarkTrack* self) { self->priv = new LandmarkTrackPrivate(); }
