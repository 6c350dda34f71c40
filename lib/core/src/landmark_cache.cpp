#include "hierface/core/landmark_cache.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"

#include <cstdio>
#include <filesystem>
#include <functional>

namespace fsys = std::filesystem;

namespace hf {

namespace {

std::string clipFolder(const ClipEntry& clip)
{
    const fsys::path parent = fsys::path(clip.videoPath).parent_path();
    return parent.empty() ? std::string(".") : parent.string();
}

std::string canonicalFolder(const ClipEntry& clip)
{
    std::error_code ec;
    return fsys::weakly_canonical(fsys::absolute(clipFolder(clip)), ec).string();
}

std::string hex16(std::uint64_t v)
{
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(v));
    return hex;
}

// One cache folder per source folder, so equal ids of different speakers
// do not collide.
std::string cacheFolder(const ClipEntry& clip)
{
    return userCacheDir() + "/landmarks/" + hex16(stableHash64(canonicalFolder(clip)));
}

// The folder name versions before the stable hash used: still read, so
// landmarks tracked by them are not tracked again.
std::string legacyCacheFolder(const ClipEntry& clip)
{
    return userCacheDir() + "/landmarks/" + hex16(std::hash<std::string>{}(canonicalFolder(clip)));
}

std::string fileIn(const std::string& dir, const ClipEntry& clip)
{
    return (fsys::path(dir) / (clip.id + ".landmarks")).string();
}

}  // namespace

std::uint64_t stableHash64(std::string_view bytes)
{
    std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64 offset basis
    for (unsigned char c : bytes) {
        h ^= c;
        h *= 1099511628211ull;  // FNV 64 prime
    }
    return h;
}

std::string landmarkPathFor(const ClipEntry& clip, const LandmarkPlace& place)
{
    const std::string dir = !place.outDir.empty() ? place.outDir
                            : place.besideClips   ? clipFolder(clip)
                                                  : cacheFolder(clip);
    fsys::create_directories(dir);
    return fileIn(dir, clip);
}

std::vector<std::string> knownLandmarkPaths(const ClipEntry& clip)
{
    return {fileIn(cacheFolder(clip), clip), fileIn(clipFolder(clip), clip), fileIn(legacyCacheFolder(clip), clip)};
}

std::optional<LandmarkTrack> cachedTrack(const std::string& lmPath, const ClipEntry& clip, const std::string& method)
{
    std::error_code ec;
    if (!fsys::exists(lmPath, ec)) return std::nullopt;
    const auto fileTime = fsys::last_write_time(lmPath, ec);
    if (ec) return std::nullopt;
    const auto clipTime = fsys::last_write_time(clip.videoPath, ec);
    if (ec || fileTime < clipTime) return std::nullopt;
    try {
        LandmarkTrack t = readLandmarkFile(lmPath);
        if (t.clip != fsys::path(clip.videoPath).filename().string()) return std::nullopt;
        for (const auto& f : t.frames)
            if (f.hasFace() && !method.empty() && f.method != method && f.method != "manual") return std::nullopt;
        return t;
    } catch (const Error&) {
        return std::nullopt;  // unreadable: track again
    }
}

std::optional<LandmarkTrack> knownTrack(const ClipEntry& clip)
{
    for (const auto& path : knownLandmarkPaths(clip))
        if (auto t = cachedTrack(path, clip, {})) return t;
    return std::nullopt;
}

}  // namespace hf
