#include "hierface/gst/media_writer.hpp"

#include "hierface/core/error.hpp"
#include "hierface/gst/media_reader.hpp"

#include <gst/app/gstappsrc.h>
#include <gst/audio/audio.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace hf::gst {

namespace {

bool haveElement(const char* name)
{
    GstElementFactory* f = gst_element_factory_find(name);
    if (!f) return false;
    gst_object_unref(f);
    return true;
}

std::string need(const std::string& path, std::initializer_list<const char*> names, const char* package)
{
    for (const char* n : names)
        if (haveElement(n)) return n;
    throw IoError(withPath(path, std::string("cannot encode: GStreamer element '") + *names.begin() +
                                     "' is missing (install " + package + ")."));
}

std::string errorText(GstMessage* msg)
{
    GError* err = nullptr;
    gchar* dbg = nullptr;
    gst_message_parse_error(msg, &err, &dbg);
    std::string s = err ? err->message : "unknown GStreamer error";
    if (GST_MESSAGE_SRC(msg)) {
        gchar* name = gst_object_get_name(GST_MESSAGE_SRC(msg));
        s += std::string(" (") + (name ? name : "?") + ")";
        g_free(name);
    }
    if (err) g_error_free(err);
    g_free(dbg);
    return s;
}

}  // namespace

struct MediaWriter::Impl {
    std::string path, tmp;
    MediaWriterOptions opt;
    GstElement* pipeline = nullptr;
    GstElement* vsrc = nullptr;
    GstElement* asrc = nullptr;
    GstVideoInfo vinfo;
    long frames = 0;
    long samples = 0;
    bool finished = false;

    ~Impl()
    {
        if (vsrc) gst_object_unref(vsrc);
        if (asrc) gst_object_unref(asrc);
        if (pipeline) {
            gst_element_set_state(pipeline, GST_STATE_NULL);
            gst_object_unref(pipeline);
        }
        if (!finished && !tmp.empty()) {
            std::error_code ec;
            std::filesystem::remove(tmp, ec);
        }
    }

    [[noreturn]] void fail(const std::string& why)
    {
        throw IoError(withPath(path, "cannot encode: " + why + "."));
    }

    // Surfaces an error posted while streaming, so a broken encoder stops
    // the caller at the next write instead of at finish().
    void checkBus()
    {
        GstBus* bus = gst_element_get_bus(pipeline);
        GstMessage* msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
        gst_object_unref(bus);
        if (msg) {
            const std::string e = errorText(msg);
            gst_message_unref(msg);
            fail(e);
        }
    }
};

