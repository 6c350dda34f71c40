#include "hierface/gst/media_reader.hpp"

#include "hierface/core/error.hpp"
#include "hierface/gst/clipsrc.h"

#include <gst/app/gstappsink.h>
#include <gst/audio/audio.h>
#include <gst/video/video.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <mutex>

namespace hf::gst {

void ensureInit()
{
    static std::once_flag once;
    std::call_once(once, [] {
        if (!gst_is_initialized()) gst_init(nullptr, nullptr);
        // Registered without a plugin so the CLI needs no GST_PLUGIN_PATH; the
        // plugin, if also loaded, shares the GType (see clipsrc_bin.cpp).
        gst_element_register(nullptr, "clipsrc", GST_RANK_NONE, GST_TYPE_CLIP_SRC);
    });
}

namespace {

constexpr auto kStallTimeout = std::chrono::seconds(60);
// Finding the streams of a local file takes well under a second; a file
// that has none after this long is damaged. (decodebin sometimes swallows
// the demuxer's "no valid streams" error on a truncated file, and a demuxer
// in pull mode never lets filesrc send EOS, so waiting is the last resort.)
constexpr auto kOpenTimeout = std::chrono::seconds(20);

void requireFile(const std::string& path)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw IoError(withPath(path, "no such file."));
    if (!std::filesystem::is_regular_file(path, ec))
        throw IoError(withPath(path, "is not a regular file."));
}

// clipsrc plus one branch per exposed pad, described in gst-launch syntax;
// pads without a branch go to a fakesink so they never stall the demuxer.
class ClipPipeline {
public:
    ClipPipeline(const std::string& path, std::string videoBranch, std::string audioBranch)
        : path_(path), videoBranch_(std::move(videoBranch)), audioBranch_(std::move(audioBranch))
    {
        ensureInit();
        requireFile(path);
        pipeline_ = gst_pipeline_new("hf-media-reader");
        GstElement* src = gst_element_factory_make("clipsrc", "clip");
        if (!src) throw IoError("The clipsrc element could not be created (GStreamer install?).");
        g_object_set(src, "location", path.c_str(), nullptr);
        gst_bin_add(GST_BIN(pipeline_), src);
        g_signal_connect(src, "pad-added", G_CALLBACK(&ClipPipeline::onPadAdded), this);
        g_signal_connect(src, "no-more-pads", G_CALLBACK(&ClipPipeline::onNoMorePads), this);
        bus_ = gst_element_get_bus(pipeline_);
    }
    ~ClipPipeline()
    {
        // After a typefind error decodebin sometimes refuses its first way
        // down (still "pending PAUSED"); the second attempt succeeds.
        for (int attempt = 0; attempt < 3; ++attempt)
            if (gst_element_set_state(pipeline_, GST_STATE_NULL) != GST_STATE_CHANGE_FAILURE) break;
        gst_object_unref(bus_);
        gst_object_unref(pipeline_);
    }
    ClipPipeline(const ClipPipeline&) = delete;
    ClipPipeline& operator=(const ClipPipeline&) = delete;

    // Goes to PAUSED and waits until every branch has its first buffer.
    // clipsrc handles decodebin's asynchronous start itself, so the
    // pipeline is only waiting once the branches exist: wait for
    // no-more-pads first, then for the sinks to preroll.
    void preroll()
    {
        if (gst_element_set_state(pipeline_, GST_STATE_PAUSED) == GST_STATE_CHANGE_FAILURE) {
            drainBus(GST_CLOCK_TIME_NONE);
            fail("could not be opened.");
        }
        watchSourceEos();
        const auto start = std::chrono::steady_clock::now();
        while (!noMorePads_) {
            drainBus(100 * GST_MSECOND);
            std::lock_guard<std::mutex> g(lock_);
            if (!linkError_.empty()) fail(linkError_);
            failIfNothingCameOut();
            if (std::chrono::steady_clock::now() - start > kOpenTimeout)
                fail("cannot be decoded (no audio or video stream found after 20 s; damaged or truncated file?).");
        }
        // Poll so that a streaming error sitting on the bus is not hidden
        // behind a sink that will never preroll.
        for (;;) {
            const GstStateChangeReturn r = gst_element_get_state(pipeline_, nullptr, nullptr, 50 * GST_MSECOND);
            drainBus(0);
            if (r == GST_STATE_CHANGE_FAILURE) fail("could not be decoded.");
            if (r != GST_STATE_CHANGE_ASYNC) break;
            {
                std::lock_guard<std::mutex> g(lock_);
                failIfNothingCameOut();
            }
            if (std::chrono::steady_clock::now() - start > kStallTimeout) fail("timed out while opening.");
        }
        std::lock_guard<std::mutex> g(lock_);
        if (!linkError_.empty()) fail(linkError_);
    }

