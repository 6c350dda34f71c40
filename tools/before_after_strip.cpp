#include "before_after_strip.hpp"

#include <algorithm>

namespace hf::cli {

cv::Mat beforeAfterStrip(const std::vector<cv::Mat>& before, const std::vector<cv::Mat>& after,
                         const std::vector<Landmarks>& shapes)
{
    const cv::Size full = before.front().size();
    cv::Rect box(0, 0, full.width, full.height);
    double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
    for (const auto& s : shapes) {
        if (!s.allFinite()) continue;
        x0 = std::min(x0, s.col(0).minCoeff());
        y0 = std::min(y0, s.col(1).minCoeff());
        x1 = std::max(x1, s.col(0).maxCoeff());
        y1 = std::max(y1, s.col(1).maxCoeff());
    }
    if (x1 > x0 && y1 > y0) {
        // Room for the virtual forehead above the brows and a margin around.
        const double w = x1 - x0, h = y1 - y0;
        box = cv::Rect(cv::Point(static_cast<int>(x0 - 0.25 * w), static_cast<int>(y0 - 0.45 * h)),
                       cv::Point(static_cast<int>(x1 + 0.25 * w), static_cast<int>(y1 + 0.15 * h))) &
              box;
    }
    constexpr int kGap = 4;
    const int n = static_cast<int>(before.size());
    cv::Mat strip(2 * box.height + kGap, n * box.width + (n - 1) * kGap, CV_8UC3, cv::Scalar::all(255));
    for (int k = 0; k < n; ++k) {
        const int x = k * (box.width + kGap);
        before[static_cast<size_t>(k)](box).copyTo(strip(cv::Rect(x, 0, box.width, box.height)));
        after[static_cast<size_t>(k)](box).copyTo(strip(cv::Rect(x, box.height + kGap, box.width, box.height)));
    }
    return strip;
}

}  // namespace hf::cli
