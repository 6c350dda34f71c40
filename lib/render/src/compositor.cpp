// Background addition: fit, warp decision (mesh, folds) and the order of the
// steps. The pixel work is in compositor_warp.cpp and compositor_paste.cpp.
#include "hierface/render/compositor.hpp"

#include "compositor_kernels.hpp"
#include "hierface/core/error.hpp"
#include "hierface/shape/procrustes.hpp"
#include "hierface/texture/forehead.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hf::render {

const std::vector<int>& stableFitPoints()
{
    static const std::vector<int> points = {0, 16, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 39, 42, 45};
    return points;
}

WarpShape warpShape(const Landmarks& p, const cv::Rect2d& ring)
{
    WarpShape s;
    s.topRows<kWarpLandmarks>() = p.topRows<kWarpLandmarks>();
    s.middleRows<texture::kNumVirtualForehead>(kWarpLandmarks) = texture::virtualForehead(p);
    const double xs[3] = {ring.x, ring.x + ring.width / 2, ring.x + ring.width};
    const double ys[3] = {ring.y, ring.y + ring.height / 2, ring.y + ring.height};
    int k = kWarpLandmarks + texture::kNumVirtualForehead;
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i)
            if (i != 1 || j != 1) s.row(k++) << xs[i], ys[j];
    return s;
}

cv::Rect2d warpRing(const Landmarks& a, const Landmarks& b, double margin)
{
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const Landmarks* p : {&a, &b}) {
        const WarpShape s = warpShape(*p, cv::Rect2d());
        const auto pts = s.topRows<kWarpLandmarks + texture::kNumVirtualForehead>();
        x0 = std::min(x0, pts.col(0).minCoeff()), x1 = std::max(x1, pts.col(0).maxCoeff());
        y0 = std::min(y0, pts.col(1).minCoeff()), y1 = std::max(y1, pts.col(1).maxCoeff());
    }
    const double grow = margin * std::max(x1 - x0, y1 - y0);
    return {x0 - grow, y0 - grow, x1 - x0 + 2 * grow, y1 - y0 + 2 * grow};
}

bool warpFolds(const WarpShape& from, const WarpShape& to, const shape::Triangulation& triangles)
{
    const shape::Shape2d f = from, t = to;
    constexpr double kMinDoubleArea = 1e-6;  // px²: thinner triangles have no stable affine map
    for (const shape::Triangle& tri : triangles)
        if (!(shape::signedDoubleArea(f, tri) > kMinDoubleArea) || !(shape::signedDoubleArea(t, tri) > kMinDoubleArea))
            return true;
    return false;
}

shape::Similarity fitFaceShape(const Landmarks& faceShape, const Landmarks& background, const std::vector<int>& points,
                               bool withScale)
{
    shape::Shape2d src(Eigen::Index(points.size()), 2), dst(Eigen::Index(points.size()), 2);
    for (size_t i = 0; i < points.size(); ++i) {
        const int k = points[i];
        if (k < 0 || k >= kNumLandmarks)
            throw InvalidArgument("Compositor: fit point index " + std::to_string(k) + " is not an iBUG-68 index.");
        src.row(Eigen::Index(i)) = faceShape.row(k);
        dst.row(Eigen::Index(i)) = background.row(k);
    }
    return shape::procrustes(src, dst, withScale).transform;
}

namespace {

void checkOptions(const CompositorOptions& o)
{
    if (o.feather < 0) throw InvalidArgument("Compositor: feather " + std::to_string(o.feather) + " is negative.");
    if (!(o.ringMargin > 0.0))
        throw InvalidArgument("Compositor: ringMargin " + std::to_string(o.ringMargin) + " must be positive.");
    std::vector<int> p = o.fitPoints;
    std::sort(p.begin(), p.end());
    if (std::adjacent_find(p.begin(), p.end()) != p.end())
        throw InvalidArgument("Compositor: fitPoints lists an index twice.");
    if (p.size() < 2) throw InvalidArgument("Compositor: fitPoints needs at least 2 indices.");
    if (p.front() < 0 || p.back() >= kNumLandmarks)
        throw InvalidArgument("Compositor: fitPoints index " + std::to_string(p.front() < 0 ? p.front() : p.back()) +
                              " is not an iBUG-68 index.");
}

bool overlaps(const cv::Mat& a, const cv::Mat& b)
{
    if (a.empty() || b.empty()) return false;
    const uchar *a0 = a.datastart, *a1 = a.dataend, *b0 = b.datastart, *b1 = b.dataend;
    return a0 < b1 && b0 < a1;
}

}  // namespace

