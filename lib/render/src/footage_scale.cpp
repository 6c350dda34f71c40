#include "hierface/render/footage_scale.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/landmark_playback.hpp"
#include "hierface/render/compositor.hpp"
#include "hierface/stats/summary.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace hf::render {

void toModelScale(const cv::Mat& frame, const Landmarks& points, double scale, cv::Mat& outFrame, Landmarks& outPoints)
{
    if (frame.empty()) throw InvalidArgument("toModelScale needs a frame.");
    if (!(scale > 0) || !std::isfinite(scale))
        throw InvalidArgument("toModelScale: the scale " + std::to_string(scale) + " is not a positive number.");
    if (std::abs(scale - 1.0) <= kAnalyseAsIsWithin) {
        outFrame = frame;
        outPoints = points;
        return;
    }
    const cv::Size small(std::max(1, int(std::lround(frame.cols / scale))), std::max(1, int(std::lround(frame.rows / scale))));
    cv::resize(frame, outFrame, small, 0, 0, scale > 1.0 ? cv::INTER_AREA : cv::INTER_CUBIC);
    outPoints = rescaleLandmarks(points, frame.cols, frame.rows, small.width, small.height);
}

cv::Size streamFaceSize(const Landmarks& meanFace, cv::Size canvas, const std::vector<Landmarks>& background,
                        const CompositorOptions& options, double* scaleOut)
{
    if (scaleOut) *scaleOut = 1.0;
    std::vector<double> scales;
    for (const Landmarks& l : background)
        if (l.allFinite()) scales.push_back(pasteScale(meanFace, l, options));
    if (scales.empty()) return {};
    // The upper median: always one frame's own scale.
    const double s = std::clamp(stats::summarise(scales).upperMedian, kMinRenderScale, kMaxRenderScale);
    if (scaleOut) *scaleOut = s;
    if (std::abs(s - 1.0) <= kAnalyseAsIsWithin) return {};
    return {std::max(1, int(std::lround(canvas.width * s))), std::max(1, int(std::lround(canvas.height * s)))};
}

}  // namespace hf::render
