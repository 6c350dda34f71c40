// Tests for the warping foundation in lib/shape: Delaunay triangulation and
// the piecewise-affine warp (sample / render). Images are analytic functions
// or fixed-seed noise, so every expected value is known exactly.
#include "hierface/core/error.hpp"
#include "hierface/shape/piecewise_affine.hpp"
#include "hierface/shape/triangulation.hpp"
#include "hierface/synthetic/face_model.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

namespace hf::shape {
namespace {

Shape2d squareWithCentre()
{
    Shape2d s(5, 2);
    s << 0, 0, 10, 0, 10, 10, 0, 10, 5, 5;
    return s;
}

// The synthetic mean has its mouth shut, so inner-lip points 61/67, 62/66
// and 63/65 coincide and cannot all be mesh vertices; a mesh is built on the
// mean with the lips parted slightly (1.8 px inner gap at open = 0.1).
Shape2d meanShape(double open = 0.1)
{
    const synthetic::FaceModel model;
    if (open == 0.0) return model.meanShape();
    synthetic::FaceParams p;
    p.open = open;
    return model.deform(p);
}

Shape2d affine(const Shape2d& s, const Eigen::Matrix2d& a, const Eigen::Vector2d& t)
{
    return (s * a.transpose()).rowwise() + t.transpose();
}

TEST(Triangulation, SquareWithCentreGivesFourFans)
{
    const Triangulation tri = delaunay(squareWithCentre());
    ASSERT_EQ(tri.size(), 4u);
    // Each triangle joins the centre (4) to one side of the square.
    std::set<std::set<int>> got, want = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
    for (const Triangle& t : tri) {
        for (int k : t) EXPECT_TRUE(k >= 0 && k < 5) << "virtual vertex leaked: " << k;
        got.insert({t[0], t[1], t[2]});
    }
    EXPECT_EQ(got, want);
}

TEST(Triangulation, TrianglesArePositivelyOrientedAndCanonical)
{
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-50.0, 250.0);
    Shape2d s(40, 2);
    for (int i = 0; i < 40; ++i) s.row(i) << u(rng), u(rng);
    const Triangulation tri = delaunay(s);
    ASSERT_FALSE(tri.empty());
    for (const Triangle& t : tri) {
        EXPECT_GT(signedDoubleArea(s, t), 0.0);
        EXPECT_LT(t[0], t[1]);
        EXPECT_LT(t[0], t[2]);
    }
    EXPECT_TRUE(std::is_sorted(tri.begin(), tri.end()));
    // Mirroring the points flips every orientation; the output must still be positive.
    Shape2d m = s;
    m.col(1) *= -1.0;
    for (const Triangle& t : delaunay(m)) EXPECT_GT(signedDoubleArea(m, t), 0.0);
}

TEST(Triangulation, DuplicatePointsAreRejectedByIndex)
{
    Shape2d s = squareWithCentre();
    s.row(3) = s.row(1);
    try {
        delaunay(s);
        FAIL() << "duplicates accepted";
    } catch (const InvalidArgument& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("points 1 and 3"), std::string::npos) << what;
    }
    EXPECT_THROW(delaunay(Shape2d(2, 2)), InvalidArgument);
}

TEST(Triangulation, CollinearPointsGiveNoTriangles)
{
    Shape2d s(4, 2);
    s << 0, 0, 1, 1, 2, 2, 3, 3;
    EXPECT_TRUE(delaunay(s).empty());
    // A point off the line makes real triangles, none of them degenerate.
    Shape2d t(5, 2);
    t << 0, 0, 1, 1, 2, 2, 3, 3, 0, 3;
    const Triangulation tri = delaunay(t);
    EXPECT_EQ(tri.size(), 3u);
    for (const Triangle& k : tri) EXPECT_GT(signedDoubleArea(t, k), 1e-9);
}

TEST(Triangulation, ClosedMouthMeanShapeReportsCoincidentLipPoints)
{
    try {
        delaunay(meanShape(0.0));
        FAIL() << "coincident inner-lip points accepted";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("points 61 and 67"), std::string::npos) << e.what();
    }
}

