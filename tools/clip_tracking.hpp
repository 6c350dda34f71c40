// Tracking a clip read with the GStreamer media reader: the library's
// tracking loop (track::trackClip) fed by gst::VideoReader, optionally
// writing an overlay video. The cache policy is hierface/core/landmark_cache.hpp.
#pragma once

#include "hierface/core/corpus.hpp"
#include "hierface/core/landmark_cache.hpp"
#include "hierface/track/clip_tracking.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <functional>
#include <string>

namespace hf::cli {

// Reads the clip once: tracks it (or takes `cached`) and writes the overlay
// when overlayPath is not empty. frameDone is called after every frame.
// `footage` as track::trackClip's (the faces seen, the face to follow).
LandmarkTrack processClip(const ClipEntry& clip, track::LandmarkTracker& tracker, const LandmarkTrack* cached,
                          const std::string& overlayPath, const std::function<void()>& frameDone,
                          track::FootageTracking* footage = nullptr);

}  // namespace hf::cli
