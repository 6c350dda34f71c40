#include "clip_tracking.hpp"

#include "hierface/gst/media_reader.hpp"
#include "hierface/gst/media_writer.hpp"
#include "hierface/track/clip_tracking.hpp"

#include <filesystem>
#include <optional>

namespace hf::cli {

LandmarkTrack processClip(const ClipEntry& clip, track::LandmarkTracker& tracker, const LandmarkTrack* cached,
                          const std::string& overlayPath, const std::function<void()>& frameDone,
                          track::FootageTracking* footage)
{
    gst::VideoReader reader(clip.videoPath);
    track::ClipHeader header;
    header.clip = std::filesystem::path(clip.videoPath).filename().string();
    header.path = clip.videoPath;
    header.width = reader.width();
    header.height = reader.height();
    header.fps = reader.fps();
    std::optional<gst::MediaWriter> overlay;
    if (!overlayPath.empty()) {
        gst::MediaWriterOptions o;
        o.width = header.width;
        o.height = header.height;
        track::frameRateFraction(header.fps, o.fpsNum, o.fpsDen);
        o.channels = 0;
        o.container = gst::Container::Mp4;
        overlay.emplace(overlayPath, o);
    }
    LandmarkTrack t = track::trackClip(reader, header, tracker, cached, [&](cv::Mat& bgr, double pts, const LandmarkFrame& f) {
        if (overlay) {
            if (f.hasFace())
                track::drawLandmarks(bgr, f.points, f.confidence >= 0.5 ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255));
            overlay->writeVideo(bgr, pts);
        }
        frameDone();
    }, footage);
    if (overlay) overlay->finish();
    return t;
}

}  // namespace hf::cli
