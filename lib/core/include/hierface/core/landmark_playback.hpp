// A landmark file played alongside a video stream (the landmarktrack
// element's landmark-file mode, the CLI's cached tracks): the frame for a
// presentation time, points at another frame size, and a track recorded
// over a stream that was seeked.
//
// Thread safety: free functions over value types; reentrant.
#pragma once

#include "hierface/core/landmark_file.hpp"

namespace hf {

// The frame of `track` with a face for presentation time t (s): the frame
// nearest in time, when it lies within half a frame period (track fps, +1 µs
// for rounding in the file's 6-decimal times), has a face and finite points;
// nullptr otherwise (also when the nearest frame has no face). Requires the
// frames in increasing time order (readLandmarkFile ensures it).
const LandmarkFrame* faceAt(const LandmarkTrack& track, double t);

// `points` of a width × height frame moved to a toWidth × toHeight frame,
// pixel centres mapped onto pixel centres ((x + 0.5)·s − 0.5, as resizing
// maps them). A size ≤ 0 (unknown) leaves the points as they are.
Landmarks rescaleLandmarks(const Landmarks& points, int width, int height, int toWidth, int toHeight);

// Keeps the frames of the last pass over the stream: a time that goes back
// (a seek) starts a new pass and the frames before it are dropped, so
// readers get non-decreasing times. Frames are renumbered 0, 1, ...
void keepLastPass(LandmarkTrack& track);

}  // namespace hf
