#include "hierface/eval/sharpness.hpp"

#include "hierface/core/error.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>

namespace hf::eval {

cv::Rect landmarkBox(const Landmarks& p, int first, int last, double pad, cv::Size frame)
{
    if (first < 0 || last >= kNumLandmarks || first > last)
        throw InvalidArgument("landmarkBox: points " + std::to_string(first) + ".." + std::to_string(last) +
                              " are not a range of the 68 landmarks.");
    const auto pts = p.middleRows(first, last - first + 1);
    if (!pts.allFinite()) return {};
    const double x0 = pts.col(0).minCoeff(), x1 = pts.col(0).maxCoeff();
    const double y0 = pts.col(1).minCoeff(), y1 = pts.col(1).maxCoeff();
    const double px = pad * (x1 - x0), py = pad * (y1 - y0);
    const cv::Point a(static_cast<int>(std::floor(x0 - px)), static_cast<int>(std::floor(y0 - py)));
    const cv::Point b(static_cast<int>(std::ceil(x1 + px)) + 1, static_cast<int>(std::ceil(y1 + py)) + 1);
    return cv::Rect(a, b) & cv::Rect(cv::Point(0, 0), frame);
}

double laplacianVariance(const cv::Mat& grey, const cv::Rect& box)
{
    if (grey.type() != CV_8UC1) throw InvalidArgument("laplacianVariance needs an 8-bit grey image.");
    if (box.empty()) return std::numeric_limits<double>::quiet_NaN();
    if ((box & cv::Rect(0, 0, grey.cols, grey.rows)) != box)
        throw InvalidArgument("laplacianVariance: the box lies outside the image.");
    // Filtering the ROI lets OpenCV read the real neighbours around it.
    cv::Mat lap;
    cv::Laplacian(grey(box), lap, CV_32F, 1, 1.0, 0.0, cv::BORDER_REPLICATE);
    cv::Scalar mean, sd;
    cv::meanStdDev(lap, mean, sd);
    return sd[0] * sd[0];
}

}  // namespace hf::eval
