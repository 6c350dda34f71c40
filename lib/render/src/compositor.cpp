// Background addition: fit, warp decision (mesh, folds) and the order of the
// steps. The pixel work is in compositor_warp.cpp and compositor_paste.cpp.
#include "hierface/render/compositor.hpp"

#include "colour_match.hpp"
#include "compositor_kernels.hpp"
#include "hierface/core/error.hpp"
#include "hierface/shape/procrustes.hpp"
#include "hierface/texture/forehead.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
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

double pasteScale(const Landmarks& faceShape, const Landmarks& background, const CompositorOptions& o)
{
    return o.scaleFit ? fitFaceShape(faceShape, background, o.fitPoints, true).scale : 1.0;
}

namespace {

// One landmark index of a region item, or -1 when `text` is not all digits.
int regionIndex(const std::string& text)
{
    if (text.empty() || text.size() > 3 || !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }))
        return -1;
    return std::stoi(text);
}

}  // namespace

std::vector<int> parseRegion(const std::string& text)
{
    std::vector<int> out;
    if (text.empty() || text == "face") return out;
    std::string spaced = text;
    std::replace(spaced.begin(), spaced.end(), ',', ' ');
    std::istringstream items(spaced);
    for (std::string it; items >> it;) {
        const size_t dash = it.find('-');
        const int lo = regionIndex(it.substr(0, dash));
        const int hi = dash == std::string::npos ? lo : regionIndex(it.substr(dash + 1));
        if (lo < 0 || hi < 0) throw InvalidArgument("Region item '" + it + "' is not a landmark index or a range like 48-67.");
        if (hi >= kNumLandmarks || lo > hi)
            throw InvalidArgument("Region item '" + it + "' is not within the landmark indices 0..67.");
        for (int i = lo; i <= hi; ++i) {
            if (std::find(out.begin(), out.end(), i) != out.end())
                throw InvalidArgument("Region lists landmark " + std::to_string(i) + " twice.");
            out.push_back(i);
        }
    }
    if (out.size() < 3) throw InvalidArgument("Region '" + text + "' needs at least 3 landmarks.");
    return out;
}

std::string regionText(const std::vector<int>& region)
{
    std::string out;
    for (size_t i = 0; i < region.size();) {
        size_t j = i;
        while (j + 1 < region.size() && region[j + 1] == region[j] + 1) ++j;
        out += (out.empty() ? "" : ",") + std::to_string(region[i]) + (j > i ? "-" + std::to_string(region[j]) : "");
        i = j + 1;
    }
    return out;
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
    if (!o.region.empty()) parseRegion(regionText(o.region));  // the same checks as the text form
    if (!(o.colourSmoothing >= 0.0 && o.colourSmoothing < 1.0))
        throw InvalidArgument("Compositor: colourSmoothing " + std::to_string(o.colourSmoothing) + " is not in [0, 1).");
}

// faceRgba with alpha zeroed outside the convex hull of `region`'s points
// of `shape` (face-image pixels), into `out`.
void cutToRegion(const cv::Mat& faceRgba, const Landmarks& shape, const std::vector<int>& region, cv::Mat& mask,
                 cv::Mat& alpha, cv::Mat& out)
{
    std::vector<cv::Point2f> pts, hull;
    for (int i : region) pts.emplace_back(float(shape(i, 0)), float(shape(i, 1)));
    cv::convexHull(pts, hull);
    constexpr int kShift = 4;  // sub-pixel vertices
    std::vector<cv::Point> poly;
    for (const auto& p : hull) poly.emplace_back(int(std::lround(p.x * (1 << kShift))), int(std::lround(p.y * (1 << kShift))));
    mask.create(faceRgba.size(), CV_8UC1);
    mask.setTo(0);
    cv::fillConvexPoly(mask, poly, cv::Scalar(255), cv::LINE_8, kShift);
    faceRgba.copyTo(out);
    cv::extractChannel(out, alpha, 3);
    cv::bitwise_and(alpha, mask, alpha);
    cv::insertChannel(alpha, out, 3);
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

void Compositor::matchColour(const cv::Mat& face, const Landmarks& faceShape, const shape::Similarity& faceToOut,
                             const cv::Mat& out, ChannelOrder order)
{
    // Band and cells relative to the face's size (outer eye corners), so
    // the fit sees the same skin at any render scale.
    const double eyes = (faceShape.row(45) - faceShape.row(36)).norm();
    const double band = std::max(4.0, 0.3 * eyes), cell = std::max(3.0, 0.12 * eyes);
    const detail::ColourMap m = detail::fitColourMap(face, faceToOut, out, order, band, cell, matchMask_, matchDist_);
    if (m.cells > 0) {
        const double keep = colourValid_ ? opt_.colourSmoothing : 0.0;
        colourGain_ = keep * colourGain_ + (1 - keep) * m.gain;
        colourOffset_ = keep * colourOffset_ + (1 - keep) * m.offset;
        colourValid_ = true;
    }
    // No estimate this frame: the last map, or none before the first.
    detail::ColourMap use;
    if (colourValid_) use.gain = colourGain_, use.offset = colourOffset_;
    detail::applyColourMap(face, use, matchedFace_);
}

ComposeResult Compositor::compose(const cv::Mat& background, const Landmarks& backgroundLandmarks,
                                  const cv::Mat& faceRgba, const Landmarks& faceShape, cv::Mat& out,
                                  ChannelOrder order, double opacity)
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
        // With a region only its landmarks move; the footage keeps the rest.
        Landmarks target = r.shape;
        if (!opt_.region.empty()) {
            target = backgroundLandmarks;
            for (int i : opt_.region) target.row(i) = r.shape.row(i);
        }
        const WarpShape to = warpShape(target, ring);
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
    const cv::Mat* face = &faceRgba;
    if (!opt_.region.empty()) {
        cutToRegion(faceRgba, faceShape, opt_.region, regionMask_, regionAlpha_, regionFace_);
        face = &regionFace_;
    }
    if (opt_.matchColour) {
        matchColour(*face, faceShape, r.transform, out, order);
        r.colourGain = colourGain_;
        r.colourOffset = colourOffset_;
        face = &matchedFace_;
    }
    if (detail::prepareFace(*face, opt_.feather, alpha_, mask_, dist_, premultiplied_, view, origin)) {
        const cv::Rect pasted = detail::pasteFace(view, origin, r.transform, order, opt_.interpolation, out);
        r.touched = r.touched.empty() ? pasted : (pasted.empty() ? r.touched : (r.touched | pasted));
    }
    opacity = std::clamp(opacity, 0.0, 1.0);
    if (opacity < 1.0 && !r.touched.empty()) {
        cv::Mat region = out(r.touched);
        cv::addWeighted(region, opacity, background(r.touched), 1.0 - opacity, 0.0, region);
    }
    return r;
}

}  // namespace hf::render