    void play()
    {
        if (gst_element_set_state(pipeline_, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
            drainBus(0);
            fail("could not be played.");
        }
    }

    // Next sample of `sink` (owned by the caller), nullptr at its EOS.
    GstSample* pull(GstAppSink* sink)
    {
        const auto start = std::chrono::steady_clock::now();
        for (;;) {
            if (GstSample* s = gst_app_sink_try_pull_sample(sink, 50 * GST_MSECOND)) return s;
            drainBus(0);  // a streaming error stops the flow and throws here
            if (gst_app_sink_is_eos(sink)) return nullptr;
            if (std::chrono::steady_clock::now() - start > kStallTimeout)
                fail("stalled: no data for 60 s.");
        }
    }

    GstAppSink* sink(const char* name)
    {
        GstElement* e = gst_bin_get_by_name(GST_BIN(pipeline_), name);
        if (!e) return nullptr;
        gst_object_unref(e);  // the pipeline keeps it alive
        return GST_APP_SINK(e);
    }
    GstCaps* padCaps(const char* name)
    {
        GstElement* src = gst_bin_get_by_name(GST_BIN(pipeline_), "clip");
        GstPad* pad = gst_element_get_static_pad(src, name);
        GstCaps* caps = pad ? gst_pad_get_current_caps(pad) : nullptr;
        if (pad) gst_object_unref(pad);
        gst_object_unref(src);
        return caps;
    }
    double durationSeconds()
    {
        gint64 d = -1;
        if (!gst_element_query_duration(pipeline_, GST_FORMAT_TIME, &d) || d < 0) return 0.0;
        return double(d) / GST_SECOND;
    }

    bool hasVideo() const { return hasVideo_; }
    bool hasAudio() const { return hasAudio_; }
    const std::string& path() const { return path_; }
    std::vector<std::string> warnings() const
    {
        std::lock_guard<std::mutex> g(lock_);
        return warnings_;
    }
    [[noreturn]] void fail(const std::string& what, bool io = false) const
    {
        if (io) throw IoError(withPath(path_, what));
        throw FormatError(withPath(path_, what));
    }

private:
    // A truncated file can end before the demuxer found any stream, and
    // decodebin then sometimes posts no error at all: the reader would wait
    // for pads that never come. So watch the file source's EOS: once the
    // whole file was read and a grace period passed without a stream, fail.
    void watchSourceEos()
    {
        GstElement* clip = gst_bin_get_by_name(GST_BIN(pipeline_), "clip");
        GstElement* source = clip ? gst_bin_get_by_name(GST_BIN(clip), "source") : nullptr;
        GstPad* pad = source ? gst_element_get_static_pad(source, "src") : nullptr;
        if (pad) {
            gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM, &ClipPipeline::onSourceEvent, this, nullptr);
            gst_object_unref(pad);
        }
        if (source) gst_object_unref(source);
        if (clip) gst_object_unref(clip);
    }
    static GstPadProbeReturn onSourceEvent(GstPad*, GstPadProbeInfo* info, gpointer data)
    {
        auto* self = static_cast<ClipPipeline*>(data);
        if (GST_EVENT_TYPE(GST_PAD_PROBE_INFO_EVENT(info)) == GST_EVENT_EOS) {
            std::lock_guard<std::mutex> g(self->lock_);
            if (!self->sourceEos_) self->sourceEosAt_ = std::chrono::steady_clock::now();
            self->sourceEos_ = true;
        }
        return GST_PAD_PROBE_OK;
    }
    // Requires lock_ held.
    void failIfNothingCameOut() const
    {
        if (sourceEos_ && !hasVideo_ && !hasAudio_ &&
            std::chrono::steady_clock::now() - sourceEosAt_ > std::chrono::seconds(2))
            fail("cannot be decoded (the whole file was read and no audio or video stream was found; truncated?).");
    }

    static void onNoMorePads(GstElement*, gpointer data) { static_cast<ClipPipeline*>(data)->noMorePads_ = true; }