TEST(Triangulation, Ibug68MeanShapeIsAValidDelaunayMesh)
{
    const Shape2d s = meanShape();
    const Triangulation tri = delaunay(s);
    ASSERT_GT(tri.size(), 90u);
    double area = 0.0;
    std::set<int> used;
    for (const Triangle& t : tri) {
        const double a = signedDoubleArea(s, t);
        EXPECT_GT(a, 1e-6) << "degenerate triangle " << t[0] << " " << t[1] << " " << t[2];
        area += 0.5 * a;
        used.insert(t.begin(), t.end());
        // Empty circumcircle: no other landmark strictly inside.
        const Eigen::RowVector2d p = s.row(t[0]), q = s.row(t[1]), r = s.row(t[2]);
        const double d = 2.0 * (p.x() * (q.y() - r.y()) + q.x() * (r.y() - p.y()) + r.x() * (p.y() - q.y()));
        const Eigen::RowVector2d c(
            (p.squaredNorm() * (q.y() - r.y()) + q.squaredNorm() * (r.y() - p.y()) + r.squaredNorm() * (p.y() - q.y())) / d,
            (p.squaredNorm() * (r.x() - q.x()) + q.squaredNorm() * (p.x() - r.x()) + r.squaredNorm() * (q.x() - p.x())) / d);
        const double rad = (p - c).norm();
        for (int i = 0; i < s.rows(); ++i) {
            if (i != t[0] && i != t[1] && i != t[2]) {
                EXPECT_GE((s.row(i) - c).norm(), rad * (1.0 - 1e-6)) << "point " << i << " inside circumcircle";
            }
        }
    }
    EXPECT_EQ(used.size(), 68u);
    // A manifold mesh of one simple polygon: interior edges shared by two
    // triangles, boundary edges by one, and Euler's T = 2n - b - 2.
    std::map<std::pair<int, int>, int> edges;
    for (const Triangle& t : tri)
        for (int k = 0; k < 3; ++k) ++edges[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
    int boundary = 0;
    for (const auto& e : edges) {
        EXPECT_LE(e.second, 2) << "edge " << e.first.first << "-" << e.first.second;
        boundary += e.second == 1;
    }
    EXPECT_EQ(int(tri.size()), 2 * 68 - boundary - 2);
    // Up to slivers: Subdiv2D's virtual vertices sit at a finite distance, so
    // a near-flat hull triangle can be lost with them (measured 0.2 %).
    std::vector<cv::Point2f> pts;
    for (int i = 0; i < s.rows(); ++i) pts.emplace_back(float(s(i, 0)), float(s(i, 1)));
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    EXPECT_NEAR(area, cv::contourArea(hull), 5e-3 * area);
}

TEST(PiecewiseAffine, MaskCoversPixelCentresInsideTheMesh)
{
    const PiecewiseAffineWarp warp(squareWithCentre(), delaunay(squareWithCentre()), cv::Size(20, 15));
    // Centres (0..10) x (0..10) inclusive lie in the closed square.
    EXPECT_EQ(warp.pixelCount(), 121);
    EXPECT_EQ(cv::countNonZero(warp.mask()), 121);
    EXPECT_EQ(warp.mask().at<uchar>(10, 10), 255);
    EXPECT_EQ(warp.mask().at<uchar>(11, 10), 0);
    EXPECT_THROW(PiecewiseAffineWarp(squareWithCentre(), {{0, 1, 7}}, cv::Size(20, 15)), InvalidArgument);
    EXPECT_THROW(PiecewiseAffineWarp(squareWithCentre(), {{0, 1, 4}}, cv::Size(0, 15)), InvalidArgument);
}

struct Face {
    ReferenceFrame frame;
    Triangulation tri;
};
Face referenceFace()
{
    Face f;
    f.frame = fitReferenceFrame(meanShape(), 2);
    f.tri = delaunay(f.frame.shape);
    return f;
}

TEST(PiecewiseAffine, IdentityTargetReproducesTheImageInsideTheMask)
{
    const Face f = referenceFace();
    const PiecewiseAffineWarp warp(f.frame.shape, f.tri, f.frame.size);
    cv::Mat img(f.frame.size, CV_32FC1);
    cv::randu(img, 0.0f, 1.0f);
    const cv::Mat patch = warp.sample(img, f.frame.shape);
    ASSERT_EQ(patch.type(), CV_32FC1);
    ASSERT_EQ(patch.size(), f.frame.size);
    double maxErr = 0.0;
    for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x) {
            if (warp.mask().at<uchar>(y, x))
                maxErr = std::max(maxErr, double(std::abs(patch.at<float>(y, x) - img.at<float>(y, x))));
            else
                ASSERT_EQ(patch.at<float>(y, x), 0.0f);
        }
    EXPECT_LT(maxErr, 1e-3);
    EXPECT_GT(warp.pixelCount(), 10000);
}

