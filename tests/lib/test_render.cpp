// lib/render. Suite Compositor: background addition (similarity fit, feather,
// background warp, folds) on drawn frames with exactly known geometry. Suite
// ColourFilter: the inverse-s.d. filter over colour choices.
#include "hierface/core/error.hpp"
#include "hierface/render/colour_filter.hpp"
#include "hierface/render/compositor.hpp"
#include "hierface/render/footage_scale.hpp"
#include "hierface/render/temporal_filter.hpp"
#include "hierface/synthetic/face_model.hpp"
#include "hierface/texture/forehead.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace {

using hf::Landmarks;
using hf::render::ComposeResult;
using hf::render::Compositor;
using hf::render::CompositorOptions;

constexpr double kPi = 3.14159265358979323846;

Landmarks faceShape(double open = 0.0)
{
    hf::synthetic::FaceParams p;
    p.open = open;
    return hf::synthetic::FaceModel().shape(p);
}

// The face mask (landmark hull + virtual forehead) in face-image pixels.
std::vector<cv::Point> maskPolygon(const Landmarks& s)
{
    const auto ext = hf::texture::withVirtualForehead(s);
    std::vector<cv::Point2f> pts;
    for (int i = 0; i < ext.rows(); ++i) pts.emplace_back(float(ext(i, 0)), float(ext(i, 1)));
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    std::vector<cv::Point> out;
    for (const auto& p : hull) out.emplace_back(int(std::lround(p.x)), int(std::lround(p.y)));
    return out;
}

// Linear colour ramps: bilinear sampling reproduces them exactly, so the
// expected composite at any position is known in closed form.
cv::Vec3d pattern(double x, double y) { return {0.5 * x + 20.0, 0.6 * y + 30.0, 0.25 * (x + y) + 10.0}; }

cv::Mat makeFace(const Landmarks& s, cv::Size size = {360, 288})
{
    cv::Mat face(size, CV_8UC4);
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) {
            const cv::Vec3d c = pattern(x, y);
            face.at<cv::Vec4b>(y, x) = cv::Vec4b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                                                 cv::saturate_cast<uchar>(c[2]), 0);
        }
    cv::Mat alpha(size, CV_8UC1, cv::Scalar(0));
    cv::fillConvexPoly(alpha, maskPolygon(s), cv::Scalar(255));
    cv::insertChannel(alpha, face, 3);
    return face;
}

Landmarks transformed(const Landmarks& s, double deg, Eigen::Vector2d t, double scale = 1.0)
{
    hf::shape::Similarity T;
    T.rotation = deg * kPi / 180.0;
    T.translation = t;
    T.scale = scale;
    return T.apply(hf::shape::Shape2d(s));
}

bool insideTouched(const ComposeResult& r, int x, int y) { return r.touched.contains(cv::Point(x, y)); }