    static void onPadAdded(GstElement*, GstPad* pad, gpointer data)
    {
        auto* self = static_cast<ClipPipeline*>(data);
        const bool video = std::strcmp(GST_PAD_NAME(pad), "video") == 0;
        (video ? self->hasVideo_ : self->hasAudio_) = true;
        const std::string& branch = video ? self->videoBranch_ : self->audioBranch_;
        GError* err = nullptr;
        GstElement* bin = gst_parse_bin_from_description(
            branch.empty() ? "fakesink sync=false" : branch.c_str(), TRUE, &err);
        if (!bin) {
            std::lock_guard<std::mutex> g(self->lock_);
            self->linkError_ = std::string("could not build the reader branch (") +
                               (err ? err->message : "unknown error") + ").";
            g_clear_error(&err);
            return;
        }
        gst_bin_add(GST_BIN(self->pipeline_), bin);
        GstPad* sinkPad = gst_element_get_static_pad(bin, "sink");
        const GstPadLinkReturn r = gst_pad_link(pad, sinkPad);
        gst_object_unref(sinkPad);
        gst_element_sync_state_with_parent(bin);
        if (r != GST_PAD_LINK_OK) {
            std::lock_guard<std::mutex> g(self->lock_);
            self->linkError_ = std::string("has a ") + GST_PAD_NAME(pad) +
                               " stream the reader cannot convert (" + gst_pad_link_get_name(r) + ").";
        }
    }

    void handle(GstMessage* m)
    {
        if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
            GError* err = nullptr;
            gchar* dbg = nullptr;
            gst_message_parse_error(m, &err, &dbg);
            GST_DEBUG("media reader error: %s (%s)", err->message, dbg ? dbg : "");
            const bool io = err->domain == GST_RESOURCE_ERROR;
            std::string text = err->message;
            while (!text.empty() && (text.back() == '.' || text.back() == '\n')) text.pop_back();
            g_error_free(err);
            g_free(dbg);
            gst_message_unref(m);
            fail(std::string(io ? "cannot be read (" : "cannot be decoded (") + text + ").", io);
        }
        if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_WARNING) {
            GError* err = nullptr;
            gst_message_parse_warning(m, &err, nullptr);
            std::lock_guard<std::mutex> g(lock_);
            warnings_.push_back(err->message);
            g_error_free(err);
        }
        gst_message_unref(m);
    }

    void drainBus(GstClockTime wait)
    {
        while (GstMessage* m = gst_bus_timed_pop_filtered(
                   bus_, wait, GstMessageType(GST_MESSAGE_ERROR | GST_MESSAGE_WARNING))) {
            handle(m);
            wait = 0;
        }
    }

    std::string path_, videoBranch_, audioBranch_;
    GstElement* pipeline_ = nullptr;
    GstBus* bus_ = nullptr;
    std::atomic<bool> hasVideo_{false}, hasAudio_{false}, noMorePads_{false};
    mutable std::mutex lock_;  // guards warnings_ and linkError_ (streaming threads write)
    std::vector<std::string> warnings_;
    std::string linkError_;
    bool sourceEos_ = false;  // guarded by lock_
    std::chrono::steady_clock::time_point sourceEosAt_;
};

}  // namespace

ClipInfo probeClip(const std::string& path)
{
    ClipPipeline p(path, {}, {});
    p.preroll();
    ClipInfo info;
    info.hasVideo = p.hasVideo();
    info.hasAudio = p.hasAudio();
    if (!info.hasVideo && !info.hasAudio) p.fail("has neither a video nor an audio stream.");
    info.duration = p.durationSeconds();
    if (GstCaps* caps = p.padCaps("video")) {
        GstVideoInfo vi;
        if (gst_video_info_from_caps(&vi, caps)) {
            info.width = GST_VIDEO_INFO_WIDTH(&vi);
            info.height = GST_VIDEO_INFO_HEIGHT(&vi);
            if (GST_VIDEO_INFO_FPS_N(&vi) > 0 && GST_VIDEO_INFO_FPS_D(&vi) > 0)
                info.fps = double(GST_VIDEO_INFO_FPS_N(&vi)) / GST_VIDEO_INFO_FPS_D(&vi);
        }
        gst_caps_unref(caps);
    }
    if (GstCaps* caps = p.padCaps("audio")) {
        GstAudioInfo ai;
        if (gst_audio_info_from_caps(&ai, caps)) {
            info.sampleRate = GST_AUDIO_INFO_RATE(&ai);
            info.channels = GST_AUDIO_INFO_CHANNELS(&ai);
        }
        gst_caps_unref(caps);
    }
    return info;
}

