// Reading speech for the CLI, with checks for unusable audio. Audio files
// libsndfile reads (WAV, FLAC, Ogg, ...) at the analysis rate go straight to
// lib/audio's reader, so `hierface features x.wav` never starts GStreamer
// (its initialisation and registry cost more than the analysis); anything
// that needs resampling, and anything else (video clips), goes through the
// media reader (GStreamer decodebin, audioresample) — the one resampler of
// every feature path, the mfcc element's pipelines and live input included.
#pragma once

#include <string>
#include <vector>

namespace hf::cli {

// Mono samples at `sampleRate`. Throws hf::Error (one sentence naming the
// file) when the file is missing, cannot be read or holds no samples; warns
// on stderr when the audio is silent or clipped, since features of such
// audio are valid but meaningless.
std::vector<float> readSpeech(const std::string& path, int sampleRate, const std::string& command);

}  // namespace hf::cli
