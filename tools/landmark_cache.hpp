// Landmark files of clips, shared by `hierface track` and `hierface build`:
// where a clip's file lives, whether it is up to date, and tracking a clip
// once (optionally writing an overlay video).
#pragma once

#include "hierface/core/corpus.hpp"
#include "hierface/core/landmark_file.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <functional>
#include <optional>
#include <string>

namespace hf::cli {

// --out DIR when given, else beside the clip when that folder is writable,
// else the user cache (one subfolder per source folder).
std::string landmarkPathFor(const ClipEntry& clip, const std::string& outDir);

// The file at lmPath when it is newer than the clip, readable, about this
// clip and every face in it came from `method` or a person ("manual");
// an empty method accepts any method.
std::optional<LandmarkTrack> cachedTrack(const std::string& lmPath, const ClipEntry& clip, const std::string& method);

// Reads the clip once: tracks it (or takes `cached`) and writes the overlay
// when overlayPath is not empty. frameDone is called after every frame.
LandmarkTrack processClip(const ClipEntry& clip, track::LandmarkTracker& tracker, const LandmarkTrack* cached,
                          const std::string& overlayPath, const std::function<void()>& frameDone);

}  // namespace hf::cli
