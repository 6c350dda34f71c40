#include "hierface/shape/piecewise_affine.hpp"

#include "hierface/core/enum_names.hpp"
#include "hierface/core/error.hpp"
#include "hierface/shape/catmull_rom.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hf::shape {

namespace {

// Pixel centres within this barycentric slack of an edge count as inside, so
// points lying exactly on a shared edge are never lost to rounding.
constexpr double kInsideSlack = 1e-7;

// Narrows [lo, hi] to the x where p + q x >= -kInsideSlack.
inline void clipSpan(double p, double q, double& lo, double& hi)
{
    if (q > 0.0)
        lo = std::max(lo, (-kInsideSlack - p) / q);
    else if (q < 0.0)
        hi = std::min(hi, (-kInsideSlack - p) / q);
    else if (p < -kInsideSlack)
        hi = lo - 1.0;
}

template <typename T, int C>
struct Px {
    using type = T;
    static constexpr int channels = C;
};

// Calls f(Px<T, C>{}) for the four supported types.
template <typename F>
void dispatch(int type, const char* what, F&& f)
{
    switch (type) {
    case CV_8UC1: f(Px<std::uint8_t, 1>{}); break;
    case CV_8UC3: f(Px<std::uint8_t, 3>{}); break;
    case CV_32FC1: f(Px<float, 1>{}); break;
    case CV_32FC3: f(Px<float, 3>{}); break;
    default:
        throw InvalidArgument(std::string("Piecewise-affine warp: ") + what + " has unsupported type " +
                              cv::typeToString(type) + " (need CV_8UC1, CV_8UC3, CV_32FC1 or CV_32FC3).");
    }
}

inline void store(std::uint8_t* dst, float v) { *dst = cv::saturate_cast<std::uint8_t>(v); }
inline void store(float* dst, float v) { *dst = v; }

// Cell corner indices and weights of (u, v), clamped to a w x h grid (border
// replicate). The pre-clamp keeps far-away positions from overflowing int.
struct Cell {
    int x0, x1, y0, y1;
    float ax, ay;
};
inline Cell cellAt(float u, float v, int w, int h)
{
    u = std::min(std::max(u, -1.0f), static_cast<float>(w));
    v = std::min(std::max(v, -1.0f), static_cast<float>(h));
    const float fu = std::floor(u), fv = std::floor(v);
    Cell c;
    c.ax = u - fu;
    c.ay = v - fv;
    const int x = static_cast<int>(fu), y = static_cast<int>(fv);
    c.x0 = std::min(std::max(x, 0), w - 1);
    c.x1 = std::min(std::max(x + 1, 0), w - 1);
    c.y0 = std::min(std::max(y, 0), h - 1);
    c.y1 = std::min(std::max(y + 1, 0), h - 1);
    return c;
}

// Catmull-Rom taps (offsets -1, 0, 1, 2 from floor(u)) and weights of u on
// a grid of n, border replicated; `inside` says whether all four taps are
// real grid points (no clamping).
struct Taps {
    int i[4];
    float w[4];
    bool inside;
};
inline Taps cubicTaps(float u, int n)
{
    u = std::min(std::max(u, -1.0f), static_cast<float>(n));
    const float f = std::floor(u);
    const int x = static_cast<int>(f);
    Taps k;
    catmullRomWeights(u - f, k.w);
    k.inside = x - 1 >= 0 && x + 2 <= n - 1;
    for (int j = 0; j < 4; ++j) k.i[j] = std::min(std::max(x - 1 + j, 0), n - 1);
    return k;
}

// Σ wy_j Σ wx_i img(y_j, x_i) for channel ch.
template <typename T, int C>
inline float cubicRead(const cv::Mat& img, const Taps& tx, const Taps& ty, int ch)
{
    float acc = 0.0f;
    for (int j = 0; j < 4; ++j) {
        const T* r = img.ptr<T>(ty.i[j]);
        acc += ty.w[j] * (tx.w[0] * r[tx.i[0] * C + ch] + tx.w[1] * r[tx.i[1] * C + ch] + tx.w[2] * r[tx.i[2] * C + ch] +
                          tx.w[3] * r[tx.i[3] * C + ch]);
    }
    return acc;
}

}  // namespace

