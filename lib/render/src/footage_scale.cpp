#include "hierface/render/footage_scale.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/landmark_playback.hpp"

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

}  // namespace hf::render
