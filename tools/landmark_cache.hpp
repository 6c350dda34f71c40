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
#include <vector>

namespace hf::cli {

// Where landmark files are written. By default the user's cache, so that a
// corpus folder only holds files the user asked for.
struct LandmarkPlace {
    std::string outDir;        // --out DIR: every clip's file in DIR
    bool besideClips = false;  // --beside-clips: <clip's folder>/<id>.landmarks
};

// The landmark file of `clip` for `place`: in outDir when given, else beside
// the clip when asked, else userCacheDir()/landmarks/<hash>/<id>.landmarks
// where <hash> (16 hex digits) is of the clip folder's canonical absolute
// path, so equal ids in two corpora never share a file. Creates the folder.
std::string landmarkPathFor(const ClipEntry& clip, const LandmarkPlace& place);

// Where earlier runs may have left this clip's file without --out: the
// user cache first, then beside the clip. Creates nothing.
std::vector<std::string> knownLandmarkPaths(const ClipEntry& clip);

// The file at lmPath when it is newer than the clip, readable, about this
// clip and every face in it came from `method` or a person ("manual");
// an empty method accepts any method.
std::optional<LandmarkTrack> cachedTrack(const std::string& lmPath, const ClipEntry& clip, const std::string& method);

// The first up-to-date file (cachedTrack, any method) of knownLandmarkPaths.
std::optional<LandmarkTrack> knownTrack(const ClipEntry& clip);

// Reads the clip once: tracks it (or takes `cached`) and writes the overlay
// when overlayPath is not empty. frameDone is called after every frame.
LandmarkTrack processClip(const ClipEntry& clip, track::LandmarkTracker& tracker, const LandmarkTrack* cached,
                          const std::string& overlayPath, const std::function<void()>& frameDone);

}  // namespace hf::cli
