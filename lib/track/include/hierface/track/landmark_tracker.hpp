// The one way every stage turns frames into landmarks: method dlib (the
// bootstrap alone), dsm (the thesis tracker, re-initialised from dlib when
// it starts or loses the face) or hybrid (dlib places the shape, the thesis
// tracker refines it). Used by the landmarktrack element and `hierface
// track`, so both give the same landmarks for the same frames.
//
// Thread safety: a LandmarkTracker keeps per-clip state; use it from one
// thread at a time. Distinct trackers share only read-only models.
#pragma once

#include "hierface/core/landmark_file.hpp"
#include "hierface/track/dlib_landmarker.hpp"

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

namespace hf::track {

class DsmModel;

enum class TrackMethod { Dlib, Dsm, Hybrid };

// "dlib", "dsm", "hybrid" (the names landmark files record).
const char* methodName(TrackMethod method);
// Throws hf::InvalidArgument for other names.
TrackMethod parseTrackMethod(const std::string& name);

struct TrackerOptions {
    TrackMethod method = TrackMethod::Dlib;
    DlibOptions dlib;               // predictor path, detect interval
    std::string modelPath;          // speaker model with a /tracker group (dsm, hybrid)
    double minDsmConfidence = 0.3;  // dsm: below this, re-initialise from dlib
    // Throws hf::InvalidArgument naming the first bad field (e.g. dsm without a model).
    void validate() const;
};

struct FrameResult {
    bool found = false;
    Landmarks points;          // NaN without a face
    double confidence = 0.0;   // 0..1
    std::string method = "none";  // method that produced the points, "none" without a face
    cv::Rect2d box;            // face box (the box dlib used, or the landmarks' bounds)
    std::vector<cv::Rect2d> faces;  // every face dlib's detector found, on frames it ran
};

class LandmarkTracker {
public:
    // Loads the predictor and, for dsm/hybrid, the DsmModel from
    // options.modelPath. Throws hf::InvalidArgument (options), hf::IoError
    // (missing file) or hf::FormatError (corrupt predictor; a model without
    // a /tracker group: "the dsm method needs a model with a /tracker group").
    explicit LandmarkTracker(const TrackerOptions& options);
    // As above with a model already in memory (the bootstrap loop); the
    // model path is not read.
    LandmarkTracker(const TrackerOptions& options, const DsmModel& model);
    ~LandmarkTracker();
    LandmarkTracker(LandmarkTracker&&) noexcept;
    LandmarkTracker& operator=(LandmarkTracker&&) noexcept;

    // Requires gray CV_8UC1 (any step). Frames are expected in clip order;
    // call reset() between clips.
    FrameResult process(const cv::Mat& gray);
    void reset();
    // DlibLandmarker::setPreferredFace: which of several faces to follow.
    void setPreferredFace(const cv::Rect2d& box);

    const TrackerOptions& options() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// The landmark-file line of a result.
LandmarkFrame toLandmarkFrame(const FrameResult& result, int index, double time);

// 8-bit grey of an 8-bit frame with 1, 3 or 4 channels; `rgbOrder` says the
// colour channels are R,G,B (else B,G,R). A grey frame is referenced, not
// copied. Throws hf::InvalidArgument for other types.
void toGray(const cv::Mat& frame, bool rgbOrder, cv::Mat& gray);

// Draws the 68 points (small filled circles) and the face outline into an
// 8-bit image with 1, 3 or 4 channels, in place. Points outside are clipped.
void drawLandmarks(cv::Mat& image, const Landmarks& points, const cv::Scalar& colour);

}  // namespace hf::track
