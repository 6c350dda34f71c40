#include "hierface/core/landmark_playback.hpp"

#include <algorithm>
#include <cmath>

namespace hf {

const LandmarkFrame* faceAt(const LandmarkTrack& track, double t)
{
    const auto& frames = track.frames;
    const auto it = std::lower_bound(frames.begin(), frames.end(), t,
                                     [](const LandmarkFrame& f, double v) { return f.time < v; });
    const LandmarkFrame* best = nullptr;
    for (auto c : {it, it == frames.begin() ? it : it - 1})
        if (c != frames.end() && (!best || std::abs(c->time - t) < std::abs(best->time - t))) best = &*c;
    const double half = 0.5 * track.fpsDen / std::max(1, track.fpsNum);
    if (!best || std::abs(best->time - t) > half + 1e-6 || !best->hasFace() || !best->points.allFinite()) return nullptr;
    return best;
}

Landmarks rescaleLandmarks(const Landmarks& points, int width, int height, int toWidth, int toHeight)
{
    if (width <= 0 || height <= 0 || toWidth <= 0 || toHeight <= 0) return points;
    const double sx = static_cast<double>(toWidth) / width, sy = static_cast<double>(toHeight) / height;
    Landmarks out;
    out.col(0) = (points.col(0).array() + 0.5) * sx - 0.5;
    out.col(1) = (points.col(1).array() + 0.5) * sy - 0.5;
    return out;
}

void keepLastPass(LandmarkTrack& track)
{
    auto& frames = track.frames;
    std::size_t from = 0;
    for (std::size_t i = 1; i < frames.size(); ++i)
        if (frames[i].time < frames[i - 1].time) from = i;
    frames.erase(frames.begin(), frames.begin() + static_cast<long>(from));
    for (std::size_t i = 0; i < frames.size(); ++i) frames[i].index = static_cast<int>(i);
}

}  // namespace hf