std::vector<float> readAudio(const std::string& path, int sampleRate, std::vector<std::string>* warnings)
{
    if (sampleRate < 1000 || sampleRate > 384000)
        throw InvalidArgument("readAudio: sample rate " + std::to_string(sampleRate) +
                              " Hz is outside 1000..384000.");
    const std::string branch =
        "audioconvert ! audioresample ! audio/x-raw,format=" GST_AUDIO_NE(F32) ",channels=1,rate=" +
        std::to_string(sampleRate) + ",layout=interleaved ! appsink name=hf_audio sync=false";
    ClipPipeline p(path, {}, branch);
    p.preroll();
    if (!p.hasAudio()) p.fail("has no audio stream.");
    GstAppSink* sink = p.sink("hf_audio");
    p.play();
    std::vector<float> samples;
    while (GstSample* s = p.pull(sink)) {
        GstBuffer* buf = gst_sample_get_buffer(s);
        GstMapInfo map;
        if (buf && gst_buffer_map(buf, &map, GST_MAP_READ)) {
            const auto* f = reinterpret_cast<const float*>(map.data);
            samples.insert(samples.end(), f, f + map.size / sizeof(float));
            gst_buffer_unmap(buf, &map);
        }
        gst_sample_unref(s);
    }
    if (warnings) {
        auto w = p.warnings();
        warnings->insert(warnings->end(), w.begin(), w.end());
    }
    return samples;
}

struct VideoReader::Impl {
    std::unique_ptr<ClipPipeline> pipeline;
    GstAppSink* sink = nullptr;
    int width = 0, height = 0;
    double fps = 0.0;
    long frameCount = -1, framesRead = 0;
    double lastPts = -1.0;          // seconds; < 0 before the first frame
    std::vector<std::string> retimed;  // one note per re-timed frame (first few)
    long retimedCount = 0;
    bool lastCorrupted = false;
    long corrupted = 0;
};

VideoReader::VideoReader() : impl_(std::make_unique<Impl>()) {}
VideoReader::VideoReader(const std::string& path) : VideoReader() { open(path); }
VideoReader::~VideoReader() = default;

void VideoReader::open(const std::string& path)
{
    close();
    auto p = std::make_unique<ClipPipeline>(path,
        "videoconvert ! video/x-raw,format=BGR ! appsink name=hf_video sync=false max-buffers=4 "
        "enable-last-sample=false",
        std::string());
    p->preroll();
    if (!p->hasVideo()) p->fail("has no video stream.");
    GstAppSink* sink = p->sink("hf_video");
    GstSample* preroll = gst_app_sink_pull_preroll(sink);
    GstVideoInfo vi;
    if (!preroll || !gst_video_info_from_caps(&vi, gst_sample_get_caps(preroll))) {
        if (preroll) gst_sample_unref(preroll);
        p->fail("has a video stream without usable caps.");
    }
    gst_sample_unref(preroll);
    impl_->width = GST_VIDEO_INFO_WIDTH(&vi);
    impl_->height = GST_VIDEO_INFO_HEIGHT(&vi);
    impl_->fps = GST_VIDEO_INFO_FPS_D(&vi) > 0 ? double(GST_VIDEO_INFO_FPS_N(&vi)) / GST_VIDEO_INFO_FPS_D(&vi) : 0.0;
    const double duration = p->durationSeconds();
    impl_->frameCount = duration > 0 && impl_->fps > 0 ? std::lround(duration * impl_->fps) : -1;
    impl_->framesRead = 0;
    impl_->lastPts = -1.0;
    impl_->retimed.clear();
    impl_->retimedCount = 0;
    impl_->lastCorrupted = false;
    impl_->corrupted = 0;
    p->play();
    impl_->sink = sink;
    impl_->pipeline = std::move(p);
}

void VideoReader::close()
{
    impl_->pipeline.reset();
    impl_->sink = nullptr;
}

bool VideoReader::isOpen() const { return impl_->pipeline != nullptr; }

