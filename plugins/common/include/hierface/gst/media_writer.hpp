// Encodes BGR frames and float audio into a media file through GStreamer
// (appsrc -> encoders -> muxer -> filesink). Used by the synthetic corpus
// writer (MPEG-1 program streams like GRID) and by later stages that write
// re-dubbed MP4s.
//
// Errors: every failure (missing encoder plugin, unwritable folder, an
// encoder or muxer error) throws hf::IoError with one sentence naming the
// output path; wrong frame sizes/types throw hf::InvalidArgument.
//
// Memory: buffers are queued without blocking; interleave writeVideo and
// writeAudio in time (e.g. one frame, then its 40 ms of audio) to keep the
// queues short, since the muxer consumes both streams in step.
//
// Thread safety: one writer is used by one thread at a time.
#pragma once

#include <opencv2/core.hpp>

#include <cstddef>
#include <memory>
#include <string>

namespace hf::gst {

// x264's constant quantiser used by default: 18 is at least as good as
// crf 18 (crf lets complex frames go above its nominal quantiser).
constexpr int kDefaultVideoQuantizer = 18;

// A frame rate as a fraction, as the container stores it.
struct FrameRate {
    int num = 25, den = 1;
    double value() const { return static_cast<double>(num) / den; }
};

// The fraction for a measured rate: NTSC-style rates (29.97, 23.976, 59.94)
// become n·1000/1001, others the nearest integer; a rate <= 0 (unknown)
// gives 25/1. Rounding 29.97 to 30 would drift 3.6 s an hour from the audio.
FrameRate frameRateOf(double fps);

enum class Container {
    MpegPs,  // MPEG-1 system stream (avmux_mpeg): MPEG-1 video (mpeg2enc format=0) + MP2 audio
    Mp4,     // H.264 (x264enc, constant quantiser) + AAC (avenc_aac or voaacenc)
    Mkv,     // H.264 (x264enc) + Vorbis
};

struct MediaWriterOptions {
    int width = 360;
    int height = 288;
    int fpsNum = 25;
    int fpsDen = 1;
    int sampleRate = 44100;  // of the samples given to writeAudio
    int channels = 2;        // 0 = video only
    Container container = Container::MpegPs;
    int videoBitrate = 1150000;  // bits/s, MPEG-1 (GRID clips are about 1.2 Mbit/s)
    int audioBitrate = 128000;   // bits/s, MP2 / AAC
    int quantizer = 21;          // x264 constant quantiser (0-50, lower = better), Mp4/Mkv
    std::string speedPreset = "faster";  // x264 speed-preset, Mp4/Mkv
};

class MediaWriter {
public:
    // Starts the pipeline writing to a temporary file beside `path`.
    // Throws hf::IoError (missing plugin, cannot write), hf::InvalidArgument (options).
    MediaWriter(const std::string& path, const MediaWriterOptions& options = {});
    // Without finish() the partial output is discarded.
    ~MediaWriter();
    MediaWriter(const MediaWriter&) = delete;
    MediaWriter& operator=(const MediaWriter&) = delete;

    // Appends one frame: CV_8UC3 BGR of the configured size. ptsSeconds < 0
    // means "next frame" (frames written so far / fps).
    void writeVideo(const cv::Mat& bgr, double ptsSeconds = -1.0);
    // Appends `frames` sample frames of interleaved float audio in [-1, 1]
    // (frames * channels values). Requires channels > 0.
    void writeAudio(const float* interleaved, std::size_t frames);

    // Ends the streams, waits for the muxer to finish, checks for errors
    // and renames the temporary file over `path`. Throws hf::IoError.
    void finish();

    long framesWritten() const;
    long sampleFramesWritten() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace hf::gst
