// The synthetic speaker: one face (seeded appearance) that speaks GRID
// sentences. A clip is generated in two steps: makeClip() computes speech,
// alignment, per-frame drive and exact landmarks; renderFrame() draws any
// frame on demand, so writers can stream frames into an encoder.
#pragma once

#include "hierface/core/landmark_file.hpp"
#include "hierface/synthetic/drive.hpp"
#include "hierface/synthetic/face_model.hpp"
#include "hierface/synthetic/face_renderer.hpp"
#include "hierface/synthetic/grid_speech.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hf::synthetic {

// Version of the generator; bump when output for a given seed changes.
constexpr const char* kSyntheticVersion = "1";

struct SpeakerOptions {
    RenderOptions render;
    UtteranceOptions speech;   // sample rate, clip duration, speed, pitch
    MouthDriveOptions mouth;
    PoseLimits pose;
    double fps = 25.0;
    std::string voice = "en";  // espeak-ng voice
};

// Ground truth of one frame.
struct FrameTruth {
    FaceParams params;
    Landmarks landmarks;
    FrameLighting light;
    AudioFrameFeatures audio;
    double jawDrop = 0.0;  // chin drop in pixels
};

struct SyntheticClip {
    std::string id;
    GridSentence sentence;
    std::uint64_t seed = 0;
    int speedWpm = 0;
    std::vector<float> audio;  // mono
    int sampleRate = 0;
    std::vector<AlignSegment> align;
    std::vector<FrameTruth> frames;
};

// Not thread-safe (the renderer and espeak cache are reused); use one
// speaker per thread. Output is a pure function of (seed, options, clip
// arguments) for a given espeak-ng and OpenCV build.
class SyntheticSpeaker {
public:
    // Throws hf::InvalidArgument for bad options.
    explicit SyntheticSpeaker(std::uint64_t seed, const SpeakerOptions& options = {});
    ~SyntheticSpeaker();

    // Speaks `sentence` with espeak-ng and derives everything else.
    // Throws hf::IoError when espeak-ng is missing or fails.
    SyntheticClip makeClip(const GridSentence& sentence, std::uint64_t clipSeed);

    // Drives the face from given audio (mono, any rate) instead of
    // espeak-ng; `align` is copied as is. Useful to animate other voices.
    SyntheticClip makeClipFromAudio(const std::string& id, std::vector<float> audio, int sampleRate,
                                    std::vector<AlignSegment> align, std::uint64_t clipSeed);

    // Requires 0 <= k < clip.frames.size(). Ensures out is CV_8UC3 BGR.
    void renderFrame(const SyntheticClip& clip, int k, cv::Mat& out);

    // The clip's landmarks as a landmark file (method "truth", confidence 1).
    LandmarkTrack truthTrack(const SyntheticClip& clip, const std::string& clipFile) const;

    // Per-frame drive parameters, CSV with a header row.
    static std::string paramsCsv(const SyntheticClip& clip, double fps);

    const FaceModel& model() const { return model_; }
    const SpeakerOptions& options() const { return opt_; }
    std::uint64_t seed() const { return seed_; }

private:
    std::uint64_t seed_;
    SpeakerOptions opt_;
    FaceModel model_;
    FaceRenderer renderer_;
    std::unique_ptr<Espeak> espeak_;  // created on first use
};

}  // namespace hf::synthetic