bool VideoReader::next(cv::Mat& bgr, double& ptsSeconds, bool& corrupted)
{
    const bool more = next(bgr, ptsSeconds);
    corrupted = more && lastFrameCorrupted();
    return more;
}

bool VideoReader::next(cv::Mat& bgr, double& ptsSeconds)
{
    if (!impl_->pipeline) throw InvalidArgument("VideoReader::next called without an open clip.");
    GstSample* s = impl_->pipeline->pull(impl_->sink);
    if (!s) return false;
    GstVideoInfo vi;
    GstBuffer* buf = gst_sample_get_buffer(s);
    GstVideoFrame frame;
    if (!buf || !gst_video_info_from_caps(&vi, gst_sample_get_caps(s)) ||
        !gst_video_frame_map(&frame, &vi, buf, GST_MAP_READ)) {
        gst_sample_unref(s);
        impl_->pipeline->fail("produced a video frame that cannot be mapped.");
    }
    // Stride-correct wrap (rows of BGR are padded to 4 bytes at odd widths).
    cv::Mat(GST_VIDEO_FRAME_HEIGHT(&frame), GST_VIDEO_FRAME_WIDTH(&frame), CV_8UC3,
        GST_VIDEO_FRAME_PLANE_DATA(&frame, 0), GST_VIDEO_FRAME_PLANE_STRIDE(&frame, 0))
        .copyTo(bgr);
    gst_video_frame_unmap(&frame);
    impl_->lastCorrupted = GST_BUFFER_FLAG_IS_SET(buf, GST_BUFFER_FLAG_CORRUPTED);
    impl_->corrupted += impl_->lastCorrupted;
    const GstSegment* seg = gst_sample_get_segment(s);
    const GstClockTime pts = GST_BUFFER_PTS(buf);
    const GstClockTime st = seg && GST_CLOCK_TIME_IS_VALID(pts) ? gst_segment_to_stream_time(seg, GST_FORMAT_TIME, pts) : pts;
    // Without a PTS the frame index at the announced rate is the best guess; NaN if that is unknown too.
    ptsSeconds = GST_CLOCK_TIME_IS_VALID(st) ? double(st) / GST_SECOND
                 : impl_->fps > 0           ? double(impl_->framesRead) / impl_->fps
                                            : std::nan("");
    // Every stage relies on strictly increasing frame times (muxers refuse
    // anything else). Damaged clips repeat a PTS (GRID bbizzn frames 1–2
    // are both 0.08 s): place such a frame one frame period after the
    // previous one and say so once.
    const double period = impl_->fps > 0 ? 1.0 / impl_->fps : 0.04;
    // (Half a period of margin: re-timed values are sums of doubles.)
    if (impl_->lastPts >= 0 && !(ptsSeconds > impl_->lastPts + 0.5 * period)) {
        if (impl_->retimedCount++ == 0)
            impl_->retimed.push_back("frame " + std::to_string(impl_->framesRead) + " has time " +
                                     (std::isnan(ptsSeconds) ? std::string("none") : std::to_string(ptsSeconds)) +
                                     " s, not after the previous frame; re-timed to follow it");
        ptsSeconds = impl_->lastPts + period;
    }
    impl_->lastPts = ptsSeconds;
    impl_->width = bgr.cols;
    impl_->height = bgr.rows;
    ++impl_->framesRead;
    gst_sample_unref(s);
    return true;
}

int VideoReader::width() const { return impl_->width; }
int VideoReader::height() const { return impl_->height; }
double VideoReader::fps() const { return impl_->fps; }
long VideoReader::frameCount() const { return impl_->frameCount; }
long VideoReader::framesRead() const { return impl_->framesRead; }
bool VideoReader::lastFrameCorrupted() const { return impl_->lastCorrupted; }
long VideoReader::corruptedFrames() const { return impl_->corrupted; }

long leadingCorruptedFrames(const std::string& path)
{
    VideoReader reader(path);
    cv::Mat bgr;
    double pts = 0;
    long n = 0;
    while (reader.next(bgr, pts) && reader.lastFrameCorrupted()) ++n;
    return n;
}
std::vector<std::string> VideoReader::warnings() const
{
    std::vector<std::string> w = impl_->pipeline ? impl_->pipeline->warnings() : std::vector<std::string>();
    w.insert(w.end(), impl_->retimed.begin(), impl_->retimed.end());
    return w;
}

}  // namespace hf::gst