namespace {
constexpr EnumName<Interpolation> kInterpolationNames[] = {{Interpolation::Bilinear, "bilinear"},
                                                           {Interpolation::Cubic, "cubic"}};
}  // namespace

const char* interpolationName(Interpolation interpolation)
{
    return enumName(kInterpolationNames, interpolation);
}

bool parseInterpolation(const std::string& text, Interpolation& out)
{
    return tryParseEnum(kInterpolationNames, text, out);
}

ReferenceFrame fitReferenceFrame(const Shape2d& shape, int margin)
{
    if (margin < 0) throw InvalidArgument("fitReferenceFrame: margin " + std::to_string(margin) + " is negative.");
    if (shape.rows() == 0 || !shape.allFinite())
        throw InvalidArgument("fitReferenceFrame: the shape is empty or not finite.");
    const Eigen::RowVector2d lo = shape.colwise().minCoeff(), hi = shape.colwise().maxCoeff();
    ReferenceFrame f;
    f.shape = (shape.rowwise() - lo).array() + static_cast<double>(margin);
    const Eigen::RowVector2d extent = hi - lo;
    f.size = cv::Size(static_cast<int>(std::ceil(extent.x())) + 2 * margin + 1,
                      static_cast<int>(std::ceil(extent.y())) + 2 * margin + 1);
    return f;
}

PiecewiseAffineWarp::PiecewiseAffineWarp(const Shape2d& reference, Triangulation triangles, cv::Size frame)
    : reference_(reference), triangles_(std::move(triangles)), frame_(frame)
{
    if (frame.width <= 0 || frame.height <= 0)
        throw InvalidArgument("Piecewise-affine warp: reference frame " + std::to_string(frame.width) + "x" +
                              std::to_string(frame.height) + " is empty.");
    if (!reference_.allFinite()) throw InvalidArgument("Piecewise-affine warp: the reference shape is not finite.");
    const int n = static_cast<int>(reference_.rows());
    for (std::size_t i = 0; i < triangles_.size(); ++i) {
        for (int k : triangles_[i])
            if (k < 0 || k >= n)
                throw InvalidArgument("Piecewise-affine warp: triangle " + std::to_string(i) + " uses index " +
                                      std::to_string(k) + ", outside the " + std::to_string(n) +
                                      "-point reference shape.");
        if (signedDoubleArea(reference_, triangles_[i]) == 0.0)
            throw InvalidArgument("Piecewise-affine warp: triangle " + std::to_string(i) +
                                  " has zero area in the reference shape.");
    }

    cv::Mat_<int> owner(frame, -1);
    cv::Mat_<cv::Vec2f> bary(frame, cv::Vec2f(0, 0));
    for (std::size_t i = 0; i < triangles_.size(); ++i) {
        const Triangle& t = triangles_[i];
        const Eigen::RowVector2d a = reference_.row(t[0]), b = reference_.row(t[1]), c = reference_.row(t[2]);
        const Eigen::RowVector2d e1 = b - a, e2 = c - a;
        const double d = e1.x() * e2.y() - e1.y() * e2.x();
        const double lox = std::min({a.x(), b.x(), c.x()}), hix = std::max({a.x(), b.x(), c.x()});
        const double loy = std::min({a.y(), b.y(), c.y()}), hiy = std::max({a.y(), b.y(), c.y()});
        const int x0 = std::max(0, static_cast<int>(std::ceil(lox - 1e-6)));
        const int x1 = std::min(frame.width - 1, static_cast<int>(std::floor(hix + 1e-6)));
        const int y0 = std::max(0, static_cast<int>(std::ceil(loy - 1e-6)));
        const int y1 = std::min(frame.height - 1, static_cast<int>(std::floor(hiy + 1e-6)));
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) {
                if (owner(y, x) >= 0) continue;
                const double px = x - a.x(), py = y - a.y();
                const double b1 = (px * e2.y() - py * e2.x()) / d;
                const double b2 = (e1.x() * py - e1.y() * px) / d;
                if (b1 < -kInsideSlack || b2 < -kInsideSlack || 1.0 - b1 - b2 < -kInsideSlack) continue;
                owner(y, x) = static_cast<int>(i);
                bary(y, x) = cv::Vec2f(static_cast<float>(b1), static_cast<float>(b2));
            }
    }

    mask_ = cv::Mat::zeros(frame, CV_8UC1);
    for (int y = 0; y < frame.height; ++y)
        for (int x = 0; x < frame.width; ++x)
            if (owner(y, x) >= 0) {
                entries_.push_back(Entry{x, y, owner(y, x), bary(y, x)[0], bary(y, x)[1]});
                mask_.at<std::uint8_t>(y, x) = 255;
            }
}

