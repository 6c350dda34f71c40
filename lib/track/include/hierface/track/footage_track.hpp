// Decisions for re-dubbing long footage (issue 21), as pure functions over
// landmark tracks and frame statistics; the re-dub job and the tracking loop
// only apply them:
//   - short landmark gaps bridged by interpolation instead of passed through
//     (a flash of the old mouth);
//   - head turns beyond the model's range found from the 2D landmarks and
//     faded out and back in over a few frames instead of pasted wrong;
//   - shot cuts found from a jump in the frame difference (tracking restarts
//     there rather than following a box into the next shot);
//   - with several faces, which one is the speaker: the largest and most
//     frequent by default.
//
// Thread safety: the free functions are reentrant; a CutDetector is used by
// one thread at a time.
#pragma once

#include "hierface/core/landmark_scheme.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace hf::track {

// ---- Gap bridging -------------------------------------------------------

struct GapOptions {
    int maxGap = 5;  // longest run of frames without landmarks that is bridged
    // The face may move at most this far between the gap's two ends, in
    // interocular distances (outer eye corners) per frame, and change its
    // size by at most maxScaleChange (ratio): anything more is another shot
    // or another face, not a face the tracker briefly lost.
    double maxStep = 0.5;
    double maxScaleChange = 1.25;
};

struct BridgeCount {
    int gaps = 0;     // runs bridged
    int frames = 0;   // frames filled in
    int refused = 0;  // inner runs left alone (too long, or the face jumped across)
};

// Fills every run of non-finite frames of `track` that has finite frames on
// both sides, lasts at most o.maxGap frames and passes the jump test, by
// linear interpolation of each point between the two ends. Runs at the ends
// of the track are never filled. Finite frames are left as they are.
BridgeCount bridgeGaps(std::vector<Landmarks>& track, const GapOptions& o = {});

// ---- Head pose ----------------------------------------------------------

// Yaw and pitch estimated from 2D landmarks, in degrees (0 = the pose of a
// frontal face; signs: yaw > 0 nose to the image's right, pitch > 0 nose
// down). After removing the roll (the outer eye corners' line):
//   yaw   = atan(r), r = the nose tip's (30) offset from the midpoint of the
//           jaw line's ends (0, 16) over half their distance: the nose sticks
//           out about as far as half the face is wide, so it crosses the
//           outline's midline by about tan(yaw) of that half;
//   pitch = atan(2 (t - 0.5)), t = where the nose tip lies between the eyes'
//           line (36, 39, 42, 45) and the mouth corners' (48, 54).
// Both are estimates for comparing poses (see inModelRange), not angles to
// report. Requires finite landmarks with distinct outer eye corners
// (else NaN).
struct HeadPose {
    double yaw = 0.0, pitch = 0.0;
};
HeadPose headPose(const Landmarks& p);

struct TurnOptions {
    // Poses further than this from the reference (the model's mean shape)
    // are beyond what the model was built on: the paste would be wrong.
    double maxYaw = 25.0, maxPitch = 20.0;  // degrees as headPose estimates them
    int fadeFrames = 6;                     // frames to fade out before and back in after
};

// Per frame: false when the frame has landmarks whose pose is beyond
// o.maxYaw / o.maxPitch from `reference`; frames without landmarks are true
// (there is nothing to paste, and they do not pull their neighbours down).
std::vector<bool> inModelRange(const std::vector<Landmarks>& track, const HeadPose& reference,
                               const TurnOptions& o = {});

// Paste weights in [0, 1]: 0 on frames that are not `ok`, rising linearly
// with the distance d (frames) to the nearest such frame, min(1, d /
// fadeFrames), before and after it, so the face fades out ahead of a turn
// and back in after it (the track is known as a whole). fadeFrames <= 0:
// 0 or 1 only.
std::vector<double> fadeWeights(const std::vector<bool>& ok, int fadeFrames);

// ---- Shot cuts ----------------------------------------------------------

// A frame's statistic for cut detection: its grey levels reduced to 32×18
// (area average), CV_32F. Requires gray CV_8UC1, non-empty.
cv::Mat frameSignature(const cv::Mat& gray);
// Mean absolute difference of two signatures (grey levels, 0..255); two
// signatures of other sizes are different frames: 255.
double signatureDistance(const cv::Mat& a, const cv::Mat& b);

struct CutOptions {
    double minJump = 25.0;  // grey levels: a difference below this is never a cut
    double ratio = 5.0;     // ... nor one below ratio × the median of the previous `window` differences
    int window = 15;
};

// The frames that start a new shot: k with diffs[k] (frame k against k-1;
// diffs[0] is ignored) >= o.minJump and >= o.ratio × the median of up to
// o.window previous differences. Causal, so CutDetector gives the same cuts
// frame by frame.
std::vector<int> detectCuts(const std::vector<double>& diffs, const CutOptions& o = {});

class CutDetector {
public:
    explicit CutDetector(const CutOptions& o = {}) : opt_(o) {}
    // True when `gray` starts a new shot (never for the first frame).
    bool isCut(const cv::Mat& gray);
    void reset();

private:
    CutOptions opt_;
    cv::Mat last_;
    std::vector<double> diffs_;  // the last opt_.window differences
};

// ---- Several faces ------------------------------------------------------

// The detector's boxes, frame by frame (frames without a detection run: empty).
using FaceBoxes = std::vector<std::vector<cv::Rect2d>>;

struct FaceIdentity {
    int frames = 0;           // frames it was detected in
    double medianArea = 0.0;  // px²
    cv::Rect2d lastBox;       // where it was seen last
    // Per frame of the track: its box in that frame, or where it was not
    // detected, its nearest sighting (the earlier one on ties).
    std::vector<cv::Rect2d> boxAt;
};

// Boxes grouped into faces across frames (a box joins the face whose last
// box it overlaps most, IoU >= 0.3, else starts a new face; one box per face
// and frame), ordered main face first: by frames × median area, so the
// largest and most frequent face is 0.
std::vector<FaceIdentity> rankFaces(const FaceBoxes& boxes);

}  // namespace hf::track
