// What moves the synthetic face: a speech-driven mouth (from the clip's
// own audio, so audio-to-visual models have a real, learnable but not
// trivial mapping to find), blinks, brow raises and a slow head sway.
#pragma once

#include "hierface/synthetic/face_model.hpp"
#include "hierface/synthetic/rng.hpp"

#include <array>
#include <vector>

namespace hf::synthetic {

// Acoustic description of one video frame's 40 ms of audio.
struct AudioFrameFeatures {
    double loudnessDb = -120.0;  // RMS level, dB re full scale
    double centroidHz = 0.0;     // spectral centroid over 80 Hz - 8 kHz
    double lowRatio = 0.0;       // energy below 1 kHz / energy 80 Hz - 8 kHz
};

// Frame k of a `fps` video covers audio samples [k*rate/fps, (k+1)*rate/fps).
// Samples past the end of `mono` count as silence.
// Requires rate > 0, fps > 0, numFrames >= 0. Thread-safe.
std::vector<AudioFrameFeatures> analyseAudio(const std::vector<float>& mono, int rate, int numFrames,
                                             double fps = 25.0);

// Mapping from acoustics to mouth targets and the attack/release
// smoothing applied to them (per-frame smoothing coefficients in (0, 1]).
struct MouthDriveOptions {
    double gateDb = -45.0;      // below: silence, mouth closes
    double fullDb = -16.0;      // at and above: fully open target
    double attackOpen = 0.6, releaseOpen = 0.3;
    double attackShape = 0.4, releaseShape = 0.3;  // rounding and width
};

struct MouthTrack {
    std::vector<double> open, width, round;
};

// Targets: opening from loudness (smaller for fricatives, whose energy sits
// above 3.5 kHz), rounding from a low-heavy spectrum, width opposite to
// rounding and wider for bright spectra; one frame of anticipation, then
// attack/release smoothing. Frames below the gate drive the mouth shut and
// it snaps to exactly closed once nearly there.
MouthTrack mouthFromAudio(const std::vector<AudioFrameFeatures>& audio, const MouthDriveOptions& options = {});

// Blinks at natural intervals (2-6 s, log-normal around 3.5 s), each
// closing over 3 frames and reopening over 7. Returns closure per frame.
std::vector<double> blinkTrack(int numFrames, double fps, Rng& rng);

// 0-2 brow raises per clip, started at one of `onsets` (frame numbers,
// e.g. word starts; any frame when empty): rise 6 frames, hold 3, fall 10,
// slightly asymmetric. Returns (image-left, image-right) per frame.
std::vector<std::array<double, 2>> browTrack(int numFrames, double fps, const std::vector<int>& onsets, Rng& rng);

struct PoseLimits {
    double translation = 5.0;  // pixels, each axis
    double rotationDeg = 3.0;
};

// Slow smooth head sway: a damped random oscillator (about 0.25 Hz) per
// axis squashed by tanh, so |tx|, |ty| < limits.translation and
// |rot| < limits.rotationDeg always hold.
std::vector<FacePose> poseWalk(int numFrames, double fps, Rng& rng, const PoseLimits& limits = {});

}  // namespace hf::synthetic