TEST(Compositor, FaceLandsWhereTheSimilarityPutsIt)
{
    const Landmarks s = faceShape(0.4);
    const cv::Mat face = makeFace(s);
    const Eigen::Vector2d t(12.0, -7.0);
    const Landmarks bgLm = transformed(s, 5.0, t);
    const cv::Mat bg(288, 360, CV_8UC3, cv::Scalar(60, 70, 80));

    CompositorOptions o;
    o.warpBackground = false;
    Compositor c(o);
    cv::Mat out;
    const ComposeResult r = c.compose(bg, bgLm, face, s, out);

    EXPECT_NEAR(r.transform.rotation, 5.0 * kPi / 180.0, 1e-9);
    EXPECT_NEAR(r.transform.scale, 1.0, 1e-12);
    EXPECT_NEAR((r.transform.translation - t).norm(), 0.0, 1e-7);
    EXPECT_NEAR((r.shape - bgLm).cwiseAbs().maxCoeff(), 0.0, 1e-7);
    ASSERT_EQ(out.size(), bg.size());
    ASSERT_EQ(out.type(), bg.type());

    // Deep inside the transformed mask (beyond the feather): the face's
    // pattern at T⁻¹(p), in BGR order.
    std::vector<cv::Point> poly = maskPolygon(r.shape);
    const hf::shape::Similarity inv = r.transform.inverse();
    int checked = 0, outside = 0;
    for (int y = 0; y < out.rows; ++y)
        for (int x = 0; x < out.cols; ++x) {
            const double d = cv::pointPolygonTest(poly, cv::Point2f(float(x), float(y)), true);
            const cv::Vec3b got = out.at<cv::Vec3b>(y, x);
            if (d > 13.0) {
                const Eigen::Vector2d q = inv.apply(Eigen::Vector2d(x, y));
                const cv::Vec3d want = pattern(q.x(), q.y());
                // The face image stores rounded values; bilinear adds < 1.
                for (int ch = 0; ch < 3; ++ch)
                    ASSERT_NEAR(got[2 - ch], want[ch], 1.6) << "at (" << x << ", " << y << ") channel " << ch;
                ++checked;
            } else if (d < -2.5) {
                ASSERT_EQ(got, bg.at<cv::Vec3b>(y, x)) << "outside the face at (" << x << ", " << y << ")";
                ++outside;
            }
            if (!insideTouched(r, x, y)) {
                ASSERT_EQ(got, bg.at<cv::Vec3b>(y, x)) << "outside touched";
            }
        }
    EXPECT_GT(checked, 10000);
    EXPECT_GT(outside, 40000);
}

// Issue 21: a face fading out before a head turn. Opacity 0 gives the
// background exactly, 1 the full paste, 0.5 their mean (within rounding).
TEST(Compositor, OpacityFadesThePasteIntoTheBackground)
{
    const Landmarks s = faceShape(0.4);
    const cv::Mat face = makeFace(s);
    const Landmarks bgLm = transformed(s, 3.0, Eigen::Vector2d(6.0, 4.0));
    const cv::Mat bg(288, 360, CV_8UC3, cv::Scalar(60, 70, 80));
    cv::Mat full, half, none;
    Compositor(CompositorOptions{}).compose(bg, bgLm, face, s, full);
    Compositor(CompositorOptions{}).compose(bg, bgLm, face, s, half, hf::render::ChannelOrder::bgr(), 0.5);
    Compositor(CompositorOptions{}).compose(bg, bgLm, face, s, none, hf::render::ChannelOrder::bgr(), 0.0);
    EXPECT_EQ(cv::norm(none, bg, cv::NORM_INF), 0.0);
    ASSERT_GT(cv::norm(full, bg, cv::NORM_INF), 20.0);
    cv::Mat mean;
    cv::addWeighted(full, 0.5, bg, 0.5, 0.0, mean);
    EXPECT_LE(cv::norm(half, mean, cv::NORM_INF), 1.0);
}

TEST(Compositor, ScaleFitRecoversZoom)
{
    const Landmarks s = faceShape();
    const Landmarks bgLm = transformed(s, -3.0, {5.0, 4.0}, 1.2);
    const cv::Mat bg(288, 360, CV_8UC3, cv::Scalar(0, 0, 0));
    cv::Mat out;
    CompositorOptions o;
    o.scaleFit = true;
    const ComposeResult zoom = Compositor(o).compose(bg, bgLm, makeFace(s), s, out);
    EXPECT_NEAR(zoom.transform.scale, 1.2, 1e-9);
    EXPECT_NEAR(zoom.transform.rotation, -3.0 * kPi / 180.0, 1e-9);
    o.scaleFit = false;
    const ComposeResult rigid = Compositor(o).compose(bg, bgLm, makeFace(s), s, out);
    EXPECT_DOUBLE_EQ(rigid.transform.scale, 1.0);
}