void PiecewiseAffineWarp::checkTarget(const Shape2d& target) const
{
    if (target.rows() != reference_.rows())
        throw InvalidArgument("Piecewise-affine warp: the target shape has " + std::to_string(target.rows()) +
                              " points, the reference " + std::to_string(reference_.rows()) + ".");
    if (!target.allFinite()) throw InvalidArgument("Piecewise-affine warp: the target shape is not finite.");
}

cv::Mat PiecewiseAffineWarp::sample(const cv::Mat& image, const Shape2d& target, Interpolation interpolation) const
{
    cv::Mat patch;
    sample(image, target, patch, interpolation);
    return patch;
}

void PiecewiseAffineWarp::sample(const cv::Mat& image, const Shape2d& target, cv::Mat& patch,
                                 Interpolation interpolation) const
{
    checkTarget(target);
    if (image.empty()) throw InvalidArgument("Piecewise-affine warp: the image to sample is empty.");
    // Target vertices per triangle, flat, so the pixel loop reads 6 floats.
    std::vector<float> tv(6 * triangles_.size());
    for (std::size_t i = 0; i < triangles_.size(); ++i)
        for (int k = 0; k < 3; ++k) {
            tv[6 * i + 2 * k] = static_cast<float>(target(triangles_[i][k], 0));
            tv[6 * i + 2 * k + 1] = static_cast<float>(target(triangles_[i][k], 1));
        }
    dispatch(image.type(), "the image to sample", [&](auto px) {
        using T = typename decltype(px)::type;
        constexpr int C = decltype(px)::channels;
        patch.create(frame_, image.type());
        patch.setTo(cv::Scalar::all(0));
        const int w = image.cols, h = image.rows;
        for (const Entry& e : entries_) {
            const float* t = &tv[6 * static_cast<std::size_t>(e.tri)];
            const float b0 = 1.0f - e.b1 - e.b2;
            const float u = b0 * t[0] + e.b1 * t[2] + e.b2 * t[4];
            const float v = b0 * t[1] + e.b1 * t[3] + e.b2 * t[5];
            T* dst = patch.ptr<T>(e.y) + e.x * C;
            if (interpolation == Interpolation::Cubic) {
                const Taps tx = cubicTaps(u, w), ty = cubicTaps(v, h);
                for (int ch = 0; ch < C; ++ch) store(dst + ch, cubicRead<T, C>(image, tx, ty, ch));
                continue;
            }
            const Cell cell = cellAt(u, v, w, h);
            const T* r0 = image.ptr<T>(cell.y0);
            const T* r1 = image.ptr<T>(cell.y1);
            for (int ch = 0; ch < C; ++ch) {
                const float top = (1.0f - cell.ax) * r0[cell.x0 * C + ch] + cell.ax * r0[cell.x1 * C + ch];
                const float bot = (1.0f - cell.ax) * r1[cell.x0 * C + ch] + cell.ax * r1[cell.x1 * C + ch];
                store(dst + ch, (1.0f - cell.ay) * top + cell.ay * bot);
            }
        }
    });
}

