// Frames of a keyframe animation at a fixed rate (50 Hz by default), as
// the keyframesrc element and the CLI stream them: which nodes go out, in
// what order, how many frames, and each frame's concatenated c vector.
//
// Output nodes: the requested names in the given order, or by default every
// animated node (keys or auto-blink) in target (model) order.
// Frame count: duration × rate rounded up (frame i covers [i/rate,
// (i+1)/rate)); duration < 0 = automatic: the last key + 1 s, or unbounded
// (frameCount() = -1) when nothing is keyed but auto-blink is on.
//
// Thread safety: not reentrant (owns a Keyframes); one per thread.
#pragma once

#include "hierface/animation/keyframes.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace hf::animation {

struct KeyframePlayerOptions {
    std::vector<std::string> nodes;  // empty: every animated node
    double duration = -1.0;          // s; < 0 automatic (see above)
    int rateNum = 50, rateDen = 1;   // frames per second
};

class KeyframePlayer {
public:
    // Throws hf::InvalidArgument naming the node for an unknown or repeated
    // output node, when no node would be output, or for a non-positive rate
    // or non-finite duration.
    KeyframePlayer(Keyframes keyframes, const KeyframePlayerOptions& options = {});

    const Keyframes& keyframes() const { return kf_; }
    const std::vector<int>& outputTargets() const { return out_; }
    std::vector<std::string> outputNames() const;
    std::vector<int> outputDims() const;
    int dims() const { return dims_; }               // floats per frame
    std::int64_t frameCount() const { return frames_; }  // -1 = unbounded
    double durationSeconds() const { return duration_; }  // < 0 = unbounded
    // Start of frame i in seconds: i × rateDen / rateNum.
    double frameTime(std::int64_t i) const;
    // First frame starting at or after t seconds.
    std::int64_t frameAt(double t) const;

    // Writes frame i (dims() floats: the output nodes' c in order).
    // Requires i >= 0 and, when bounded, i < frameCount().
    void frame(std::int64_t i, float* out);

private:
    Keyframes kf_;
    KeyframePlayerOptions opt_;
    std::vector<int> out_;
    int dims_ = 0;
    std::int64_t frames_ = -1;
    double duration_ = -1;
    std::vector<Eigen::VectorXd> c_;  // per target, reused per frame
};

}  // namespace hf::animation
