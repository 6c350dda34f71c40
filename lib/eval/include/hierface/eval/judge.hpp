// The lip-sync judge: how well the mouth of a synthesised video follows the
// mouth of the real one, measured on iBUG-68 landmark series of both videos
// (dlib on both sides, so the tracker's own errors hit them alike).
//
//   opening(t) = mean(|p61-p67|, |p62-p66|, |p63-p65|) / D   inner-lip gap
//   D          = median over TRUTH's frames of |p36-p45|      eye distance
//   r0         = Pearson r of the two opening series at zero lag
//   r(lag)     = Pearson r of truth(t) against synth(t + lag)
//   lag        = argmax of r(lag) over -maxLag..+maxLag; POSITIVE = SYNTH LATE
//                (its mouth does at t + lag what TRUTH's does at t)
//   LMD        = mean over frames of the mean |(s_i - c_s) - (t_i - c_t)| over
//                the mouth points i = 48..67, c = each frame's mouth centroid,
//                divided by D
//
// Frames: the series are compared over their common prefix (min of the two
// lengths; both lengths are reported). A frame without a face (any of its
// points NaN/inf) is skipped pairwise: it and its partner frame leave every
// sum, and `valid` counts the frames left at zero lag.
//
// Thread safety: every function is pure and reentrant.
#pragma once

#include "hierface/core/landmark_scheme.hpp"
#include "hierface/eval/detail_meter.hpp"

#include <string>
#include <vector>

namespace hf::eval {

// |p36 - p45| in pixels (the core definition, re-exported for the judge).
using ::hf::eyeDistance;

// Inner-lip gap in pixels: mean of |p61-p67|, |p62-p66|, |p63-p65|.
// NaN when any of those points is NaN.
double mouthOpening(const Landmarks& p);

// True when all 68 points are finite (a frame with a face).
bool hasFace(const Landmarks& p);

// Pearson correlation of x and y (equal sizes). NaN when fewer than 2
// values or either series is constant (its spread is below 1e-12 of its
// magnitude), since r is then undefined. Never throws.
double pearson(const std::vector<double>& x, const std::vector<double>& y);

struct JudgeResult {
    int truthFrames = 0;  // length of the TRUTH series
    int synthFrames = 0;  // length of the SYNTH series
    int frames = 0;       // compared: min(truthFrames, synthFrames)
    int valid = 0;        // of those, frames with a face on both sides
    double eyePx = 0.0;   // D: median eye distance of TRUTH, pixels
    double r0 = 0.0;      // NaN when undefined (a constant series)
    int lag = 0;          // best lag, positive = SYNTH late; 0 when no r(lag) is defined
    double rLag = 0.0;    // r at `lag`; NaN when no r(lag) is defined
    double lmd = 0.0;     // mouth landmark distance / D
    std::vector<double> rByLag;  // r(-maxLag) .. r(+maxLag), NaN where undefined
};

// Requires maxLag >= 0 (else hf::InvalidArgument). Throws hf::DataError when
// TRUTH has no frame with a face or a zero eye distance, or fewer than 3
// compared frames have a face on both sides. Ties between lags go to the
// smaller |lag| (then the negative one), so equal series give lag 0.
JudgeResult judge(const std::vector<Landmarks>& truth, const std::vector<Landmarks>& synth, int maxLag = 5);

// One JSON object on one line (no newline), fields in this order:
// truth, synth, frames, r0, lag, r_lag, lmd, truth_frames, synth_frames,
// valid, eye_px, then the picture figures of detail_meter.hpp: sharp_mouth,
// sharp_face, flicker, still_pairs (all null when `detail` is null, i.e.
// not measured: a landmark file on either side). Undefined values (NaN r,
// the lag of an undefined r_lag) are written as null. Names are escaped as
// JSON strings.
std::string toJsonLine(const JudgeResult& result, const std::string& truthName, const std::string& synthName,
                       const DetailResult* detail = nullptr);

}  // namespace hf::eval
