// Tests for lib/texture: YIQ conversion, photometric normalisation, node
// layouts and virtual forehead points. Synthetic data with fixed seeds.
#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/texture/forehead.hpp"
#include "hierface/texture/layout.hpp"
#include "hierface/texture/photometric.hpp"
#include "hierface/texture/yiq.hpp"

#include "test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace hf::texture {
namespace {

// ---------------------------------------------------------------- YIQ

TEST(Yiq, WhiteAndBlack)
{
    const Eigen::Vector3d w = rgbToYiq(Eigen::Vector3d(255, 255, 255));
    EXPECT_NEAR(w(0), 255.0, 1e-9);
    EXPECT_NEAR(w(1), 0.0, 1e-9);
    EXPECT_NEAR(w(2), 0.0, 1e-9);
    EXPECT_NEAR(rgbToYiq(Eigen::Vector3d::Zero()).norm(), 0.0, 1e-12);
}

TEST(Yiq, PrimariesFollowTheNtscMatrix)
{
    const Eigen::Vector3d red = rgbToYiq(Eigen::Vector3d(255, 0, 0));
    EXPECT_NEAR(red(0), 0.299 * 255, 1e-9);
    EXPECT_NEAR(red(1), 0.596 * 255, 1e-9);
    EXPECT_NEAR(red(2), 0.211 * 255, 1e-9);
    const Eigen::Vector3d blue = rgbToYiq(Eigen::Vector3d(0, 0, 255));
    EXPECT_NEAR(blue(0), 0.114 * 255, 1e-9);
    EXPECT_NEAR(blue(1), -0.322 * 255, 1e-9);
    EXPECT_NEAR(blue(2), 0.312 * 255, 1e-9);
}

TEST(Yiq, InverseIsTheExactMatrixInverse)
{
    const Eigen::Matrix3d p = yiqToRgbMatrix() * rgbToYiqMatrix();
    EXPECT_LT((p - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
    const Eigen::Vector3d c(12.5, 200.0, 77.25);
    EXPECT_LT((yiqToRgb(rgbToYiq(c)) - c).norm(), 1e-12);
}

TEST(Yiq, MatUsesBgrChannelOrder)
{
    cv::Mat bgr(1, 1, CV_8UC3, cv::Scalar(10, 20, 250));  // B, G, R
    cv::Mat yiq;
    bgrToYiq(bgr, yiq);
    ASSERT_EQ(yiq.type(), CV_32FC3);
    const Eigen::Vector3d want = rgbToYiq(Eigen::Vector3d(250, 20, 10));
    const cv::Vec3f got = yiq.at<cv::Vec3f>(0, 0);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want(c), 1e-3) << "channel " << c;
}

// Every one of the 2^24 8-bit colours survives BGR → YIQ (float) → BGR.
TEST(Yiq, EveryEightBitColourRoundTrips)
{
    cv::Mat bgr(256, 256, CV_8UC3), yiq, back;
    long mismatches = 0;
    double maxErr = 0.0;
    for (int r = 0; r < 256; ++r) {
        for (int g = 0; g < 256; ++g)
            for (int b = 0; b < 256; ++b) bgr.at<cv::Vec3b>(g, b) = cv::Vec3b(b, g, r);
        bgrToYiq(bgr, yiq);
        yiqToBgr(yiq, back);
        cv::Mat diff;
        cv::absdiff(bgr, back, diff);
        double m = 0.0;
        cv::minMaxLoc(diff.reshape(1), nullptr, &m);
        maxErr = std::max(maxErr, m);
        mismatches += cv::countNonZero(diff.reshape(1));
    }
    EXPECT_LE(maxErr, 0.5);
    EXPECT_EQ(mismatches, 0);
}

TEST(Yiq, OutOfGamutIsClampedAndBadTypesRejected)
{
    cv::Mat yiq(1, 2, CV_32FC3), bgr;
    yiq.at<cv::Vec3f>(0, 0) = cv::Vec3f(300.f, 0.f, 0.f);
    yiq.at<cv::Vec3f>(0, 1) = cv::Vec3f(-20.f, 0.f, 0.f);
    yiqToBgr(yiq, bgr);
    EXPECT_EQ(bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));
    EXPECT_EQ(bgr.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 0, 0));
    cv::Mat grey(2, 2, CV_8UC1, cv::Scalar(0)), out;
    EXPECT_THROW(bgrToYiq(grey, out), InvalidArgument);
    EXPECT_THROW(yiqToBgr(grey, out), InvalidArgument);
}

