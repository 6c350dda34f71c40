// The dlib bootstrap (docs/method.md §1): dlib's frontal face detector finds the
// face, dlib's 68-point shape predictor places the iBUG-68 landmarks.
//
// Detection (≈7 ms at 360×288; large frames are searched reduced to
// `detectSize` first, small ones doubled when nothing is found, see
// findFaces in the source) runs every `detectInterval` frames and
// whenever the confidence of a followed frame drops below `minConfidence`;
// in between, the face box is carried over from the previous landmarks and
// only the predictor runs (≈1-2 ms). When several faces are found the
// largest wins (the higher detector score among boxes within 10 % in area).
//
// Confidence (0..1): on a detection frame sigmoid(1 + 2 s) of the detector
// score s (dlib accepts a window at s > 0, so a detected face has
// confidence > 0.73). On a followed frame, the last detection's confidence
// times (a) the overlap (IoU) of the followed box with the box implied by
// the new landmarks — a face that moves away drags the landmarks off their
// box — and (b) the ratio of the grey-level contrast inside the box to its
// contrast at the detection (a face that vanishes leaves a flat box).
//
// Thread safety: the shape predictor is loaded once per process per path
// and shared read-only between landmarkers (sharedShapePredictor). The
// face detector is not thread-safe, so each DlibLandmarker owns one; use a
// landmarker from one thread at a time.
#pragma once

#include "hierface/core/landmark_scheme.hpp"

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

namespace dlib {
class shape_predictor;
}

namespace hf::track {

// The predictor shipped by Debian's libdlib-data.
constexpr const char* kDefaultPredictorPath = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

struct DlibOptions {
    std::string predictorPath = kDefaultPredictorPath;
    int detectInterval = 10;      // run the detector every N frames (1 = every frame)
    double minConfidence = 0.35;  // re-detect at once when a followed frame falls below
    int upsample = 0;             // detector pyramid-up steps (1 finds faces ≥ 40 px, 4× slower)
    // Frames whose shorter side is larger are searched at this size first
    // (then, without a face there, at full resolution); 0 = always at full
    // resolution. >= kMinDetectSize.
    int detectSize = 480;
    // Frames whose shorter side is smaller, without a face at their size, are
    // searched again doubled (faces of 40-80 px); 0 = never.
    int smallFrameSize = 360;
    // Throws hf::InvalidArgument naming the first bad field.
    void validate() const;
};

// Smallest DlibOptions::detectSize: two detector windows.
constexpr int kMinDetectSize = 160;

// One frame's result.
struct DlibResult {
    bool found = false;      // false: no face (points are NaN, confidence 0)
    bool detected = false;   // true when the detector ran and placed the box
    Landmarks points;        // pixels of the frame
    double confidence = 0.0; // 0..1, see above
    cv::Rect2d box;          // the box the predictor ran in
    std::vector<cv::Rect2d> faces;  // every box the detector found (detection frames only)
};

// Loads (or returns the already loaded) predictor at `path`, shared by the
// whole process. Throws hf::IoError when the file is missing or unreadable
// and hf::FormatError when it is not a dlib shape predictor (or not one of
// 68 points). Thread-safe.
std::shared_ptr<const dlib::shape_predictor> sharedShapePredictor(const std::string& path);

class DlibLandmarker {
public:
    // Validates the options and loads the predictor (see sharedShapePredictor).
    explicit DlibLandmarker(const DlibOptions& options = {});
    ~DlibLandmarker();
    DlibLandmarker(DlibLandmarker&&) noexcept;
    DlibLandmarker& operator=(DlibLandmarker&&) noexcept;

    // Requires gray to be CV_8UC1 (any step; it is not copied). Frames of
    // any size are accepted: too small ones simply have no face.
    DlibResult process(const cv::Mat& gray);

    // Landmarks inside a given face box (no detection, no state change).
    Landmarks predict(const cv::Mat& gray, const cv::Rect2d& box) const;

    // Forgets the followed face; the next frame runs the detector.
    void reset();

    // Which detected face to follow (`hierface redub --face N`): the box
    // overlapping `box` most (IoU >= 0.2), none when no box overlaps it;
    // an empty box = the largest (the default). Takes effect at the next
    // detection.
    void setPreferredFace(const cv::Rect2d& box);

    const DlibOptions& options() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace hf::track