TEST(PiecewiseAffine, CubicReproducesSmoothImagesAndKeepsMoreDetailThanBilinear)
{
    const Face f = referenceFace();
    const PiecewiseAffineWarp warp(f.frame.shape, f.tri, f.frame.size);
    // Catmull-Rom reproduces quadratics exactly: sample and render of
    // 2 + 0.3x + 0.002y² at a half-pixel shift give it back (away from
    // the frame's border, where taps are replicated).
    const Shape2d shifted = f.frame.shape.rowwise() + Eigen::RowVector2d(0.5, 0.5);
    cv::Mat smooth(f.frame.size.height + 8, f.frame.size.width + 8, CV_32FC1);
    for (int y = 0; y < smooth.rows; ++y)
        for (int x = 0; x < smooth.cols; ++x) smooth.at<float>(y, x) = float(2.0 + 0.3 * x + 0.002 * y * y);
    const cv::Mat patch = warp.sample(smooth, shifted, Interpolation::Cubic);
    double maxErr = 0.0;
    for (int y = 2; y < patch.rows - 2; ++y)
        for (int x = 2; x < patch.cols - 2; ++x)
            if (warp.mask().at<uchar>(y, x))
                maxErr = std::max(maxErr, std::abs(patch.at<float>(y, x) - (2.0 + 0.3 * (x + 0.5) + 0.002 * (y + 0.5) * (y + 0.5))));
    EXPECT_LT(maxErr, 1e-3);
    // A fine pattern (period 3 px) through two half-pixel warps: cubic keeps
    // clearly more of its contrast than bilinear.
    cv::Mat fine(smooth.size(), CV_32FC1);
    for (int y = 0; y < fine.rows; ++y)
        for (int x = 0; x < fine.cols; ++x) fine.at<float>(y, x) = float(std::sin(2 * M_PI * x / 3.0) * std::sin(2 * M_PI * y / 3.0));
    double spread[2];
    for (int k = 0; k < 2; ++k) {
        const Interpolation how = k ? Interpolation::Cubic : Interpolation::Bilinear;
        const cv::Mat once = warp.sample(fine, shifted, how);
        cv::Mat twice(fine.size(), CV_32FC1, cv::Scalar(0));
        warp.render(once, shifted.rowwise() + Eigen::RowVector2d(0.5, 0.5), twice, how);
        cv::Mat inner = cv::Mat::zeros(twice.size(), CV_8UC1);
        cv::erode(cv::Mat(twice != 0), inner, cv::Mat(), cv::Point(-1, -1), 3);
        cv::Scalar mean, sd;
        cv::meanStdDev(twice, mean, sd, inner);
        spread[k] = sd[0];
    }
    EXPECT_GT(spread[1], 1.5 * spread[0]) << "bilinear " << spread[0] << " cubic " << spread[1];
}

// f(x, y) = 3 + 0.5x - 0.25y + 0.01xy: bilinear interpolation reproduces it
// exactly, yet it is not affine, so a wrong mapping shows.
float analytic(double x, double y) { return float(3.0 + 0.5 * x - 0.25 * y + 0.01 * x * y); }

TEST(PiecewiseAffine, KnownAffineTargetMatchesTheAnalyticWarp)
{
    const Face f = referenceFace();
    const PiecewiseAffineWarp warp(f.frame.shape, f.tri, f.frame.size);
    const double s = 1.3, th = 0.35;
    Eigen::Matrix2d a;
    a << s * std::cos(th), -s * std::sin(th), s * std::sin(th), s * std::cos(th);
    const Eigen::Vector2d t(140.0, 20.0);
    const Shape2d target = affine(f.frame.shape, a, t);
    ASSERT_GT(target.col(0).minCoeff(), 0.0);
    ASSERT_GT(target.col(1).minCoeff(), 0.0);
    cv::Mat img(420, 400, CV_32FC3);
    ASSERT_LT(target.col(0).maxCoeff(), img.cols - 1.0);
    ASSERT_LT(target.col(1).maxCoeff(), img.rows - 1.0);
    for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x)
            img.at<cv::Vec3f>(y, x) = cv::Vec3f(analytic(x, y), analytic(y, x), float(0.2 * x));
    const cv::Mat patch = warp.sample(img, target);
    double maxErr = 0.0;
    for (int y = 0; y < patch.rows; ++y)
        for (int x = 0; x < patch.cols; ++x) {
            if (!warp.mask().at<uchar>(y, x)) continue;
            const Eigen::Vector2d q = a * Eigen::Vector2d(x, y) + t;
            const cv::Vec3f got = patch.at<cv::Vec3f>(y, x);
            maxErr = std::max({maxErr, double(std::abs(got[0] - analytic(q.x(), q.y()))),
                               double(std::abs(got[1] - analytic(q.y(), q.x()))),
                               double(std::abs(got[2] - 0.2 * q.x()))});
        }
    EXPECT_LT(maxErr, 1e-2);
}

// Low-frequency texture, so bilinear resampling twice stays close.
cv::Mat smoothImage(cv::Size size, int type)
{
    cv::Mat f(size, CV_32FC3);
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x)
            f.at<cv::Vec3f>(y, x) = cv::Vec3f(float(128 + 80 * std::sin(x / 9.0) * std::cos(y / 11.0)),
                                              float(128 + 90 * std::cos((x + y) / 13.0)),
                                              float(60 + 0.5 * x));
    cv::Mat out;
    if (CV_MAT_CN(type) == 1) cv::cvtColor(f, f, cv::COLOR_BGR2GRAY);
    f.convertTo(out, CV_MAT_DEPTH(type));
    return out;
}

