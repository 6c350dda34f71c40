// The tracking loop of one clip: every frame of a source through a
// LandmarkTracker (or taken from an up-to-date landmark file) into a
// LandmarkTrack. Shared by `hierface track`, `build` and the renderers;
// the frames come from the caller (the command line reads them with the
// GStreamer media reader, which lib/ must not include).
//
// Thread safety: one call per tracker at a time.
#pragma once

#include "hierface/core/frame_source.hpp"
#include "hierface/core/landmark_file.hpp"
#include "hierface/track/footage_track.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <opencv2/core.hpp>

#include <functional>
#include <string>

namespace hf::track {

using hf::FrameSource;

// What the landmark file says of the clip besides its frames.
struct ClipHeader {
    std::string clip;  // file name of the clip
    std::string path;  // the clip as errors name it
    int width = 0, height = 0;
    double fps = 25.0;  // <= 0: 25
};

// What trackClip records, and which face it follows, besides the landmarks
// (re-dubs of long footage, issue 21).
struct FootageTracking {
    FaceBoxes faces;         // out: the detector's boxes, per frame
    std::vector<int> cuts;   // out: frames that start a new shot
    // in: per frame, the face to follow (FaceIdentity::boxAt); null = the largest
    const std::vector<cv::Rect2d>* prefer = nullptr;
};

// Reads every frame of `source` once. Without `cached`, each frame is tracked
// (the tracker is reset first, and again after a corrupted frame, so it never
// follows garbage into the first real frame); with `cached`, its frames are
// taken over (indices renumbered) and the returned track is *cached.
// Frames without a time are placed on the frame-rate grid. `frameDone` gets
// each frame, its time and its line (an overlay writer, progress). Throws hf::DataError
// naming the clip and frame when a frame fails. A shot cut (CutDetector)
// resets the tracker, so it never follows the last shot's face box into the
// next one.
LandmarkTrack trackClip(FrameSource& source, const ClipHeader& header, LandmarkTracker& tracker,
                        const LandmarkTrack* cached,
                        const std::function<void(cv::Mat& bgr, double pts, const LandmarkFrame& frame)>& frameDone,
                        FootageTracking* footage = nullptr);

// The frame rate of a landmark file as a fraction: integral rates over 1,
// others in thousandths.
void frameRateFraction(double fps, int& num, int& den);

}  // namespace hf::track