// One draw size for a stream: the median paste scale of the frames with a
// face times the canvas; footage within 10 % of the model's size, or with
// no face at all, keeps the canvas (0x0), and the scale is clamped.
TEST(StreamFaceSize, MedianPasteScaleOfTheFramesWithAFace)
{
    const Landmarks s = faceShape();
    const cv::Size canvas(100, 80);
    CompositorOptions o;
    o.scaleFit = true;
    Landmarks none;
    none.setConstant(std::numeric_limits<double>::quiet_NaN());
    // scales 1.5, 2, 2.5 and two frames without a face: median 2
    const std::vector<Landmarks> bg{transformed(s, 2.0, {3.0, 1.0}, 2.5), none, transformed(s, 0.0, {0.0, 0.0}, 1.5),
                                    transformed(s, -4.0, {-2.0, 6.0}, 2.0), none};
    double scale = 0;
    EXPECT_EQ(hf::render::streamFaceSize(s, canvas, bg, o, &scale), cv::Size(200, 160));
    EXPECT_NEAR(scale, 2.0, 1e-9);

    EXPECT_EQ(hf::render::streamFaceSize(s, canvas, {transformed(s, 1.0, {0.0, 0.0}, 1.08)}, o, &scale), cv::Size());
    EXPECT_NEAR(scale, 1.08, 1e-9);
    EXPECT_EQ(hf::render::streamFaceSize(s, canvas, {none, none}, o, &scale), cv::Size());
    EXPECT_DOUBLE_EQ(scale, 1.0);
    EXPECT_EQ(hf::render::streamFaceSize(s, canvas, {transformed(s, 0.0, {0.0, 0.0}, 40.0)}, o, &scale),
              cv::Size(1600, 1280));
    EXPECT_DOUBLE_EQ(scale, hf::render::kMaxRenderScale);
    EXPECT_TRUE(hf::render::renderScaleInRange(1.0 / 16));
    EXPECT_FALSE(hf::render::renderScaleInRange(std::numeric_limits<double>::quiet_NaN()));
}

TEST(Compositor, OpenMouthDoesNotTurnTheHead)
{
    // Background mouth closed, face mouth wide open, same head pose: the
    // stable points agree, so the fit must be the identity.
    const Landmarks bgLm = faceShape(0.0);
    const Landmarks s = faceShape(1.0);
    cv::Mat out;
    const cv::Mat bg(288, 360, CV_8UC3, cv::Scalar(0, 0, 0));
    const ComposeResult r = Compositor().compose(bg, bgLm, makeFace(s), s, out);
    EXPECT_NEAR(r.transform.rotation, 0.0, 1e-9);
    EXPECT_NEAR(r.transform.translation.norm(), 0.0, 1e-6);
    // All points including the jaw would pull the head down: the default
    // stable set is what prevents it.
    std::vector<int> all(68);
    for (int i = 0; i < 68; ++i) all[size_t(i)] = i;
    EXPECT_GT(hf::render::fitFaceShape(s, bgLm, all, false).translation.norm(), 0.5);
}

// A white rectangle on black: along a row through the middle of its left
// side the composite is 255 · min(1, (x − left + 1) / feather).
TEST(Compositor, FeatherRampsLinearly)
{
    const Landmarks s = faceShape();
    cv::Mat face(288, 360, CV_8UC4, cv::Scalar(255, 255, 255, 0));
    const cv::Rect box(60, 40, 220, 200);
    face(box).setTo(cv::Scalar(255, 255, 255, 255));
    const cv::Mat bg(288, 360, CV_8UC3, cv::Scalar(0, 0, 0));
    const int row = box.y + box.height / 2;
    for (int feather : {10, 4, 0}) {
        CompositorOptions o;
        o.warpBackground = false;
        o.feather = feather;
        cv::Mat out;
        Compositor(o).compose(bg, s, face, s, out);
        for (int x = box.x - 3; x < box.x + 20; ++x) {
            const double w = x < box.x ? 0.0 : feather == 0 ? 1.0 : std::min(1.0, double(x - box.x + 1) / feather);
            EXPECT_NEAR(out.at<cv::Vec3b>(row, x)[1], 255.0 * w, 0.51) << "feather " << feather << " x " << x;
        }
        // Same ramp from the top edge, inward.
        for (int y = box.y - 2; y < box.y + 15; ++y) {
            const double w = y < box.y ? 0.0 : feather == 0 ? 1.0 : std::min(1.0, double(y - box.y + 1) / feather);
            EXPECT_NEAR(out.at<cv::Vec3b>(y, box.x + box.width / 2)[0], 255.0 * w, 0.51) << "feather " << feather;
        }
    }
}

