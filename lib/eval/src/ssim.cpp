#include "hierface/eval/ssim.hpp"

#include "hierface/core/error.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hf::eval {

double ssim(const cv::Mat& a, const cv::Mat& b, cv::Rect box)
{
    if (a.type() != CV_8UC3 || b.type() != CV_8UC3 || a.size() != b.size())
        throw InvalidArgument("ssim needs two 8-bit BGR images of one size.");
    box &= cv::Rect(0, 0, a.cols, a.rows);
    if (box.empty()) return std::numeric_limits<double>::quiet_NaN();
    constexpr int kTaps = 11, kHalf = kTaps / 2;
    constexpr double kSigma = 1.5, c1 = (0.01 * 255) * (0.01 * 255), c2 = (0.03 * 255) * (0.03 * 255);
    // The window around every box pixel: the box grown by half a window.
    const cv::Rect grown = cv::Rect(box.x - kHalf, box.y - kHalf, box.width + 2 * kHalf, box.height + 2 * kHalf) &
                           cv::Rect(0, 0, a.cols, a.rows);
    cv::Mat ga, gb;
    cv::cvtColor(a(grown), ga, cv::COLOR_BGR2GRAY);
    cv::cvtColor(b(grown), gb, cv::COLOR_BGR2GRAY);
    ga.convertTo(ga, CV_64F);
    gb.convertTo(gb, CV_64F);
    const auto blur = [](const cv::Mat& m) {
        cv::Mat o;
        cv::GaussianBlur(m, o, cv::Size(kTaps, kTaps), kSigma, kSigma, cv::BORDER_REFLECT);
        return o;
    };
    const cv::Mat ma = blur(ga), mb = blur(gb);
    const cv::Mat saa = blur(ga.mul(ga)) - ma.mul(ma), sbb = blur(gb.mul(gb)) - mb.mul(mb),
                  sab = blur(ga.mul(gb)) - ma.mul(mb);
    const cv::Rect inner(box.x - grown.x, box.y - grown.y, box.width, box.height);
    double sum = 0;
    for (int y = inner.y; y < inner.y + inner.height; ++y)
        for (int x = inner.x; x < inner.x + inner.width; ++x) {
            const double mx = ma.at<double>(y, x), my = mb.at<double>(y, x);
            sum += (2 * mx * my + c1) * (2 * sab.at<double>(y, x) + c2) /
                   ((mx * mx + my * my + c1) * (saa.at<double>(y, x) + sbb.at<double>(y, x) + c2));
        }
    return sum / double(box.area());
}

cv::Rect upperFaceBox(const Landmarks& points, cv::Size frame)
{
    const auto upper = points.middleRows(17, 31);  // 17..47
    if (!upper.allFinite()) return {};
    const cv::Point lo(int(std::floor(upper.col(0).minCoeff())), int(std::floor(upper.col(1).minCoeff())));
    const cv::Point hi(int(std::ceil(upper.col(0).maxCoeff())) + 1, int(std::ceil(upper.col(1).maxCoeff())) + 1);
    return cv::Rect(lo, hi) & cv::Rect(cv::Point(0, 0), frame);
}

}  // namespace hf::eval
