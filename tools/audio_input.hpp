// Reading speech for the CLI: any clip or audio file through the media
// reader, resampled to the analysis rate, with checks for unusable audio.
#pragma once

#include <string>
#include <vector>

namespace hf::cli {

// Mono samples at `sampleRate`. Throws hf::Error (one sentence naming the
// file) when the file cannot be read or holds no samples; warns on stderr
// when the audio is silent or clipped, since features of such audio are
// valid but meaningless.
std::vector<float> readSpeech(const std::string& path, int sampleRate, const std::string& command);

}  // namespace hf::cli