// Fine detail through a paste off the pixel grid: a face of vertical
// stripes (a sinusoid of 4 px period) moved half a pixel. Reading between
// pixels attenuates it by the interpolator's response at a quarter of the
// sampling rate: bilinear |½ + ½e^{-iπ/2}| = 0.707, Catmull-Rom
// 2·0.7071·(0.5625 + 0.0625) = 0.884. The RMS of a 4 px sinusoid over whole
// periods does not depend on the phase, so the RMS ratio is that response.
TEST(Compositor, CubicPasteKeepsFineDetailBilinearSoftens)
{
    const Landmarks s = faceShape();
    cv::Mat face(288, 360, CV_8UC4, cv::Scalar(0, 0, 0, 0));
    const cv::Rect box(60, 40, 220, 200);
    for (int y = box.y; y < box.y + box.height; ++y)
        for (int x = box.x; x < box.x + box.width; ++x) {
            const uchar g = cv::saturate_cast<uchar>(128.0 + 80.0 * std::sin(kPi / 2.0 * x + 0.3));
            face.at<cv::Vec4b>(y, x) = cv::Vec4b(g, g, g, 255);
        }
    const Landmarks moved = transformed(s, 0.0, {0.5, 0.0});
    const cv::Mat bg(288, 360, CV_8UC3, cv::Scalar(128, 128, 128));
    auto rmsRatio = [&](hf::shape::Interpolation interpolation) {
        CompositorOptions o;
        o.warpBackground = false;
        o.scaleFit = false;
        o.interpolation = interpolation;
        cv::Mat out;
        const ComposeResult r = Compositor(o).compose(bg, moved, face, s, out);
        EXPECT_NEAR(r.transform.translation.x(), 0.5, 1e-9);
        double in = 0.0, got = 0.0;
        int n = 0;
        for (int y = box.y + 20; y < box.y + box.height - 20; ++y)
            for (int x = box.x + 20; x < box.x + 20 + 160; ++x, ++n) {  // 40 whole periods
                in += std::pow(face.at<cv::Vec4b>(y, x)[1] - 128.0, 2);
                got += std::pow(out.at<cv::Vec3b>(y, x)[1] - 128.0, 2);
            }
        return std::sqrt(got / in);
    };
    const double bilinear = rmsRatio(hf::shape::Interpolation::Bilinear);
    const double cubic = rmsRatio(hf::shape::Interpolation::Cubic);
    EXPECT_NEAR(bilinear, 0.707, 0.02);
    EXPECT_NEAR(cubic, 0.884, 0.02);
}

// Brows drawn on the background; the face (fully transparent, so only the
// warp shows) has its brows 6 px lower.
struct BrowScene {
    Landmarks bgLm = faceShape();
    Landmarks faceLm = bgLm;
    cv::Mat bg{288, 360, CV_8UC3, cv::Scalar(150, 170, 200)};
    cv::Mat face{288, 360, CV_8UC4, cv::Scalar(0, 0, 0, 0)};
    explicit BrowScene(double drop)
    {
        for (int side = 0; side < 2; ++side) {
            std::vector<cv::Point> line;
            for (int i = 17 + 5 * side; i < 22 + 5 * side; ++i)
                line.emplace_back(int(std::lround(bgLm(i, 0))), int(std::lround(bgLm(i, 1))));
            cv::polylines(bg, line, false, cv::Scalar(20, 20, 20), 3, cv::LINE_8);
        }
        faceLm.middleRows<10>(17).col(1).array() += drop;
    }
};