Compositor::Compositor(const CompositorOptions& options, shape::Triangulation warpTriangles)
    : opt_(options), triangles_(std::move(warpTriangles))
{
    checkOptions(opt_);
    for (const shape::Triangle& t : triangles_)
        for (int i : t)
            if (i < 0 || i >= kWarpPoints)
                throw InvalidArgument("Compositor: warp triangle index " + std::to_string(i) +
                                      " is not a warp-shape row (0.." + std::to_string(kWarpPoints - 1) + ").");
}

void Compositor::setOptions(const CompositorOptions& options)
{
    checkOptions(options);
    opt_ = options;
}

ComposeResult Compositor::compose(const cv::Mat& background, const Landmarks& backgroundLandmarks,
                                  const cv::Mat& faceRgba, const Landmarks& faceShape, cv::Mat& out,
                                  ChannelOrder order)
{
    if (background.empty() || (background.type() != CV_8UC3 && background.type() != CV_8UC4))
        throw InvalidArgument("Compositor: the background must be a non-empty CV_8UC3 or CV_8UC4 image.");
    if (faceRgba.empty() || faceRgba.type() != CV_8UC4)
        throw InvalidArgument("Compositor: the face must be a non-empty CV_8UC4 RGBA image.");
    const int cn = background.channels();
    if (order.r < 0 || order.g < 0 || order.b < 0 || order.r >= cn || order.g >= cn || order.b >= cn ||
        order.r == order.g || order.g == order.b || order.r == order.b)
        throw InvalidArgument("Compositor: the channel order (" + std::to_string(order.r) + ", " +
                              std::to_string(order.g) + ", " + std::to_string(order.b) +
                              ") is not three distinct channels of the background.");
    if (!backgroundLandmarks.allFinite() || !faceShape.allFinite())
        throw InvalidArgument("Compositor: the landmarks contain non-finite coordinates.");
    if (overlaps(out, background)) throw InvalidArgument("Compositor: out shares memory with the background.");

    ComposeResult r;
    r.transform = fitFaceShape(faceShape, backgroundLandmarks, opt_.fitPoints, opt_.scaleFit);
    r.shape = r.transform.apply(shape::Shape2d(faceShape));
    ++frames_;

    out.create(background.size(), background.type());
    background.copyTo(out);
    const cv::Rect frame(0, 0, background.cols, background.rows);

    if (opt_.warpBackground) {
        const cv::Rect2d ring = warpRing(backgroundLandmarks, r.shape, opt_.ringMargin);
        const WarpShape from = warpShape(backgroundLandmarks, ring);
        const WarpShape to = warpShape(r.shape, ring);
        if (triangles_.empty()) triangles_ = shape::delaunay(from);
        if (warpFolds(from, to, triangles_)) {
            r.folded = true;
            ++folded_;
        } else {
            const cv::Rect clip = cv::Rect(cv::Point(int(std::floor(ring.x)), int(std::floor(ring.y))),
                                           cv::Point(int(std::ceil(ring.x + ring.width)) + 1,
                                                     int(std::ceil(ring.y + ring.height)) + 1)) & frame;
            if (!clip.empty()) detail::warpTriangles(background, from, to, triangles_, clip, out);
            r.warped = true;
            r.touched |= clip;
        }
    }

    cv::Mat view;
    cv::Point origin;
    if (detail::prepareFace(faceRgba, opt_.feather, alpha_, mask_, dist_, premultiplied_, view, origin)) {
        const cv::Rect pasted = detail::pasteFace(view, origin, r.transform, order, out);
        r.touched = r.touched.empty() ? pasted : (pasted.empty() ? r.touched : (r.touched | pasted));
    }
    return r;
}

}  // namespace hf::render
