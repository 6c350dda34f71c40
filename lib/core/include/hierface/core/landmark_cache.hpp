// Where a clip's landmark file lives and whether it is up to date: the cache
// policy shared by `hierface track`, `build`, `redub` and the renderers.
// Landmark files go to the user's cache by default, so a corpus folder only
// holds files the user asked for (docs/file-formats.md "Landmark files").
//
// Thread safety: free functions; reentrant (they touch only the file system).
#pragma once

#include "hierface/core/corpus.hpp"
#include "hierface/core/landmark_file.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hf {

// Where landmark files are written.
struct LandmarkPlace {
    std::string outDir;        // every clip's file in this folder (--out DIR)
    bool besideClips = false;  // <clip's folder>/<id>.landmarks (--beside-clips)
};

// 64-bit FNV-1a of `bytes`: a hash fixed by its definition, unlike
// std::hash, whose value a standard-library update may change (which would
// silently orphan every cache folder named by it).
std::uint64_t stableHash64(std::string_view bytes);

// The landmark file of `clip` for `place`: in outDir when given, else beside
// the clip when asked, else userCacheDir()/landmarks/<hash>/<id>.landmarks,
// where <hash> (16 hex digits, stableHash64) is of the clip folder's
// canonical absolute path, so equal ids in two corpora never share a file.
// Creates the folder. Throws std::filesystem::filesystem_error when it cannot.
std::string landmarkPathFor(const ClipEntry& clip, const LandmarkPlace& place);

// Where earlier runs may have left this clip's file without an explicit
// folder: the user cache first, then beside the clip, then the cache folder
// older versions named with std::hash (read, never written). Creates nothing.
std::vector<std::string> knownLandmarkPaths(const ClipEntry& clip);

// The file at lmPath when it is newer than the clip, readable, about this
// clip (its file name) and every face in it came from `method` or a person
// ("manual"); an empty method accepts any method. Otherwise nullopt.
std::optional<LandmarkTrack> cachedTrack(const std::string& lmPath, const ClipEntry& clip, const std::string& method);

// The first up-to-date file (cachedTrack, any method) of knownLandmarkPaths.
std::optional<LandmarkTrack> knownTrack(const ClipEntry& clip);

}  // namespace hf