TEST(Compositor, WarpMovesBackgroundBrowsWithTheLandmarks)
{
    const BrowScene scene(6.0);
    cv::Mat out;
    Compositor c;
    const ComposeResult r = c.compose(scene.bg, scene.bgLm, scene.face, scene.faceLm, out);
    ASSERT_TRUE(r.warped);
    EXPECT_FALSE(r.folded);
    for (int i : {19, 24}) {
        const int x = int(std::lround(scene.bgLm(i, 0))), y = int(std::lround(scene.bgLm(i, 1)));
        ASSERT_LT(scene.bg.at<cv::Vec3b>(y, x)[0], 40);  // the drawn brow
        EXPECT_GT(out.at<cv::Vec3b>(y - 1, x)[0], 100) << "old brow position " << i << " still dark";
        EXPECT_LT(out.at<cv::Vec3b>(y + 6, x)[0], 60) << "brow " << i << " did not move down";
    }
    // Far from the face nothing moves.
    EXPECT_EQ(out.at<cv::Vec3b>(5, 5), scene.bg.at<cv::Vec3b>(5, 5));
    EXPECT_EQ(out.at<cv::Vec3b>(280, 350), scene.bg.at<cv::Vec3b>(280, 350));

    CompositorOptions o;
    o.warpBackground = false;
    cv::Mat plain;
    const ComposeResult rp = Compositor(o).compose(scene.bg, scene.bgLm, scene.face, scene.faceLm, plain);
    EXPECT_FALSE(rp.warped);
    EXPECT_EQ(cv::norm(plain, scene.bg, cv::NORM_INF), 0.0);
}

TEST(Compositor, WarpIsContinuous)
{
    // A smooth ramp (0.8 grey levels per row) shows seams as jumps: the warp
    // mesh ends at a ring shared by source and target, so there is none at
    // the mask hull or the ring, and the ring's border is left as it was.
    BrowScene scene(10.0);
    for (int y = 0; y < scene.bg.rows; ++y) scene.bg.row(y).setTo(cv::Scalar::all(0.8 * y));
    cv::Mat out;
    const ComposeResult r = Compositor().compose(scene.bg, scene.bgLm, scene.face, scene.faceLm, out);
    ASSERT_TRUE(r.warped);
    cv::Mat g;
    cv::extractChannel(out, g, 0);
    int maxJump = 0;
    for (int y = 1; y < g.rows; ++y)
        for (int x = 0; x < g.cols; ++x) maxJump = std::max(maxJump, std::abs(g.at<uchar>(y, x) - g.at<uchar>(y - 1, x)));
    EXPECT_LE(maxJump, 4);
    EXPECT_GT(cv::norm(out, scene.bg, cv::NORM_INF), 5.0);  // it did warp
    const cv::Rect2d ring = hf::render::warpRing(scene.bgLm, r.shape, CompositorOptions().ringMargin);
    const int x = int(std::ceil(ring.x)) + 1;
    for (int y = std::max(0, int(ring.y) + 2); y < std::min(out.rows, int(ring.y + ring.height) - 2); ++y)
        EXPECT_LE(cv::norm(out.at<cv::Vec3b>(y, x), scene.bg.at<cv::Vec3b>(y, x), cv::NORM_INF), 1.0) << "row " << y;
}

TEST(Compositor, FoldingWarpIsSkippedAndCounted)
{
    const BrowScene folding(45.0);  // brows pushed below the eyes: triangles flip
    Compositor c;
    cv::Mat out;
    const ComposeResult r = c.compose(folding.bg, folding.bgLm, folding.face, folding.faceLm, out);
    EXPECT_TRUE(r.folded);
    EXPECT_FALSE(r.warped);
    EXPECT_EQ(c.foldedFrames(), 1);
    EXPECT_EQ(cv::norm(out, folding.bg, cv::NORM_INF), 0.0);  // transparent face, no warp

    const BrowScene fine(5.0);
    const ComposeResult ok = c.compose(fine.bg, fine.bgLm, fine.face, fine.faceLm, out);
    EXPECT_TRUE(ok.warped);
    EXPECT_EQ(c.foldedFrames(), 1);
    EXPECT_EQ(c.frames(), 2);

    // warpFolds itself: identical shapes never fold, a mirrored one always does.
    const cv::Rect2d ring = hf::render::warpRing(fine.bgLm, fine.bgLm, 0.25);
    const hf::render::WarpShape a = hf::render::warpShape(fine.bgLm, ring);
    hf::render::WarpShape mirrored = a;
    mirrored.col(0) = -mirrored.col(0);
    EXPECT_FALSE(hf::render::warpFolds(a, a, c.warpTriangles()));
    EXPECT_TRUE(hf::render::warpFolds(a, mirrored, c.warpTriangles()));
}

