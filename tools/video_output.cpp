#include "video_output.hpp"

#include "cli.hpp"
#include "clip_tracking.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

namespace fsys = std::filesystem;

namespace hf::cli {

std::vector<Landmarks> clipLandmarks(const ClipEntry& clip, const std::string& dir, const std::string& predictor)
{
    LandmarkTrack track;
    if (!dir.empty()) {
        const std::string path = (fsys::path(dir) / (clip.id + ".landmarks")).string();
        if (!fsys::exists(path)) throw IoError("no landmark file " + path + " for clip " + clip.videoPath + ".");
        track = readLandmarkFile(path);
    } else {
        if (auto t = knownTrack(clip)) {
            track = std::move(*t);
        } else {
            const std::string path = landmarkPathFor(clip, {});
            std::fprintf(stderr, "landmarks: tracking %s with dlib (cached as %s)\n", clip.videoPath.c_str(), path.c_str());
            track::TrackerOptions opt;
            opt.dlib.predictorPath = predictor;
            track::LandmarkTracker tracker(opt);
            track = processClip(clip, tracker, nullptr, {}, [] {});
            writeLandmarkFile(path, track);
        }
    }
    int n = 0;
    for (const auto& f : track.frames) n = std::max(n, f.index + 1);
    std::vector<Landmarks> out(static_cast<size_t>(n), Landmarks::Constant(std::numeric_limits<double>::quiet_NaN()));
    for (const auto& f : track.frames)
        if (f.hasFace() && f.index >= 0 && f.points.allFinite()) out[static_cast<size_t>(f.index)] = f.points;
    return out;
}

cv::Size parseFrameSize(const std::string& text, const std::string& option)
{
    int w = 0, h = 0;
    char tail = 0;
    if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0 || w % 2 || h % 2 || w > 8192 ||
        h > 8192)
        throw UsageError("--" + option + " needs WIDTHxHEIGHT with even sides up to 8192, not '" + text + "'");
    return {w, h};
}


namespace {

gst::MediaWriterOptions mp4Options(cv::Size size, FrameRate fps, int quantizer, bool audio, int sampleRate)
{
    if (quantizer < 0 || quantizer > 50)
        throw InvalidArgument("the video quantiser must be between 0 and 50, not " + std::to_string(quantizer) + ".");
    gst::MediaWriterOptions o;
    o.width = size.width;
    o.height = size.height;
    o.fpsNum = fps.num;
    o.fpsDen = fps.den;
    o.container = gst::Container::Mp4;
    o.quantizer = quantizer;
    // Slower than the writer's default, for smaller files at the same
    // quantiser; still far faster than rendering.
    o.speedPreset = "medium";
    o.channels = audio ? 1 : 0;
    o.sampleRate = audio ? sampleRate : 44100;
    o.audioBitrate = 160000;
    return o;
}

}  // namespace

Mp4Output::Mp4Output(const std::string& path, cv::Size size, FrameRate fps, int quantizer, std::vector<float> audio,
                     int sampleRate)
    : writer_(path, mp4Options(size, fps, quantizer, !audio.empty(), sampleRate)),
      audio_(std::move(audio)),
      fps_(fps),
      rate_(sampleRate)
{
}

void Mp4Output::feedAudioUntil(std::size_t sample)
{
    sample = std::min(sample, audio_.size());
    if (sample <= audioDone_) return;
    writer_.writeAudio(audio_.data() + audioDone_, sample - audioDone_);
    audioDone_ = sample;
}

void Mp4Output::write(const cv::Mat& bgr)
{
    writer_.writeVideo(bgr);
    ++frames_;
    if (!audio_.empty())
        feedAudioUntil(static_cast<std::size_t>(static_cast<long long>(frames_) * rate_ * fps_.den / fps_.num));
}

void Mp4Output::finish()
{
    if (!audio_.empty()) feedAudioUntil(audio_.size());
    writer_.finish();
}

}  // namespace hf::cli
