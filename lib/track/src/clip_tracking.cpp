#include "hierface/track/clip_tracking.hpp"

#include "hierface/core/error.hpp"

#include <cmath>

namespace hf::track {

void frameRateFraction(double fps, int& num, int& den)
{
    if (!(fps > 0)) fps = 25.0;
    const bool integral = std::abs(fps - std::round(fps)) < 1e-3;
    den = integral ? 1 : 1000;
    num = static_cast<int>(std::lround(fps * den));
}

LandmarkTrack trackClip(FrameSource& source, const ClipHeader& header, LandmarkTracker& tracker,
                        const LandmarkTrack* cached,
                        const std::function<void(cv::Mat& bgr, double pts, const LandmarkFrame& frame)>& frameDone,
                        FootageTracking* footage)
{
    LandmarkTrack t;
    t.clip = header.clip;
    t.width = header.width;
    t.height = header.height;
    frameRateFraction(header.fps, t.fpsNum, t.fpsDen);
    tracker.reset();
    cv::Mat bgr, gray;
    double pts = 0;
    bool corrupted = false;
    CutDetector cuts;
    for (int k = 0;; ++k) {
        try {
            if (!source.next(bgr, pts, corrupted)) break;
            // A frame without a timestamp (seen on the first frame of MPEG-1
            // clips) comes back as GST_CLOCK_TIME_NONE; place it on the grid.
            if (!(pts >= 0 && pts < 1e7)) pts = k * static_cast<double>(t.fpsDen) / t.fpsNum;
            LandmarkFrame f;
            if (corrupted) {
                f.index = k;
                f.time = pts;
                if (!cached) tracker.reset();
            } else if (cached) {
                if (k < static_cast<int>(cached->frames.size())) f = cached->frames[size_t(k)];
                f.index = k;
            } else {
                toGray(bgr, false, gray);
                if (cuts.isCut(gray)) {
                    tracker.reset();
                    if (footage) footage->cuts.push_back(k);
                }
                if (footage && footage->prefer && size_t(k) < footage->prefer->size())
                    tracker.setPreferredFace((*footage->prefer)[size_t(k)]);
                const FrameResult r = tracker.process(gray);
                if (footage) footage->faces.push_back(r.faces);
                f = toLandmarkFrame(r, k, pts);
            }
            if (footage && footage->faces.size() < size_t(k + 1)) footage->faces.resize(size_t(k + 1));
            if (frameDone) frameDone(bgr, pts, f);
            t.frames.push_back(f);
        } catch (const std::exception& e) {
            throw DataError((header.path.empty() ? header.clip : header.path) + " frame " + std::to_string(k) + ": " + e.what());
        }
    }
    return cached ? *cached : t;
}

}  // namespace hf::track
