// Mouth behaviour in silence (issue: "no chatter, no gaping, no snapping
// shut"): over the video frames inside GRID `sil` segments (2 frames in
// from each edge), pooled over sentences, the synthesised inner-lip gap
// against the real one. A model is calm when the synthetic opening's s.d.
// is at most 1.5 × the real one's and its mean lies within one real s.d.
// of the real mean.
//
// Thread safety: value type; not shared.
#pragma once

#include <vector>

namespace hf::eval {

struct SilenceScores {
    int frames = 0;
    double synthMean = 0.0, synthSd = 0.0, truthMean = 0.0, truthSd = 0.0;  // px

    double sdRatio() const;     // synthSd / truthSd (NaN without frames)
    double meanOffset() const;  // |synthMean − truthMean| / truthSd
    bool calm() const { return sdRatio() <= 1.5 && meanOffset() <= 1.0; }
};

class SilenceAccumulator {
public:
    // opening*: per scored frame (TrajectoryScores::openingSynth/Truth),
    // frames: each one's video frame (TrajectoryScores::openingFrames);
    // still: per video frame, whether to pool it (stillFrames of
    // detail_meter.hpp: GRID sil, 2 frames in from each edge).
    void add(const std::vector<double>& openingSynth, const std::vector<double>& openingTruth,
             const std::vector<int>& frames, const std::vector<bool>& still);
    void merge(const SilenceAccumulator& other);  // pools another's frames in
    SilenceScores result() const;

private:
    std::vector<double> synth_, truth_;
};

}  // namespace hf::eval