class RenderRoundTrip : public ::testing::TestWithParam<int> {};

TEST_P(RenderRoundTrip, RenderOfSampleReproducesTheImageInsideTheMesh)
{
    const int type = GetParam();
    const Face f = referenceFace();
    const PiecewiseAffineWarp warp(f.frame.shape, f.tri, f.frame.size);
    Eigen::Matrix2d a;
    a << 1.1 * std::cos(-0.2), -1.1 * std::sin(-0.2), 1.1 * std::sin(-0.2), 1.1 * std::cos(-0.2);
    // A mildly non-rigid target too: the jaw points pulled down.
    Shape2d target = affine(f.frame.shape, a, Eigen::Vector2d(90.0, 60.0));
    for (int i = 5; i <= 11; ++i) target(i, 1) += 6.0;
    const cv::Mat img = smoothImage(cv::Size(360, 320), type);
    const cv::Mat patch = warp.sample(img, target);
    cv::Mat out(img.size(), type, cv::Scalar::all(7));
    warp.render(patch, target, out);

    // Target-mesh mask, and its outside (shrunk by a pixel for edge centres).
    cv::Mat inside = cv::Mat::zeros(img.size(), CV_8UC1);
    for (const Triangle& t : f.tri) {
        std::vector<cv::Point> poly;
        for (int k : t) poly.emplace_back(cvRound(target(k, 0) * 16), cvRound(target(k, 1) * 16));
        cv::fillConvexPoly(inside, poly, cv::Scalar(255), cv::LINE_8, 4);
    }
    cv::Mat core, hull;
    cv::erode(inside, core, cv::Mat(), cv::Point(-1, -1), 1);
    cv::dilate(inside, hull, cv::Mat(), cv::Point(-1, -1), 1);

    cv::Mat imgF, outF;
    img.convertTo(imgF, CV_32F);
    out.convertTo(outF, CV_32F);
    double maxErr = 0.0, sumErr = 0.0;
    int n = 0, untouched = 0, outside = 0;
    const int cn = img.channels();
    for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x) {
            const float* o = outF.ptr<float>(y) + x * cn;
            const float* i = imgF.ptr<float>(y) + x * cn;
            if (core.at<uchar>(y, x)) {
                for (int c = 0; c < cn; ++c) {
                    const double e = std::abs(o[c] - i[c]);
                    maxErr = std::max(maxErr, e);
                    sumErr += e;
                    ++n;
                }
            } else if (!hull.at<uchar>(y, x)) {
                ++outside;
                for (int c = 0; c < cn; ++c) untouched += o[c] == 7.0f;
            }
        }
    ASSERT_GT(n, 10000);
    EXPECT_EQ(untouched, outside * cn) << "render wrote outside the target mesh";
    // Two bilinear resamplings of a texture with ~60 px wavelength, values 0..255.
    EXPECT_LT(sumErr / n, 0.6);
    EXPECT_LT(maxErr, 5.0);  // worst pixels sit on the mesh border
    std::printf("render(sample) type %s: mean |err| %.3f, max %.3f\n", cv::typeToString(type).c_str(), sumErr / n,
                maxErr);
}

INSTANTIATE_TEST_SUITE_P(Types, RenderRoundTrip, ::testing::Values(CV_8UC1, CV_8UC3, CV_32FC1, CV_32FC3));

TEST(PiecewiseAffine, GatherScatterRoundTripAndErrors)
{
    const Face f = referenceFace();
    const PiecewiseAffineWarp warp(f.frame.shape, f.tri, f.frame.size);
    const cv::Mat img = smoothImage(f.frame.size, CV_8UC3);
    const cv::Mat patch = warp.sample(img, f.frame.shape);
    const Eigen::VectorXf v = warp.gather(patch);
    ASSERT_EQ(v.size(), 3 * warp.pixelCount());
    const cv::Mat back = warp.scatter(v, CV_8UC3);
    EXPECT_EQ(cv::norm(back, patch, cv::NORM_INF), 0.0);
    EXPECT_THROW(warp.scatter(v.head(10), CV_8UC3), InvalidArgument);
    EXPECT_THROW(warp.sample(cv::Mat(10, 10, CV_16UC1), f.frame.shape), InvalidArgument);
    EXPECT_THROW(warp.sample(img, f.frame.shape.topRows(10)), InvalidArgument);
    cv::Mat wrongType(100, 100, CV_32FC3);
    EXPECT_THROW(warp.render(patch, f.frame.shape, wrongType), InvalidArgument);
}

}  // namespace
}  // namespace hf::shape
