// Writes a whole synthetic GRID-like corpus to a folder:
//   video/<id>.mpg        (through the caller's encoder; lib/ has no codecs)
//   align/<id>.align      exact word alignments (GRID format)
//   truth/<id>.landmarks  exact landmarks (landmark file, method "truth")
//   truth/<id>.params.csv per-frame drive parameters
//   splits/train.txt, splits/test.txt (every 10th id in sorted order -> test)
//   README.md             how it was generated
// With no encoder ("frames only") it writes frames/<id>/NNN.png and
// audio/<id>.wav instead of the video.
#pragma once

#include "hierface/core/progress.hpp"
#include "hierface/synthetic/speaker.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace hf::synthetic {

struct CorpusOptions {
    int clips = 20;
    std::uint64_t seed = 1;
    SpeakerOptions speaker;
    std::string videoExtension = "mpg";
    std::string generator = "hierface synthetic";  // recorded in README.md
};

// Encodes one clip to `path` (video frames from speaker.renderFrame, audio
// clip.audio), writing atomically; throws hf::IoError on failure.
using ClipEncoder = std::function<void(const std::string& path, SyntheticSpeaker& speaker, const SyntheticClip& clip)>;

struct CorpusSummary {
    std::vector<std::string> ids;  // in generation order
    int train = 0, test = 0;
    long frames = 0;
    double audioSeconds = 0.0;
    double elapsedSeconds = 0.0;
};

// Throws hf::IoError when outDir cannot be created or written, when
// espeak-ng is missing, or when encoding fails; hf::InvalidArgument for
// clips < 1 or more clips than distinct GRID sentences.
// Progress is reported once per finished clip (detail = clip id).
CorpusSummary writeCorpus(const std::string& outDir, const CorpusOptions& options, const ClipEncoder& encoder,
                          const Progress& progress = {});

// Writes mono float samples as a 16-bit PCM WAV, atomically. Throws hf::IoError.
void writeWav(const std::string& path, const std::vector<float>& mono, int sampleRate);

}  // namespace hf::synthetic
