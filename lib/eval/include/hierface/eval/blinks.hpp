// Blinks in an eye-open trajectory (thesis §10.1: onset ≈ 3, offset ≈ 7
// frames at 25 fps), as `hierface analyse` measures them on the training
// clips and the evaluation measures them on synthesised video.
//
// A blink is a run of frames below a threshold (blinkThreshold: mean − k·s.d.
// of the trajectory). From its deepest frame the trajectory is followed back
// up on both sides while it keeps rising (wiggles smaller than `wiggle` of
// the depth, tracking noise on real video, do not stop the walk) and until it
// is back at the open level (the clip's median) to within `openBand` of the
// depth; the blink starts and ends at the highest frame each walk reached.
// A walk stopped by the clip's edge or a missing frame while the eye was
// still closing or opening has not seen the whole blink: not `complete`.
// On the synthetic speaker this gives its exact 3/7-frame onset/offset.
//
// Thread safety: pure functions.
#pragma once

#include <limits>
#include <vector>

namespace hf::eval {

struct BlinkOptions {
    double openBand = 0.02;  // "open again": within this fraction of the depth of the open level
    double wiggle = 0.1;     // dips smaller than this fraction of the depth do not end a walk
};

struct Blink {
    int start = 0, minimum = 0, end = 0;  // frame numbers in the clip
    double depth = 0;                     // open level − minimum (trajectory units, e.g. s.d.)
    bool complete = false;                // start and end seen inside the clip
};

// mean − sdBelow · s.d. (population) of `values`, the blink threshold.
// Requires values non-empty (else hf::InvalidArgument).
double blinkThreshold(const std::vector<double>& values, double sdBelow);

// The blinks of one clip: `frames` its frame numbers in increasing order
// (a jump marks missing frames), `values` the eye-open value at each
// (rising as the eye opens; finite). Requires equal sizes (else
// hf::InvalidArgument).
std::vector<Blink> findBlinks(const std::vector<int>& frames, const std::vector<double>& values, double threshold,
                              const BlinkOptions& options = {});

struct BlinkStats {
    int detected = 0, complete = 0;
    // Over the complete blinks, in frames (NaN when there are none):
    // onset = minimum − start, offset = end − minimum.
    double onsetMedian = std::numeric_limits<double>::quiet_NaN(), offsetMedian = onsetMedian;
    double onsetMean = onsetMedian, offsetMean = onsetMedian;
};

BlinkStats summariseBlinks(const std::vector<Blink>& blinks);

}  // namespace hf::eval