void PiecewiseAffineWarp::render(const cv::Mat& patch, const Shape2d& target, cv::Mat& out,
                                 Interpolation interpolation) const
{
    checkTarget(target);
    if (patch.size() != frame_)
        throw InvalidArgument("Piecewise-affine warp: the patch is " + std::to_string(patch.cols) + "x" +
                              std::to_string(patch.rows) + ", the reference frame " + std::to_string(frame_.width) +
                              "x" + std::to_string(frame_.height) + ".");
    if (out.empty() || out.type() != patch.type())
        throw InvalidArgument("Piecewise-affine warp: the output image must be allocated with the patch's type " +
                              cv::typeToString(patch.type()) + ".");

    // Per target triangle: barycentrics as affine functions of the output
    // pixel (b = k0 + kx x + ky y), and the reference position they imply.
    struct TriMap {
        double b1[3], b2[3];
        double rx[3], ry[3];
        int x0, x1, y0, y1;
    };
    std::vector<TriMap> maps;
    maps.reserve(triangles_.size());
    for (const Triangle& t : triangles_) {
        const Eigen::RowVector2d a = target.row(t[0]), b = target.row(t[1]), c = target.row(t[2]);
        const Eigen::RowVector2d e1 = b - a, e2 = c - a;
        const double d = e1.x() * e2.y() - e1.y() * e2.x();
        if (d == 0.0) continue;  // collapsed in the target: covers no pixel
        TriMap m;
        // b1 = ((x - ax) e2y - (y - ay) e2x) / d,  b2 = (e1x (y - ay) - e1y (x - ax)) / d
        m.b1[1] = e2.y() / d;
        m.b1[2] = -e2.x() / d;
        m.b1[0] = -(a.x() * m.b1[1] + a.y() * m.b1[2]);
        m.b2[1] = -e1.y() / d;
        m.b2[2] = e1.x() / d;
        m.b2[0] = -(a.x() * m.b2[1] + a.y() * m.b2[2]);
        const Eigen::RowVector2d r0 = reference_.row(t[0]);
        const Eigen::RowVector2d f1 = reference_.row(t[1]) - r0, f2 = reference_.row(t[2]) - r0;
        for (int k = 0; k < 3; ++k) {
            m.rx[k] = (k == 0 ? r0.x() : 0.0) + f1.x() * m.b1[k] + f2.x() * m.b2[k];
            m.ry[k] = (k == 0 ? r0.y() : 0.0) + f1.y() * m.b1[k] + f2.y() * m.b2[k];
        }
        const double lox = std::min({a.x(), b.x(), c.x()}), hix = std::max({a.x(), b.x(), c.x()});
        const double loy = std::min({a.y(), b.y(), c.y()}), hiy = std::max({a.y(), b.y(), c.y()});
        m.x0 = static_cast<int>(std::max(0.0, std::ceil(lox - 1e-6)));
        m.x1 = static_cast<int>(std::min(out.cols - 1.0, std::floor(hix + 1e-6)));
        m.y0 = static_cast<int>(std::max(0.0, std::ceil(loy - 1e-6)));
        m.y1 = static_cast<int>(std::min(out.rows - 1.0, std::floor(hiy + 1e-6)));
        maps.push_back(m);
    }

    dispatch(patch.type(), "the patch to render", [&](auto px) {
        using T = typename decltype(px)::type;
        constexpr int C = decltype(px)::channels;
        const int w = frame_.width, h = frame_.height;
        for (const TriMap& m : maps)
            for (int y = m.y0; y <= m.y1; ++y) {
                T* row = out.ptr<T>(y);
                // On this row each barycentric is p + q x; intersecting the
                // three half-lines p + q x >= -slack gives the span at once.
                double lo = m.x0, hi = m.x1;
                const double p1 = m.b1[0] + m.b1[2] * y, p2 = m.b2[0] + m.b2[2] * y;
                clipSpan(p1, m.b1[1], lo, hi);
                clipSpan(p2, m.b2[1], lo, hi);
                clipSpan(1.0 - p1 - p2, -m.b1[1] - m.b2[1], lo, hi);
                const int xs = static_cast<int>(std::ceil(lo)), xe = static_cast<int>(std::floor(hi));
                for (int x = xs; x <= xe; ++x) {
                    const float u = static_cast<float>(m.rx[0] + m.rx[1] * x + m.rx[2] * y);
                    const float v = static_cast<float>(m.ry[0] + m.ry[1] * x + m.ry[2] * y);
                    if (interpolation == Interpolation::Cubic) {
                        const Taps tx = cubicTaps(u, w), ty = cubicTaps(v, h);
                        bool all = tx.inside && ty.inside;
                        for (int j = 0; j < 4 && all; ++j) {
                            const std::uint8_t* k = mask_.ptr<std::uint8_t>(ty.i[j]);
                            all = k[tx.i[0]] && k[tx.i[1]] && k[tx.i[2]] && k[tx.i[3]];
                        }
                        if (all) {
                            for (int ch = 0; ch < C; ++ch) store(row + x * C + ch, cubicRead<T, C>(patch, tx, ty, ch));
                            continue;
                        }
                    }
                    const Cell cell = cellAt(u, v, w, h);
                    const std::uint8_t* k0 = mask_.ptr<std::uint8_t>(cell.y0);
                    const std::uint8_t* k1 = mask_.ptr<std::uint8_t>(cell.y1);
                    // Only mask pixels carry data; renormalising keeps the
                    // zeros outside the mesh from darkening its border.
                    const float w00 = k0[cell.x0] ? (1.0f - cell.ax) * (1.0f - cell.ay) : 0.0f;
                    const float w01 = k0[cell.x1] ? cell.ax * (1.0f - cell.ay) : 0.0f;
                    const float w10 = k1[cell.x0] ? (1.0f - cell.ax) * cell.ay : 0.0f;
                    const float w11 = k1[cell.x1] ? cell.ax * cell.ay : 0.0f;
                    const float sum = w00 + w01 + w10 + w11;
                    if (sum <= 0.0f) continue;  // no patch data within a pixel
                    const float inv = 1.0f / sum;
                    const T* p0 = patch.ptr<T>(cell.y0);
                    const T* p1 = patch.ptr<T>(cell.y1);
                    for (int ch = 0; ch < C; ++ch) {
                        const float val = w00 * p0[cell.x0 * C + ch] + w01 * p0[cell.x1 * C + ch] +
                                          w10 * p1[cell.x0 * C + ch] + w11 * p1[cell.x1 * C + ch];
                        store(row + x * C + ch, val * inv);
                    }
                }
            }
    });
}