TEST(Compositor, FourChannelBackgroundKeepsItsAlphaAndOrder)
{
    const Landmarks s = faceShape();
    cv::Mat face(288, 360, CV_8UC4, cv::Scalar(200, 10, 30, 0));  // R, G, B
    cv::fillConvexPoly(face, maskPolygon(s), cv::Scalar(200, 10, 30, 255));
    const cv::Mat bg(288, 360, CV_8UC4, cv::Scalar(1, 2, 3, 77));  // RGBA
    cv::Mat out;
    CompositorOptions o;
    o.warpBackground = false;
    Compositor(o).compose(bg, s, face, s, out, hf::render::ChannelOrder::rgb());
    const cv::Vec4b centre = out.at<cv::Vec4b>(int(s(30, 1)), int(s(30, 0)));  // nose tip
    EXPECT_EQ(centre, cv::Vec4b(200, 10, 30, 77));
    // xRGB: colour in bytes 1..3, byte 0 untouched.
    Compositor(o).compose(bg, s, face, s, out, hf::render::ChannelOrder{1, 2, 3});
    EXPECT_EQ(out.at<cv::Vec4b>(int(s(30, 1)), int(s(30, 0))), cv::Vec4b(1, 200, 10, 30));
}

TEST(Compositor, RejectsBadInput)
{
    const Landmarks s = faceShape();
    const cv::Mat bg(288, 360, CV_8UC3, cv::Scalar(0, 0, 0));
    const cv::Mat face = makeFace(s);
    Compositor c;
    cv::Mat out;
    cv::Mat rgb;
    cv::cvtColor(face, rgb, cv::COLOR_RGBA2RGB);
    EXPECT_THROW(c.compose(bg, s, rgb, s, out), hf::InvalidArgument);
    cv::Mat alias = bg;
    EXPECT_THROW(c.compose(bg, s, face, s, alias), hf::InvalidArgument);
    Landmarks bad = s;
    bad(3, 0) = std::nan("");
    EXPECT_THROW(c.compose(bg, bad, face, s, out), hf::InvalidArgument);
    EXPECT_THROW(c.compose(bg, s, face, s, out, hf::render::ChannelOrder{0, 0, 1}), hf::InvalidArgument);
    CompositorOptions o;
    o.feather = -1;
    EXPECT_THROW(Compositor{o}, hf::InvalidArgument);
    o = {};
    o.fitPoints = {3};
    EXPECT_THROW(Compositor{o}, hf::InvalidArgument);
    EXPECT_THROW(Compositor({}, {{0, 1, hf::render::kWarpPoints}}), hf::InvalidArgument);
}

// ---- colour trajectories ---------------------------------------------------

// `frames` colours with 2 I and 1 Q coefficients, random but fixed.
std::vector<hf::render::NodeColour> randomColours(int frames, unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<hf::render::NodeColour> c(static_cast<size_t>(frames));
    for (int r = 0; r < frames; ++r) {
        auto& x = c[size_t(r)];
        x.lutRow = 100 + r;
        x.iCoefficients = Eigen::Vector2f(float(u(rng)), float(5 * u(rng)));
        x.qCoefficients = Eigen::VectorXf::Constant(1, float(u(rng)));
        x.alpha = 40 + u(rng);
        x.beta = 120 + 10 * u(rng);
    }
    return c;
}

