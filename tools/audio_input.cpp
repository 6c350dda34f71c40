#include "audio_input.hpp"

#include "hierface/audio/audio_file.hpp"
#include "hierface/core/error.hpp"
#include "hierface/gst/media_reader.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace hf::cli {

std::vector<float> readSpeech(const std::string& path, int sampleRate, const std::string& command)
{
    std::vector<std::string> warnings;
    std::vector<float> samples;
    // libsndfile only when no resampling is needed: every resampled path
    // (training clips, the mfcc element's pipelines, live input) goes through
    // GStreamer's audioresample, so one filter makes every feature.
    if (audio::isReadableAudioFile(path) && audio::audioFileInfo(path).sampleRate == sampleRate) {
        samples = audio::readAudioFile(path, sampleRate);
    } else {
        std::error_code ec;
        if (!std::filesystem::exists(path, ec)) throw IoError(withPath(path, "no such file."));
        samples = gst::readAudio(path, sampleRate, &warnings);
    }
    for (const auto& w : warnings) std::fprintf(stderr, "hierface %s: warning: %s\n", command.c_str(), w.c_str());
    if (samples.empty()) throw DataError(withPath(path, "the audio track holds no samples"));

    double energy = 0.0;
    long clipped = 0;
    for (float s : samples) {
        energy += double(s) * s;
        clipped += std::fabs(s) >= 0.999f;
    }
    const double rms = std::sqrt(energy / samples.size());
    if (rms < 1e-4)  // below -80 dBFS: nothing to analyse
        std::fprintf(stderr, "hierface %s: warning: %s is silent (RMS %.1f dBFS)\n", command.c_str(), path.c_str(),
                     20 * std::log10(std::max(rms, 1e-12)));
    if (clipped > static_cast<long>(samples.size() / 100))
        std::fprintf(stderr, "hierface %s: warning: %s is clipped (%.1f%% of samples at full scale)\n",
                     command.c_str(), path.c_str(), 100.0 * clipped / samples.size());
    return samples;
}

}  // namespace hf::cli
