// The C++ face of the media reader: every stage that reads clips (training,
// tracking, evaluation, the CLI, tests) goes through clipsrc + appsink, so
// all of them see the same frames and the same timestamps (docs/platform.md,
// GRID .mpg timestamp trap).
//
// Errors: a missing or unreadable file throws hf::IoError; a file that is
// not media, lacks the requested stream, or cannot be decoded throws
// hf::FormatError. Messages are one sentence starting with the path.
//
// Thread safety: the free functions are thread-safe. A VideoReader is used
// by one thread at a time.
#pragma once

#include "hierface/core/frame_source.hpp"

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

namespace hf::gst {

// Initialises GStreamer once per process (no-op if the host already did)
// and registers `clipsrc` in-process, so no plugin path is needed.
// Thread-safe; cheap after the first call.
void ensureInit();

struct ClipInfo {
    bool hasVideo = false;
    bool hasAudio = false;
    int width = 0, height = 0;  // video frame size, 0 without video
    double fps = 0.0;           // video frame rate, 0 if unknown/variable
    double duration = 0.0;      // seconds, from the container; 0 if unknown
    int sampleRate = 0;         // audio rate of the file, 0 without audio
    int channels = 0;
};

// Opens the clip up to the first decoded buffers and reports its streams.
ClipInfo probeClip(const std::string& path);

// Streams BGR frames of a clip in presentation order.
class VideoReader : public FrameSource {
public:
    VideoReader();
    // As open(path).
    explicit VideoReader(const std::string& path);
    ~VideoReader() override;
    VideoReader(const VideoReader&) = delete;
    VideoReader& operator=(const VideoReader&) = delete;

    // Starts decoding `path` (closing any previous clip).
    // Throws hf::IoError / hf::FormatError (no video stream, not media).
    void open(const std::string& path);
    void close();
    bool isOpen() const;

    // Reads the next frame into `bgr` (CV_8UC3, reallocated only when the
    // size changes) and its PTS in seconds (stream time). Returns
    // false at the end of the clip. Throws hf::FormatError when decoding
    // fails mid-stream. Requires isOpen().
    bool next(cv::Mat& bgr, double& ptsSeconds);
    // The same as a FrameSource (library code that reads footage):
    // `corrupted` is lastFrameCorrupted().
    bool next(cv::Mat& bgr, double& ptsSeconds, bool& corrupted) override;

    int width() const;
    int height() const;
    double fps() const;
    // Frames announced by the container (duration × fps, rounded), -1 if
    // unknown; frames actually read may differ.
    long frameCount() const;
    long framesRead() const;
    // Whether the frame of the last next() could not be decoded: clipsrc's
    // GST_BUFFER_FLAG_CORRUPTED, e.g. the grey frames before a clip's first
    // key frame (hierface/gst/concealed_frames.hpp). Such a frame has no
    // face: callers leave it out of training and never paste onto it.
    bool lastFrameCorrupted() const;
    // Frames marked so far.
    long corruptedFrames() const;
    // Warnings posted while reading (e.g. a timestamp jump), one sentence each.
    std::vector<std::string> warnings() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// How many frames at the start of the clip cannot be decoded (the leading
// run lastFrameCorrupted() reports); reads only those frames and one more.
// Throws as VideoReader does.
long leadingCorruptedFrames(const std::string& path);

// The whole audio track as mono float samples in [-1, 1] at `sampleRate`
// (downmixed by audioconvert, resampled by audioresample). Throws
// hf::FormatError when the clip has no audio stream. Warnings posted while
// reading (timestamp jumps) are appended to `warnings` when given.
std::vector<float> readAudio(const std::string& path, int sampleRate = 16000,
                             std::vector<std::string>* warnings = nullptr);

}  // namespace hf::gst
