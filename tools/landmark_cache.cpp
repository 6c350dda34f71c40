#include "landmark_cache.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/gst/media_writer.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace fsys = std::filesystem;

namespace hf::cli {

namespace {

std::string clipFolder(const ClipEntry& clip)
{
    const fsys::path parent = fsys::path(clip.videoPath).parent_path();
    return parent.empty() ? std::string(".") : parent.string();
}

// The cache folder of the clip's folder (one per source folder, so equal
// ids of different speakers do not collide).
std::string cacheFolder(const ClipEntry& clip)
{
    std::error_code ec;
    const std::string key = fsys::weakly_canonical(fsys::absolute(clipFolder(clip)), ec).string();
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016zx", std::hash<std::string>{}(key));
    return userCacheDir() + "/landmarks/" + hex;
}

std::string fileIn(const std::string& dir, const ClipEntry& clip)
{
    return (fsys::path(dir) / (clip.id + ".landmarks")).string();
}

}  // namespace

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
    return {fileIn(cacheFolder(clip), clip), fileIn(clipFolder(clip), clip)};
}

// Up to date: newer than the clip, readable, about this clip, and every
// frame with a face was found by `method` or corrected by hand.
std::optional<LandmarkTrack> cachedTrack(const std::string& lmPath, const ClipEntry& clip, const std::string& method)
{
    std::error_code ec;
    if (!fsys::exists(lmPath, ec)) return std::nullopt;
    if (fsys::last_write_time(lmPath, ec) < fsys::last_write_time(clip.videoPath, ec)) return std::nullopt;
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

// Reads the clip once: tracks it (or takes `cached`) and writes the overlay.
LandmarkTrack processClip(const ClipEntry& clip, track::LandmarkTracker& tracker, const LandmarkTrack* cached,
                          const std::string& overlayPath, const std::function<void()>& frameDone)
{
    gst::VideoReader reader(clip.videoPath);
    LandmarkTrack t;
    t.clip = fsys::path(clip.videoPath).filename().string();
    t.width = reader.width();
    t.height = reader.height();
    const double fps = reader.fps() > 0 ? reader.fps() : 25.0;
    const bool integral = std::abs(fps - std::round(fps)) < 1e-3;
    t.fpsDen = integral ? 1 : 1000;
    t.fpsNum = static_cast<int>(std::lround(fps * t.fpsDen));
    std::optional<gst::MediaWriter> overlay;
    if (!overlayPath.empty()) {
        gst::MediaWriterOptions o;
        o.width = t.width;
        o.height = t.height;
        o.fpsNum = t.fpsNum;
        o.fpsDen = t.fpsDen;
        o.channels = 0;
        o.container = gst::Container::Mp4;
        overlay.emplace(overlayPath, o);
    }
    tracker.reset();
    cv::Mat bgr, gray;
    double pts = 0;
    int k = 0;
    for (;; ++k) {
        try {
            if (!reader.next(bgr, pts)) break;
            // A frame without a timestamp (seen on the first frame of MPEG-1
            // clips) comes back as GST_CLOCK_TIME_NONE; place it on the grid.
            if (!(pts >= 0 && pts < 1e7)) pts = k * static_cast<double>(t.fpsDen) / t.fpsNum;
            LandmarkFrame f;
            if (reader.lastFrameCorrupted()) {
                // Grey garbage before the first key frame: no face, and the
                // tracker must not follow it into the first real frame.
                f.index = k;
                f.time = pts;
                if (!cached) tracker.reset();
            } else if (cached) {
                if (k < static_cast<int>(cached->frames.size())) f = cached->frames[k];
                f.index = k;
            } else {
                track::toGray(bgr, false, gray);
                f = track::toLandmarkFrame(tracker.process(gray), k, pts);
            }
            if (overlay) {
                if (f.hasFace())
                    track::drawLandmarks(bgr, f.points, f.confidence >= 0.5 ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255));
                overlay->writeVideo(bgr, pts);
            }
            t.frames.push_back(f);
        } catch (const std::exception& e) {
            throw DataError(clip.videoPath + " frame " + std::to_string(k) + ": " + e.what());
        }
        frameDone();
    }
    if (overlay) overlay->finish();
    return cached ? *cached : t;
}

}  // namespace hf::cli