Eigen::VectorXf PiecewiseAffineWarp::gather(const cv::Mat& patch) const
{
    if (patch.size() != frame_)
        throw InvalidArgument("Piecewise-affine warp: gather needs a " + std::to_string(frame_.width) + "x" +
                              std::to_string(frame_.height) + " patch, got " + std::to_string(patch.cols) + "x" +
                              std::to_string(patch.rows) + ".");
    Eigen::VectorXf v;
    dispatch(patch.type(), "the patch to gather", [&](auto px) {
        using T = typename decltype(px)::type;
        constexpr int C = decltype(px)::channels;
        v.resize(static_cast<Eigen::Index>(entries_.size()) * C);
        Eigen::Index i = 0;
        for (const Entry& e : entries_) {
            const T* src = patch.ptr<T>(e.y) + e.x * C;
            for (int ch = 0; ch < C; ++ch) v(i++) = static_cast<float>(src[ch]);
        }
    });
    return v;
}

cv::Mat PiecewiseAffineWarp::scatter(const Eigen::Ref<const Eigen::VectorXf>& v, int type) const
{
    cv::Mat patch;
    dispatch(type, "the patch to scatter", [&](auto px) {
        using T = typename decltype(px)::type;
        constexpr int C = decltype(px)::channels;
        if (v.size() != static_cast<Eigen::Index>(entries_.size()) * C)
            throw InvalidArgument("Piecewise-affine warp: scatter needs " +
                                  std::to_string(entries_.size() * C) + " values, got " +
                                  std::to_string(v.size()) + ".");
        patch = cv::Mat::zeros(frame_, type);
        Eigen::Index i = 0;
        for (const Entry& e : entries_) {
            T* dst = patch.ptr<T>(e.y) + e.x * C;
            for (int ch = 0; ch < C; ++ch) store(dst + ch, v(i++));
        }
    });
    return patch;
}

}  // namespace hf::shape