TEST(ColourFilter, EachColourParameterIsOneFilteredTrajectory)
{
    const std::vector<hf::render::NodeColour> in = randomColours(9, 4);
    Eigen::MatrixXd t(9, 5);  // columns I0, I1, Q0, alpha, beta
    for (int r = 0; r < 9; ++r) {
        const auto& c = in[size_t(r)];
        t.row(r) << c.iCoefficients[0], c.iCoefficients[1], c.qCoefficients[0], c.alpha, c.beta;
    }
    const Eigen::MatrixXd want = hf::render::inverseSdFilter(t);
    ASSERT_GT((want - t).cwiseAbs().maxCoeff(), 1e-3) << "the filter should change a random trajectory";
    std::vector<hf::render::NodeColour> out = in;
    hf::render::filterColourTrajectory(out);
    for (int r = 0; r < 9; ++r) {
        const auto& c = out[size_t(r)];
        EXPECT_EQ(c.lutRow, 100 + r);  // the chosen row is kept
        EXPECT_FLOAT_EQ(c.iCoefficients[0], float(want(r, 0))) << r;
        EXPECT_FLOAT_EQ(c.iCoefficients[1], float(want(r, 1))) << r;
        EXPECT_FLOAT_EQ(c.qCoefficients[0], float(want(r, 2))) << r;
        EXPECT_DOUBLE_EQ(c.alpha, want(r, 3)) << r;
        EXPECT_DOUBLE_EQ(c.beta, want(r, 4)) << r;
    }
    // Parameters are filtered independently: another beta trajectory leaves I alone.
    std::vector<hf::render::NodeColour> other = in;
    for (auto& c : other) c.beta = 0.0;
    hf::render::filterColourTrajectory(other);
    for (size_t r = 0; r < other.size(); ++r) {
        EXPECT_EQ(other[r].iCoefficients, out[r].iCoefficients);
        EXPECT_EQ(other[r].beta, 0.0);
    }
}

TEST(ColourFilter, ShortTrajectoriesStayAndMixedLengthsAreRefused)
{
    const std::vector<hf::render::NodeColour> in = randomColours(2, 9);
    std::vector<hf::render::NodeColour> out = in;
    hf::render::filterColourTrajectory(out);
    for (size_t r = 0; r < in.size(); ++r) {
        EXPECT_EQ(out[r].iCoefficients, in[r].iCoefficients);
        EXPECT_EQ(out[r].alpha, in[r].alpha);
    }
    std::vector<hf::render::NodeColour> none;
    hf::render::filterColourTrajectory(none);
    EXPECT_TRUE(none.empty());
    std::vector<hf::render::NodeColour> mixed = randomColours(4, 2);
    mixed[2].qCoefficients = Eigen::VectorXf::Zero(3);
    EXPECT_THROW(hf::render::filterColourTrajectory(mixed), hf::InvalidArgument);
}

// A clip's colours are filtered run by run: a frame without a face ends a
// run, so each run comes out as if filtered alone, node by node.
TEST(ColourFilter, RunsOfFramesWithAFaceAreFilteredApart)
{
    using hf::render::NodeColour;
    const std::vector<NodeColour> a0 = randomColours(5, 21), a1 = randomColours(5, 22), b0 = randomColours(4, 23),
                                  b1 = randomColours(4, 24);
    std::vector<std::vector<NodeColour>> frames;
    for (size_t r = 0; r < 5; ++r) frames.push_back({a0[r], a1[r]});
    frames.emplace_back();  // no face
    for (size_t r = 0; r < 4; ++r) frames.push_back({b0[r], b1[r]});
    std::vector<std::vector<NodeColour>> want0 = {a0, a1, b0, b1};
    for (auto& w : want0) hf::render::filterColourTrajectory(w);

    hf::render::filterColourRuns(frames);
    ASSERT_EQ(frames.size(), 10u);
    EXPECT_TRUE(frames[5].empty());
    for (size_t r = 0; r < 5; ++r) {
        EXPECT_EQ(frames[r][0].iCoefficients, want0[0][r].iCoefficients) << r;
        EXPECT_EQ(frames[r][1].beta, want0[1][r].beta) << r;
    }
    for (size_t r = 0; r < 4; ++r) {
        EXPECT_EQ(frames[6 + r][0].qCoefficients, want0[2][r].qCoefficients) << r;
        EXPECT_EQ(frames[6 + r][1].alpha, want0[3][r].alpha) << r;
    }

    std::vector<std::vector<NodeColour>> none(3);
    hf::render::filterColourRuns(none);
    EXPECT_EQ(none.size(), 3u);
    std::vector<std::vector<NodeColour>> uneven = {{a0[0], a1[0]}, {a0[1]}};
    EXPECT_THROW(hf::render::filterColourRuns(uneven), hf::InvalidArgument);
}

}  // namespace
