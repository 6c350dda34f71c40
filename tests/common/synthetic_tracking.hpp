// Synthetic-speaker footage for the DSM tracker's tests (tests/lib/
// test_track.cpp) and benchmark (bench/bench_track.cpp): seeded babble
// makes the mouth open, round and spread in many ways without espeak-ng,
// identical on every machine. No GoogleTest here: the benchmark links it.
#pragma once

#include "hierface/core/landmark_scheme.hpp"
#include "hierface/synthetic/speaker.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace hf::test {

// Bursts of two tones of random pitch and level between silences, `seconds`
// long at `rate` Hz; the same seed gives the same samples.
std::vector<float> babble(std::uint64_t seed, int rate, double seconds);

// A 3-s babble clip of `speaker` (clip seed `seed`) rendered frame by frame.
struct TrackingClip {
    std::vector<cv::Mat> gray;         // CV_8UC1 frames
    std::vector<Landmarks> truth;      // each frame's exact landmarks
    std::vector<double> open;          // each frame's mouth opening drive
};
TrackingClip renderTrackingClip(synthetic::SyntheticSpeaker& speaker, std::uint64_t seed);

// The tracker's usual set-up: speaker seed 7; 50 training frames (every
// third frame of clips 101 and 202) and the held-out clip 303 to track.
struct TrackingSet {
    std::vector<cv::Mat> trainGray;
    std::vector<Landmarks> trainTruth;
    TrackingClip test;
};
TrackingSet syntheticTrackingSet();

}  // namespace hf::test
