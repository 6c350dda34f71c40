// Reading speech recordings through libsndfile (WAV, FLAC, AIFF, ...).
//
// Thread safety: reentrant (no shared state).
#pragma once

#include <string>
#include <vector>

namespace hf::audio {

struct AudioFileInfo {
    int sampleRate = 0;  // of the file
    int channels = 0;
    long frames = 0;     // samples per channel
};

// Header of an audio file. Throws hf::IoError when libsndfile cannot open it.
AudioFileInfo audioFileInfo(const std::string& path);

// True when libsndfile can read `path` as audio (it opens and has at least
// one channel and a sample rate): WAV, FLAC, Ogg, AIFF, ... . False for a
// missing or unreadable file and for anything else, video containers
// included (those need a media framework). Never throws.
bool isReadableAudioFile(const std::string& path);

// Reads the whole file as mono floats in [-1, 1] (channels averaged),
// resampled to `targetRate` Hz (0 keeps the file's rate) with Resampler.
// Throws hf::IoError naming the file when it is missing, unreadable or not
// an audio format libsndfile knows, or a read fails part-way, and
// hf::InvalidArgument for a bad targetRate.
std::vector<float> readAudioFile(const std::string& path, int targetRate,
                                 AudioFileInfo* info = nullptr);

}  // namespace hf::audio
