#include "hierface/shape/triangulation.hpp"

#include "hierface/core/error.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace hf::shape {

double signedDoubleArea(const Shape2d& s, const Triangle& t)
{
    const Eigen::RowVector2d a = s.row(t[0]), b = s.row(t[1]), c = s.row(t[2]);
    return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

namespace {

void checkPoints(const Shape2d& points, const std::vector<cv::Point2f>& pts)
{
    const int n = static_cast<int>(points.rows());
    if (n < 3)
        throw InvalidArgument("Delaunay triangulation needs at least 3 points, got " + std::to_string(n) + ".");
    for (int i = 0; i < n; ++i)
        if (!std::isfinite(points(i, 0)) || !std::isfinite(points(i, 1)))
            throw InvalidArgument("Delaunay triangulation: point " + std::to_string(i) + " is not finite.");
    // Sorting indices by float coordinates finds every duplicate in O(n log n);
    // float is what Subdiv2D stores, so points equal only after rounding collide too.
    std::vector<int> order(n);
    for (int i = 0; i < n; ++i) order[i] = i;
    const auto less = [&](int a, int b) {
        return pts[a].x < pts[b].x || (pts[a].x == pts[b].x && pts[a].y < pts[b].y);
    };
    std::sort(order.begin(), order.end(), less);
    for (int k = 1; k < n; ++k) {
        const int a = order[k - 1], b = order[k];
        if (pts[a] == pts[b])
            throw InvalidArgument("Delaunay triangulation: points " + std::to_string(std::min(a, b)) + " and " +
                                  std::to_string(std::max(a, b)) + " are duplicates (" +
                                  std::to_string(points(a, 0)) + ", " + std::to_string(points(a, 1)) + ").");
    }
}

// Index of the input point at exactly `q`, or -1 (a Subdiv2D virtual vertex).
int pointIndex(const std::vector<cv::Point2f>& pts, const cv::Point2f& q)
{
    int best = -1;
    float bestD = std::numeric_limits<float>::infinity();
    for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
        const float dx = pts[i].x - q.x, dy = pts[i].y - q.y, d = dx * dx + dy * dy;
        if (d < bestD) {
            bestD = d;
            best = i;
        }
    }
    // Subdiv2D hands back the very floats we inserted, so anything but an
    // exact hit is one of its outer virtual vertices.
    return bestD == 0.0f ? best : -1;
}

}  // namespace

Triangulation delaunay(const Shape2d& points)
{
    const int n = static_cast<int>(points.rows());
    std::vector<cv::Point2f> pts(n);
    for (int i = 0; i < n; ++i)
        pts[i] = cv::Point2f(static_cast<float>(points(i, 0)), static_cast<float>(points(i, 1)));
    checkPoints(points, pts);

    const Eigen::RowVector2d lo = points.colwise().minCoeff(), hi = points.colwise().maxCoeff();
    // Subdiv2D rejects points on or beyond the rectangle's far edges: pad it.
    const int x0 = static_cast<int>(std::floor(lo.x())) - 1, y0 = static_cast<int>(std::floor(lo.y())) - 1;
    const int x1 = static_cast<int>(std::ceil(hi.x())) + 2, y1 = static_cast<int>(std::ceil(hi.y())) + 2;
    cv::Subdiv2D subdiv(cv::Rect(x0, y0, x1 - x0, y1 - y0));
    subdiv.insert(pts);

    std::vector<cv::Vec6f> raw;
    subdiv.getTriangleList(raw);

    // Zero area relative to the shape's extent; collinear triples come out of
    // Subdiv2D as slivers whose area is rounding noise.
    const double extent = std::max((hi - lo).maxCoeff(), 1e-300);
    const double minArea = 1e-12 * extent * extent;

    Triangulation out;
    out.reserve(raw.size());
    for (const cv::Vec6f& r : raw) {
        Triangle t{};
        bool real = true;
        for (int k = 0; k < 3 && real; ++k) {
            t[k] = pointIndex(pts, cv::Point2f(r[2 * k], r[2 * k + 1]));
            real = t[k] >= 0;
        }
        if (!real || t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
        const double area = signedDoubleArea(points, t);
        if (std::abs(area) <= minArea) continue;
        if (area < 0) std::swap(t[1], t[2]);
        // Rotate (keeps orientation) so the smallest index leads.
        std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
        out.push_back(t);
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

}  // namespace hf::shape
