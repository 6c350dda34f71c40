// Parameter trajectories resampled to an output frame rate: parameter
// frames arrive with their own timestamps (50 Hz synthesis, GAP frames,
// jumps), video frames leave at a fixed rate. hierrecon drives it from its
// chain function; speech-driven synthesis and live input share the timing.
//
// Output frame k of a segment starts at start + floor(k · 10⁹ · fpsD / fpsN)
// ns: computed from k every time (exact 128-bit product, the same value as
// gst_util_uint64_scale), never by adding durations, so there is no drift
// however long the stream.
//
// Values at time t: linear interpolation between the two parameter frames
// whose PTS surround t; before the first frame its values, at or after the
// last frame's PTS its values (held up to its end). A segment's output
// starts at the first t_k at or after its first parameter frame's PTS: no
// frames are invented before the parameters begin (a late-starting or
// seeked stream does not produce a burst of held frames). Frame k can be produced
// as soon as a parameter frame with PTS >= t_k has arrived (the one-frame
// latency of the element), and at the end of the stream (drain) every frame
// with t_k < last PTS + duration.
//
// Thread safety: not reentrant; one per stream (an element's streaming
// thread).
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <limits>

namespace hf::animation {

class ParamsTimeline {
public:
    static constexpr std::uint64_t kNone = std::numeric_limits<std::uint64_t>::max();

    struct OutputFrame {
        std::int64_t index = 0;     // k within the segment
        std::uint64_t pts = 0;      // ns
        std::uint64_t duration = 0; // ns: t_{k+1} − t_k
    };

    // Requires fpsN > 0 and fpsD > 0 (else hf::InvalidArgument). Resets.
    void setRate(int fpsN, int fpsD);
    int rateNum() const { return fpsN_; }
    int rateDen() const { return fpsD_; }

    // Renegotiated rate mid-stream: keeps the parameter frames and goes on
    // from the next frame's time, which becomes frame 0 at the new rate.
    // Requires fpsN > 0 and fpsD > 0 (else hf::InvalidArgument).
    void changeRate(int fpsN, int fpsD);

    // A new segment: output frames restart at k = 0 from `start`; none at or
    // after `stop` (kNone: unbounded). Drops the parameter frames.
    void reset(std::uint64_t start, std::uint64_t stop = kNone);
    // Drops the parameter frames but keeps counting output frames (the
    // parameter layout changed mid-segment).
    void clearFrames();

    // Adds a parameter frame (values already cleaned). Returns false and
    // ignores it when its PTS is before the last frame's (timestamps must
    // not go backwards); an equal PTS replaces the last frame's values.
    // duration == 0 is taken as "unknown": the end is then the PTS itself.
    bool push(std::uint64_t pts, std::uint64_t duration, const Eigen::VectorXf& values);

    // The next output frame that can be produced now (see above), its
    // values in `values`; false when none is due yet. `draining` = end of
    // stream: frames up to the last frame's end are due.
    bool next(bool draining, OutputFrame& frame, Eigen::VectorXf& values);

    bool hasFrames() const { return hasLast_; }
    std::uint64_t frameTime(std::int64_t k) const;  // t_k of the current segment
    std::int64_t produced() const { return k_; }    // output frames so far in the segment

private:
    std::int64_t firstFrameAtOrAfter(std::uint64_t t) const;

    int fpsN_ = 25, fpsD_ = 1;
    std::uint64_t start_ = 0, stop_ = kNone;
    std::int64_t k_ = 0;
    bool hasPrev_ = false, hasLast_ = false;
    std::uint64_t prevPts_ = 0, lastPts_ = 0, lastEnd_ = 0;
    Eigen::VectorXf prev_, last_;
};

}  // namespace hf::animation