// ---------------------------------------------------------- photometric

struct PhotometricSet {
    Eigen::MatrixXf g;
    Eigen::VectorXd a, b;
    Eigen::VectorXd base;
};

// g_i = a_i (base + noise_i) + b_i with a zero-mean base.
PhotometricSet makeSet(int n, int count, double noiseSd, unsigned seed)
{
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> pix(0.0, 40.0), noise(0.0, noiseSd);
    std::uniform_real_distribution<double> ua(0.5, 2.0), ub(50.0, 150.0);
    PhotometricSet s;
    s.base.resize(n);
    for (int k = 0; k < n; ++k) s.base(k) = pix(rng);
    s.base.array() -= s.base.mean();
    s.g.resize(n, count);
    s.a.resize(count);
    s.b.resize(count);
    for (int i = 0; i < count; ++i) {
        s.a(i) = ua(rng);
        s.b(i) = ub(rng);
        for (int k = 0; k < n; ++k) s.g(k, i) = static_cast<float>(s.a(i) * (s.base(k) + noise(rng)) + s.b(i));
    }
    return s;
}

TEST(Photometric, RecoversScaleAndOffset)
{
    const PhotometricSet s = makeSet(400, 30, 1.0, 7);
    const PhotometricFit fit = fitPhotometric(s.g);
    ASSERT_EQ(fit.alpha.size(), 30);
    EXPECT_NEAR(fit.mean.sum(), 0.0, 1e-9);
    EXPECT_NEAR(fit.mean.norm(), 1.0, 1e-12);
    EXPECT_GT(fit.mean.dot(s.base.normalized()), 0.999);
    const Eigen::ArrayXd ratio = fit.alpha.array() / s.a.array();
    EXPECT_LT((ratio.maxCoeff() - ratio.minCoeff()) / ratio.mean(), 0.01);
    EXPECT_NEAR(ratio.mean(), s.base.norm(), 0.01 * s.base.norm());
    EXPECT_LT((fit.beta - s.b).cwiseAbs().maxCoeff(), 0.5);
    EXPECT_GE(fit.iterations, 2);
    EXPECT_LE(fit.iterations, 10);
}

// ḡ is a fixed point: the zero-mean, unit-length mean of the normalised
// samples, and every normalised sample has unit projection on it.
TEST(Photometric, MeanIsFixedPointOfNormalisedSamples)
{
    const PhotometricSet s = makeSet(300, 25, 8.0, 11);
    const PhotometricFit fit = fitPhotometric(s.g);
    Eigen::MatrixXf norm = s.g;
    applyPhotometric(fit, norm);
    Eigen::VectorXd m = norm.cast<double>().rowwise().mean();
    m.array() -= m.mean();
    m.normalize();
    EXPECT_LT((m - fit.mean).norm(), 1e-5);
    for (int i = 0; i < norm.cols(); ++i) {
        EXPECT_NEAR(norm.col(i).cast<double>().dot(fit.mean), 1.0, 1e-5) << "sample " << i;
        EXPECT_NEAR(norm.col(i).cast<double>().mean(), 0.0, 1e-6) << "sample " << i;
    }
}

