// Piecewise-affine background warp, triangle by triangle: each target
// triangle is scan-converted (edge functions give each row's span) and its
// pixels pull the source through the triangle's affine map, evaluated
// incrementally along the row.
#include "compositor_kernels.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace hf::render::detail {

namespace {

// Half-plane cross(e, p − v) >= −eps restricted to row y, as a bound on x:
// updates [lo, hi]; returns false when the row misses the half-plane.
inline bool clipSpan(double ex, double ey, double vx, double vy, double y, double& lo, double& hi)
{
    constexpr double kEps = 1e-9;
    const double k = -ey;
    const double m = ex * (y - vy) + ey * vx;
    if (k > 0) lo = std::max(lo, (-kEps - m) / k);
    else if (k < 0) hi = std::min(hi, (-kEps - m) / k);
    else if (m < -kEps) return false;
    return true;
}

// Bilinear pull of one pixel; CLAMP = the source position may leave
// [0, cols − 1] x [0, rows − 1] (then it is clamped to the border).
template <int CN, bool CLAMP>
inline void pull(const cv::Mat& src, float sx, float sy, uchar* o)
{
    if (CLAMP) {
        sx = std::clamp(sx, 0.0f, float(src.cols - 1));
        sy = std::clamp(sy, 0.0f, float(src.rows - 1));
    }
    int ix = int(sx), iy = int(sy);
    if (CLAMP) {
        ix = std::min(ix, std::max(0, src.cols - 2));
        iy = std::min(iy, std::max(0, src.rows - 2));
    }
    const float fx = sx - float(ix), fy = sy - float(iy);
    const int dx = CLAMP && src.cols < 2 ? 0 : CN;
    const size_t dy = CLAMP && src.rows < 2 ? 0 : src.step[0];
    const uchar* p = src.data + size_t(iy) * src.step[0] + size_t(ix) * CN;
    for (int c = 0; c < CN; ++c) {
        const float top = p[c] + fx * float(p[c + dx] - p[c]);
        const float bot = p[c + dy] + fx * float(p[c + dy + dx] - p[c + dy]);
        o[c] = uchar(top + fy * (bot - top) + 0.5f);  // a convex mix of bytes: no saturation needed
    }
}

template <int CN, bool CLAMP>
void warpOne(const cv::Mat& src, const Eigen::Matrix<double, 3, 2>& d, const Eigen::Matrix2d& M,
             const Eigen::Vector2d& s0, cv::Rect clip, cv::Mat& out)
{
    const int y0 = std::max(clip.y, int(std::ceil(d.col(1).minCoeff())));
    const int y1 = std::min(clip.y + clip.height - 1, int(std::floor(d.col(1).maxCoeff())));
    const double xMin = std::max<double>(clip.x, d.col(0).minCoeff());
    const double xMax = std::min<double>(clip.x + clip.width - 1, d.col(0).maxCoeff());
    const float stepX = float(M(0, 0)), stepY = float(M(1, 0));
    for (int y = y0; y <= y1; ++y) {
        double lo = xMin, hi = xMax;
        bool hit = true;
        for (int e = 0; e < 3 && hit; ++e) {
            const int a = e, b = (e + 1) % 3;
            hit = clipSpan(d(b, 0) - d(a, 0), d(b, 1) - d(a, 1), d(a, 0), d(a, 1), y, lo, hi);
        }
        if (!hit) continue;
        const int xa = int(std::ceil(lo)), xb = int(std::floor(hi));
        if (xa > xb) continue;
        // Row start in double, steps in float: < 0.01 px error over a row.
        float sx = float(M(0, 0) * (xa - d(0, 0)) + M(0, 1) * (y - d(0, 1)) + s0.x());
        float sy = float(M(1, 0) * (xa - d(0, 0)) + M(1, 1) * (y - d(0, 1)) + s0.y());
        uchar* o = out.ptr<uchar>(y) + xa * CN;
        for (int x = xa; x <= xb; ++x, sx += stepX, sy += stepY, o += CN) pull<CN, CLAMP>(src, sx, sy, o);
    }
}

template <int CN>
void warpTriangle(const cv::Mat& src, const Eigen::Matrix<double, 3, 2>& d, const Eigen::Matrix<double, 3, 2>& s,
                  cv::Rect clip, cv::Mat& out)
{
    // Affine map target -> source: M (p − d0) + s0.
    Eigen::Matrix2d D, S;
    D.col(0) = (d.row(1) - d.row(0)).transpose();
    D.col(1) = (d.row(2) - d.row(0)).transpose();
    S.col(0) = (s.row(1) - s.row(0)).transpose();
    S.col(1) = (s.row(2) - s.row(0)).transpose();
    const Eigen::Matrix2d M = S * D.inverse();
    const Eigen::Vector2d s0 = s.row(0).transpose();
    // Source positions are convex mixes of the source vertices (plus float
    // rounding): when those sit well inside, no clamping is needed.
    const bool inside = s.col(0).minCoeff() >= 0.01 && s.col(1).minCoeff() >= 0.01 &&
                        s.col(0).maxCoeff() <= src.cols - 2.01 && s.col(1).maxCoeff() <= src.rows - 2.01;
    if (inside) warpOne<CN, false>(src, d, M, s0, clip, out);
    else warpOne<CN, true>(src, d, M, s0, clip, out);
}

}  // namespace

void warpTriangles(const cv::Mat& src, const WarpShape& from, const WarpShape& to,
                   const shape::Triangulation& triangles, cv::Rect clip, cv::Mat& out)
{
    Eigen::Matrix<double, 3, 2> d, s;
    for (const shape::Triangle& t : triangles) {
        bool same = true;
        for (int k = 0; k < 3; ++k) {
            d.row(k) = to.row(t[size_t(k)]);
            s.row(k) = from.row(t[size_t(k)]);
            same = same && (d.row(k) - s.row(k)).cwiseAbs().maxCoeff() < 1e-9;
        }
        if (same) continue;  // identity map: out already holds the source there
        if (src.channels() == 3) warpTriangle<3>(src, d, s, clip, out);
        else warpTriangle<4>(src, d, s, clip, out);
    }
}

}  // namespace hf::render::detail