MediaWriter::MediaWriter(const std::string& path, const MediaWriterOptions& options) : impl_(new Impl)
{
    Impl& m = *impl_;
    m.path = path;
    m.opt = options;
    const MediaWriterOptions& o = options;
    if (o.width <= 0 || o.height <= 0 || o.fpsNum <= 0 || o.fpsDen <= 0)
        throw InvalidArgument(withPath(path, "the video size and frame rate must be positive."));
    if (o.channels < 0 || (o.channels > 0 && o.sampleRate <= 0))
        throw InvalidArgument(withPath(path, "the audio needs a positive sample rate and a channel count >= 0."));
    ensureInit();

    std::string venc, aenc, mux;
    switch (o.container) {
    case Container::MpegPs: {
        // avenc_mpeg1video in gst-libav 1.22 + FFmpeg 5.1 rejects every frame
        // rate ("does not support 1000000000/1 fps"), so mjpegtools'
        // mpeg2enc in its MPEG-1 profile comes first.
        const std::string v = need(path, {"mpeg2enc", "avenc_mpeg1video"}, "gstreamer1.0-plugins-bad or -libav");
        venc = v == "mpeg2enc" ? "mpeg2enc format=0 bitrate=" + std::to_string(o.videoBitrate / 1000)
                               : "avenc_mpeg1video bitrate=" + std::to_string(o.videoBitrate);
        venc += " ! mpegvideoparse";
        need(path, {"mpegvideoparse"}, "gstreamer1.0-plugins-bad");
        aenc = need(path, {"avenc_mp2"}, "gstreamer1.0-libav") + " bitrate=" + std::to_string(o.audioBitrate) +
               " ! mpegaudioparse";
        // libav's MPEG-1 Systems muxer is GRID's own format; mpegpsmux output
        // loses its first GOPs when read back through mpegvideoparse.
        mux = need(path, {"avmux_mpeg", "mpegpsmux"}, "gstreamer1.0-libav");
        break;
    }
    case Container::Mp4:
    case Container::Mkv: {
        need(path, {"x264enc"}, "gstreamer1.0-plugins-ugly");
        venc = "x264enc pass=quant quantizer=" + std::to_string(o.quantizer) + " speed-preset=" + o.speedPreset +
               " ! h264parse";
        if (o.container == Container::Mp4) {
            const std::string a = need(path, {"avenc_aac", "voaacenc"}, "gstreamer1.0-libav");
            aenc = a + " bitrate=" + std::to_string(o.audioBitrate) + " ! aacparse";
            mux = need(path, {"mp4mux"}, "gstreamer1.0-plugins-good");
        } else {
            aenc = need(path, {"vorbisenc"}, "gstreamer1.0-plugins-base");
            mux = need(path, {"matroskamux"}, "gstreamer1.0-plugins-good");
        }
        break;
    }
    }

    std::string desc = "appsrc name=vsrc ! videoconvert ! video/x-raw,format=I420 ! " + venc + " ! queue ! " + mux +
                       " name=mux ! filesink name=sink";
    if (o.channels > 0) desc += " appsrc name=asrc ! audioconvert ! audioresample ! " + aenc + " ! queue ! mux.";
    GError* err = nullptr;
    m.pipeline = gst_parse_launch(desc.c_str(), &err);
    if (!m.pipeline || err) {
        const std::string e = err ? err->message : "unknown error";
        if (err) g_error_free(err);
        m.fail("cannot build the encoding pipeline (" + e + ")");
    }

    static std::atomic<unsigned> counter{0};
    m.tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    GstElement* sink = gst_bin_get_by_name(GST_BIN(m.pipeline), "sink");
    g_object_set(sink, "location", m.tmp.c_str(), nullptr);
    gst_object_unref(sink);

    gst_video_info_set_format(&m.vinfo, GST_VIDEO_FORMAT_BGR, o.width, o.height);
    GST_VIDEO_INFO_FPS_N(&m.vinfo) = o.fpsNum;
    GST_VIDEO_INFO_FPS_D(&m.vinfo) = o.fpsDen;
    GstCaps* vcaps = gst_video_info_to_caps(&m.vinfo);
    m.vsrc = gst_bin_get_by_name(GST_BIN(m.pipeline), "vsrc");
    g_object_set(m.vsrc, "caps", vcaps, "format", GST_FORMAT_TIME, "is-live", FALSE, "block", FALSE, "max-bytes",
                 static_cast<guint64>(0), nullptr);
    gst_caps_unref(vcaps);
    if (o.channels > 0) {
        GstCaps* acaps = gst_caps_new_simple("audio/x-raw", "format", G_TYPE_STRING, "F32LE", "layout", G_TYPE_STRING,
                                             "interleaved", "rate", G_TYPE_INT, o.sampleRate, "channels", G_TYPE_INT,
                                             o.channels, nullptr);
        if (o.channels > 2)
            gst_caps_set_simple(acaps, "channel-mask", GST_TYPE_BITMASK,
                                gst_audio_channel_get_fallback_mask(o.channels), nullptr);
        m.asrc = gst_bin_get_by_name(GST_BIN(m.pipeline), "asrc");
        g_object_set(m.asrc, "caps", acaps, "format", GST_FORMAT_TIME, "is-live", FALSE, "block", FALSE, "max-bytes",
                     static_cast<guint64>(0), nullptr);
        gst_caps_unref(acaps);
    }

    if (gst_element_set_state(m.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
        m.checkBus();
        m.fail("the pipeline does not start (is the folder writable?)");
    }
}

MediaWriter::~MediaWriter() = default;

void MediaWriter::writeVideo(const cv::Mat& bgr, double ptsSeconds)
{
    Impl& m = *impl_;
    if (m.finished) throw InvalidArgument(withPath(m.path, "writeVideo after finish()."));
    if (bgr.type() != CV_8UC3 || bgr.cols != m.opt.width || bgr.rows != m.opt.height)
        throw InvalidArgument(withPath(m.path, "frames must be " + std::to_string(m.opt.width) + "x" +
                                                   std::to_string(m.opt.height) + " CV_8UC3 BGR."));
    GstBuffer* buf = gst_buffer_new_allocate(nullptr, GST_VIDEO_INFO_SIZE(&m.vinfo), nullptr);
    GstMapInfo map;
    gst_buffer_map(buf, &map, GST_MAP_WRITE);
    const int stride = GST_VIDEO_INFO_PLANE_STRIDE(&m.vinfo, 0);
    for (int y = 0; y < bgr.rows; ++y) std::memcpy(map.data + static_cast<size_t>(y) * stride, bgr.ptr(y), bgr.cols * 3);
    gst_buffer_unmap(buf, &map);
    const GstClockTime frameDur = gst_util_uint64_scale(GST_SECOND, m.opt.fpsDen, m.opt.fpsNum);
    GST_BUFFER_PTS(buf) = ptsSeconds >= 0.0 ? static_cast<GstClockTime>(ptsSeconds * GST_SECOND + 0.5)
                                            : gst_util_uint64_scale(GST_SECOND, static_cast<guint64>(m.frames) * m.opt.fpsDen, m.opt.fpsNum);
    GST_BUFFER_DURATION(buf) = frameDur;
    if (gst_app_src_push_buffer(GST_APP_SRC(m.vsrc), buf) != GST_FLOW_OK) {
        m.checkBus();
        m.fail("the video encoder stopped accepting frames");
    }
    ++m.frames;
    m.checkBus();
}

void MediaWriter::writeAudio(const float* interleaved, std::size_t frames)
{
    Impl& m = *impl_;
    if (m.finished) throw InvalidArgument(withPath(m.path, "writeAudio after finish()."));
    if (!m.asrc) throw InvalidArgument(withPath(m.path, "the writer was opened without audio (channels = 0)."));
    if (frames == 0) return;
    const size_t bytes = frames * static_cast<size_t>(m.opt.channels) * sizeof(float);
    GstBuffer* buf = gst_buffer_new_allocate(nullptr, bytes, nullptr);
    gst_buffer_fill(buf, 0, interleaved, bytes);
    GST_BUFFER_PTS(buf) = gst_util_uint64_scale(static_cast<guint64>(m.samples), GST_SECOND, m.opt.sampleRate);
    GST_BUFFER_DURATION(buf) =
        gst_util_uint64_scale(static_cast<guint64>(m.samples + static_cast<long>(frames)), GST_SECOND, m.opt.sampleRate) -
        GST_BUFFER_PTS(buf);
    if (gst_app_src_push_buffer(GST_APP_SRC(m.asrc), buf) != GST_FLOW_OK) {
        m.checkBus();
        m.fail("the audio encoder stopped accepting samples");
    }
    m.samples += static_cast<long>(frames);
    m.checkBus();
}

void MediaWriter::finish()
{
    Impl& m = *impl_;
    if (m.finished) return;
    gst_app_src_end_of_stream(GST_APP_SRC(m.vsrc));
    if (m.asrc) gst_app_src_end_of_stream(GST_APP_SRC(m.asrc));
    GstBus* bus = gst_element_get_bus(m.pipeline);
    // Generous: encoding runs at many times real time.
    const GstClockTime timeout = 120 * GST_SECOND + gst_util_uint64_scale(GST_SECOND, 2 * m.frames * m.opt.fpsDen, m.opt.fpsNum);
    GstMessage* msg = gst_bus_timed_pop_filtered(bus, timeout, static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    gst_object_unref(bus);
    std::string error;
    if (!msg)
        error = "the encoder did not finish within the time limit";
    else if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR)
        error = errorText(msg);
    if (msg) gst_message_unref(msg);
    gst_element_set_state(m.pipeline, GST_STATE_NULL);
    if (!error.empty()) m.fail(error);
    if (std::rename(m.tmp.c_str(), m.path.c_str()) != 0) m.fail(std::string("cannot rename the temporary file: ") + std::strerror(errno));
    m.finished = true;
}

long MediaWriter::framesWritten() const
{
    return impl_->frames;
}

long MediaWriter::sampleFramesWritten() const
{
    return impl_->samples;
}

FrameRate frameRateOf(double fps)
{
    if (!(fps > 0) || !std::isfinite(fps)) return {};
    const int whole = static_cast<int>(std::max(1L, std::lround(fps)));
    if (std::abs(fps - whole) < 1e-4 * fps) return {whole, 1};
    const long ntsc = std::lround(fps * 1.001);
    if (std::abs(fps * 1.001 - static_cast<double>(ntsc)) < 1e-4 * fps) return {static_cast<int>(ntsc) * 1000, 1001};
    return {whole, 1};
}

}  // namespace hf::gst