TEST(Photometric, SampleRoundTripAndInvariance)
{
    const PhotometricSet s = makeSet(200, 10, 2.0, 3);
    const PhotometricFit fit = fitPhotometric(s.g);
    const Eigen::VectorXd g = s.g.col(4).cast<double>();
    const NormalisedSample n = normaliseSample(g, fit.mean);
    EXPECT_NEAR(n.alpha, fit.alpha(4), 1e-6 * fit.alpha(4));
    EXPECT_NEAR(n.beta, fit.beta(4), 1e-9);
    EXPECT_LT((denormaliseSample(n.g, n.alpha, n.beta) - g).cwiseAbs().maxCoeff(), 1e-10);
    // Brightness and contrast changes do not change the normalised texture.
    const NormalisedSample n2 = normaliseSample((3.0 * g.array() + 7.0).matrix(), fit.mean);
    EXPECT_LT((n2.g - n.g).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(n2.alpha, 3.0 * n.alpha, 1e-9 * n.alpha);
    EXPECT_NEAR(n2.beta, 3.0 * n.beta + 7.0, 1e-9);
}

TEST(Photometric, BadInputIsRejected)
{
    EXPECT_THROW(fitPhotometric(Eigen::MatrixXf::Constant(50, 4, 9.f)), DataError);
    EXPECT_THROW(fitPhotometric(Eigen::MatrixXf(1, 4)), InvalidArgument);
    PhotometricSet s = makeSet(100, 3, 1.0, 5);
    s.g.col(1) = (200.f - s.g.col(0).array()).matrix();  // a negative of sample 0
    try {
        fitPhotometric(s.g);
        FAIL() << "an inverted sample was accepted";
    } catch (const DataError& e) {
        EXPECT_NE(std::string(e.what()).find("sample 1"), std::string::npos) << e.what();
    }
    const PhotometricFit fit = fitPhotometric(makeSet(100, 3, 1.0, 5).g);
    EXPECT_THROW(normaliseSample(Eigen::VectorXd::Zero(99), fit.mean), InvalidArgument);
    EXPECT_THROW(normaliseSample(-fit.mean, fit.mean), DataError);
    Eigen::MatrixXf wrong(100, 2);
    EXPECT_THROW(applyPhotometric(fit, wrong), InvalidArgument);
}

// --------------------------------------------------------------- layouts

std::vector<int> range(int a, int b)
{
    std::vector<int> v;
    for (int i = a; i <= b; ++i) v.push_back(i);
    return v;
}

std::vector<int> cat(std::vector<std::vector<int>> parts)
{
    std::vector<int> v;
    for (auto& p : parts) v.insert(v.end(), p.begin(), p.end());
    return v;
}

TEST(Layout, Model1MatchesMethod)
{
    const Layout l = builtinLayout("model1");
    ASSERT_EQ(l.nodes.size(), 7u);
    EXPECT_EQ(l.root().name, "face");
    EXPECT_EQ(l.root().parent, -1);
    EXPECT_TRUE(l.root().virtualForehead);
    EXPECT_EQ(l.root().points, range(0, 67));
    struct Want {
        const char* name;
        const char* parent;
        std::vector<int> points, anchors;
    };
    const std::vector<Want> want = {
        {"brow_l", "face", cat({range(17, 21), range(36, 41), {0, 1, 27}}), {0, 1, 27}},
        {"eye_l", "brow_l", range(36, 41), {}},
        {"brow_r", "face", cat({range(22, 26), range(42, 47), {15, 16, 27}}), {15, 16, 27}},
        {"eye_r", "brow_r", range(42, 47), {}},
        {"lower_face", "face", cat({range(2, 14), range(30, 35), range(48, 67)}), {30}},
        {"mouth", "lower_face", range(48, 67), {}},
    };
    for (const Want& w : want) {
        SCOPED_TRACE(w.name);
        const LayoutNode& n = l.node(w.name);
        ASSERT_GE(n.parent, 0);
        EXPECT_EQ(l.nodes[n.parent].name, w.parent);
        EXPECT_EQ(n.points, w.points);
        EXPECT_EQ(n.anchors, w.anchors);
        EXPECT_FALSE(n.virtualForehead);
    }
    // Parents come before children, and children lists agree with parents.
    for (std::size_t i = 0; i < l.nodes.size(); ++i) {
        EXPECT_LT(l.nodes[i].parent, static_cast<int>(i));
        for (int c : l.nodes[i].children) EXPECT_EQ(l.nodes[c].parent, static_cast<int>(i));
    }
    EXPECT_EQ(l.root().children.size(), 3u);
    EXPECT_EQ(l.find("nose"), -1);
    EXPECT_THROW(l.node("nose"), InvalidArgument);
}

TEST(Layout, Model2MatchesMethod)
{
    const Layout l = resolveLayout("model2");
    ASSERT_EQ(l.nodes.size(), 2u);
    EXPECT_EQ(l.root().name, "face");
    EXPECT_TRUE(l.root().virtualForehead);
    const LayoutNode& m = l.node("mouth");
    EXPECT_EQ(l.nodes[m.parent].name, "face");
    EXPECT_EQ(m.points, cat({range(48, 67), range(31, 35), range(4, 12)}));
    EXPECT_THROW(builtinLayout("model3"), InvalidArgument);
}

TEST(Layout, BuiltinsAreTheDataFiles)
{
    const char* root = std::getenv("HIERFACE_SOURCE_ROOT");
    ASSERT_NE(root, nullptr) << "HIERFACE_SOURCE_ROOT is set by the test environment";
    for (const char* name : {"model1", "model2"}) {
        const std::string path = std::string(root) + "/data/layouts/" + name + ".layout";
        EXPECT_EQ(builtinLayoutText(name), readTextFile(path)) << path;
        const Layout fromFile = resolveLayout(path);
        EXPECT_EQ(fromFile.source, path);
        EXPECT_EQ(fromFile.nodes.size(), builtinLayout(name).nodes.size());
    }
    EXPECT_THROW(loadLayout(test::scratchDir("layout-missing") + "/none.layout"), IoError);
}

TEST(Layout, ParentsMayFollowChildren)
{
    const Layout l = parseLayout("hierface-layout 1\n"
                                 "node eye\n parent face\n points 36-41\nend\n"
                                 "node face  # the root\n points 0-67\nend\n",
                                 "t");
    ASSERT_EQ(l.nodes.size(), 2u);
    EXPECT_EQ(l.nodes[0].name, "face");
    EXPECT_EQ(l.nodes[1].parent, 0);
    EXPECT_EQ(l.nodes[1].line, 2);
}

struct BadLayout {
    const char* what;
    const char* text;
    int line;
    const char* message;  // a fragment the error must contain
};

class LayoutErrors : public ::testing::TestWithParam<BadLayout> {};

TEST_P(LayoutErrors, NameFileAndLine)
{
    const BadLayout& c = GetParam();
    try {
        parseLayout(c.text, "bad.layout");
        FAIL() << c.what << " was accepted";
    } catch (const FormatError& e) {
        const std::string msg = e.what();
        const std::string prefix = "bad.layout:" + std::to_string(c.line) + ": ";
        EXPECT_EQ(msg.rfind(prefix, 0), 0u) << msg;
        EXPECT_NE(msg.find(c.message), std::string::npos) << msg;
    }
}

#define H "hierface-layout 1\n"
#define ROOT "node face\n points 0-67\nend\n"  // lines 2-4 after H
const BadLayout kBad[] = {
    {"missing header", "node face\n points 0-67\nend\n", 1, "not a hierface layout"},
    {"empty file", "# nothing\n", 1, "empty file"},
    {"future version", "hierface-layout 2\n" ROOT, 1, "version 2"},
    {"unknown parent", H ROOT "node eye\n parent head\n points 36-41\nend\n", 6, "parent 'head'"},
    {"cycle", H ROOT "node a\n parent b\n points 1\nend\nnode b\n parent a\n points 1\nend\n", 6,
     "form a cycle"},
    {"self parent", H ROOT "node a\n parent a\n points 1\nend\n", 6, "its own parent"},
    {"duplicate node", H ROOT "node face\n points 1\nend\n", 5, "already defined on line 2"},
    {"index too large", H "node face\n points 0-68\nend\n", 3, "outside the iBUG-68"},
    {"not an index", H "node face\n points 0-x\nend\n", 3, "'x' is not a point index"},
    {"backwards range", H "node face\n points 21-17\nend\n", 3, "runs backwards"},
    {"repeated point", H "node face\n points 0-10 5\nend\n", 3, "listed twice"},
    {"child not in parent", H "node face\n points 0-40\nend\nnode m\n parent face\n points 39-42\nend\n", 7,
     "point 41 of node 'm' is not in its parent 'face'"},
    {"anchor not in points", H "node face\n points 0-67\nend\nnode e\n parent face\n points 36-41\n anchors 27\nend\n",
     8, "anchor 27"},
    {"two roots", H ROOT "node other\n points 1\nend\n", 5, "already the root"},
    {"unclosed node", H "node face\n points 0-67\nnode m\n", 4, "not closed"},
    {"unclosed at end", H ROOT "node m\n parent face\n points 1\n", 5, "not closed"},
    {"directive outside node", H ROOT "points 3\n", 5, "outside a node"},
    {"unknown directive", H "node face\n points 0-67\n colour red\nend\n", 4, "unknown directive 'colour'"},
    {"no points", H "node face\nend\n", 2, "no 'points'"},
    {"forehead on a child", H ROOT "node m\n parent face\n points 1\n virtual_forehead yes\nend\n", 8,
     "only the root"},
    {"bad forehead value", H "node face\n points 0-67\n virtual_forehead maybe\nend\n", 4, "'yes' or 'no'"},
    {"bad node name", H "node my-node\n points 1\nend\n", 2, "needs one name"},
};
#undef ROOT
#undef H

INSTANTIATE_TEST_SUITE_P(All, LayoutErrors, ::testing::ValuesIn(kBad),
                         [](const ::testing::TestParamInfo<BadLayout>& info) {
                             std::string n = info.param.what;
                             for (char& ch : n)
                                 if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                             return n;
                         });

// ------------------------------------------------------- virtual forehead

Landmarks uprightFace()
{
    Landmarks p;
    for (int i = 0; i < kNumLandmarks; ++i) p.row(i) << 40.0 + i, 120.0;  // filler below the eyes
    const double browL[5] = {10, 15, 20, 25, 30}, eyeL[6] = {14, 18, 22, 26, 22, 18};
    const double browR[5] = {60, 65, 70, 75, 80}, eyeR[6] = {64, 68, 72, 76, 72, 68};
    for (int k = 0; k < 5; ++k) {
        p.row(17 + k) << browL[k], 50.0;
        p.row(22 + k) << browR[k], 40.0;
    }
    for (int k = 0; k < 6; ++k) {
        p.row(36 + k) << eyeL[k], 70.0;
        p.row(42 + k) << eyeR[k], 70.0;
    }
    return p;
}

TEST(Forehead, BrowsMoveUpByBrowToEyeDistance)
{
    const Landmarks p = uprightFace();
    const ForeheadPoints f = virtualForehead(p);
    for (int k = 0; k < 5; ++k) {
        EXPECT_NEAR(f(k, 0), p(17 + k, 0), 1e-12);
        EXPECT_NEAR(f(k, 1), 50.0 - 20.0, 1e-12);  // eye_l mean (20, 70), brow_l mean (20, 50)
        EXPECT_NEAR(f(5 + k, 0), p(22 + k, 0), 1e-12);
        EXPECT_NEAR(f(5 + k, 1), 40.0 - 30.0, 1e-12);  // eye_r mean (70, 70), brow_r mean (70, 40)
    }
    const auto ext = withVirtualForehead(p);
    EXPECT_EQ(ext.topRows<kNumLandmarks>(), p);
    EXPECT_EQ(ext.bottomRows<kNumVirtualForehead>(), f);
}

TEST(Forehead, FollowsHeadRotation)
{
    const Landmarks p = uprightFace();
    const double t = 0.5;
    Eigen::Matrix2d r;
    r << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
    const Eigen::RowVector2d shift(13.0, -4.0);
    Landmarks q;
    for (int i = 0; i < kNumLandmarks; ++i) q.row(i) = p.row(i) * r.transpose() + shift;
    const ForeheadPoints fp = virtualForehead(p), fq = virtualForehead(q);
    for (int k = 0; k < kNumVirtualForehead; ++k)
        EXPECT_LT((fq.row(k) - (fp.row(k) * r.transpose() + shift)).norm(), 1e-9) << "point " << k;
}

TEST(Forehead, CoincidentEyeCornersAreRejected)
{
    Landmarks p = uprightFace();
    p.row(45) = p.row(36);
    EXPECT_THROW(virtualForehead(p), DataError);
}

}  // namespace
}  // namespace hf::texture
