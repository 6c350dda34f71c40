// Footage at another size and under other light than the training clips
// (issue 12; docs/method.md §11, §12): a synthetic frame resynthesised from
// its own analysed parameters, as `hierface resynth` does, once at its own
// size and light and once changed. At 2× the face must be fitted with its
// scale and drawn at the size it is pasted at (not drawn at the training size
// and blown up by the paste); under ±15 % brightness and contrast the colour
// match must bring the face to the footage's light.
#include "hierface/core/landmark_playback.hpp"
#include "hierface/eval/face_fit.hpp"
#include "hierface/eval/face_psnr.hpp"
#include "hierface/eval/ssim.hpp"
#include "hierface/render/compositor.hpp"
#include "hierface/render/footage_scale.hpp"
#include "hierface/render/frame_analysis.hpp"
#include "hierface/render/reconstructor.hpp"
#include "hierface/texture/yiq.hpp"

#include "synthetic_frames.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace hf::render {
namespace {

std::shared_ptr<const model::SpeakerModel> model1() { return test::syntheticModel1(); }

struct Resynthesis {
    double psnr = 0, upperSsim = 0;
    ComposeResult fit;
    cv::Size canvas;
};

// One frame analysed at its landmarks and put back, as hierface resynth.
Resynthesis resynthesise(const cv::Mat& footage, const Landmarks& at, const CompositorOptions& co)
{
    Reconstructor recon(model1());
    const double scale = pasteScale(recon.meanFaceShape(), at, co);
    cv::Mat analysed;
    Landmarks points;
    toModelScale(footage, at, scale, analysed, points);
    const shape::Shape2d ext = model::extendedShape(points);
    std::vector<Eigen::VectorXd> c(recon.model().nodes.size());
    for (size_t n = 0; n < c.size(); ++n)
        if (recon.model().nodes[n].animated) c[n] = recon.model().nodes[n].analyse(analysed, ext).c;
    recon.setRenderScale(scale);
    FaceRender face;
    recon.render(c, face);
    Compositor compositor(co);
    cv::Mat out, alpha, mask;
    Resynthesis r;
    r.fit = compositor.compose(footage, at, face.rgba, face.shape, out);
    r.canvas = face.rgba.size();
    eval::replacedFaceMask(face.rgba, r.fit, footage.size(), alpha, mask);
    r.psnr = eval::maskedPsnr(footage, out, mask);
    r.upperSsim = eval::ssim(footage, out, eval::upperFaceBox(at, footage.size()));
    return r;
}

struct Frame {
    cv::Mat bgr;
    Landmarks points;
};

Frame syntheticFrame(int clip, int k)
{
    const auto& corpus = test::syntheticCorpus();
    const auto& c = corpus.clips[static_cast<size_t>(clip)];
    Frame f;
    corpus.speaker->renderFrame(c, k, f.bgr);
    f.points = c.frames[static_cast<size_t>(k)].landmarks;
    return f;
}

TEST(Footage, TwiceTheSizeKeepsTheFace)
{
    const Frame f = syntheticFrame(1, 40);
    CompositorOptions co;
    const Resynthesis native = resynthesise(f.bgr, f.points, co);
    cv::Mat big;
    cv::resize(f.bgr, big, f.bgr.size() * 2, 0, 0, cv::INTER_CUBIC);
    const Landmarks bigPoints = rescaleLandmarks(f.points, f.bgr.cols, f.bgr.rows, big.cols, big.rows);
    const Resynthesis twice = resynthesise(big, bigPoints, co);

    EXPECT_GT(native.psnr, 25.0);
    EXPECT_GE(twice.psnr, native.psnr - 2.0) << "native " << native.psnr;
    EXPECT_GE(twice.upperSsim, 0.9);
    // Drawn at the size it is pasted at: the paste itself is about 1:1 and
    // the canvas twice the native one.
    EXPECT_NEAR(twice.fit.transform.scale, 1.0, 0.03);
    EXPECT_NEAR(double(twice.canvas.width) / native.canvas.width, 2.0 * native.fit.transform.scale, 0.05);

    // The thesis's rigid fit at the training size misses the face badly:
    // what this test guards against.
    CompositorOptions rigid;
    rigid.scaleFit = false;
    EXPECT_LT(resynthesise(big, bigPoints, rigid).psnr, twice.psnr - 5.0);
}

TEST(Footage, ThreeQuartersSizeKeepsTheFace)
{
    const Frame f = syntheticFrame(2, 30);
    const Resynthesis native = resynthesise(f.bgr, f.points, {});
    cv::Mat small;
    cv::resize(f.bgr, small, cv::Size(f.bgr.cols * 3 / 4, f.bgr.rows * 3 / 4), 0, 0, cv::INTER_AREA);
    const Resynthesis r =
        resynthesise(small, rescaleLandmarks(f.points, f.bgr.cols, f.bgr.rows, small.cols, small.rows), {});
    EXPECT_GE(r.psnr, native.psnr - 2.0) << "native " << native.psnr;
    EXPECT_GE(r.upperSsim, 0.9);
    EXPECT_NEAR(r.fit.transform.scale, 1.0, 0.03);
}

// A global brightness/contrast change of the luminance, chroma kept (what
// ffmpeg eq and videobalance do): Y' = 128 + gain (Y − 128) + shift.
cv::Mat relit(const cv::Mat& bgr, double gain, double shift)
{
    cv::Mat yiq, out;
    texture::bgrToYiq(bgr, yiq);
    for (int y = 0; y < yiq.rows; ++y)
        for (int x = 0; x < yiq.cols; ++x) {
            float& v = yiq.at<cv::Vec3f>(y, x)[0];
            v = float(128.0 + gain * (v - 128.0) + shift);
        }
    texture::yiqToBgr(yiq, out);
    return out;
}

class FootageLight : public ::testing::TestWithParam<std::pair<double, double>> {};

TEST_P(FootageLight, ColourMatchFollowsTheFootage)
{
    const auto [gain, shift] = GetParam();
    const Frame f = syntheticFrame(1, 20);
    CompositorOptions co;
    co.matchColour = true;
    const Resynthesis native = resynthesise(f.bgr, f.points, co);
    const cv::Mat lit = relit(f.bgr, gain, shift);
    const Resynthesis matched = resynthesise(lit, f.points, co);
    EXPECT_GE(matched.psnr, native.psnr - 2.0) << "native " << native.psnr;
    EXPECT_NEAR(matched.fit.colourGain / native.fit.colourGain, gain, 0.06);
    // Without the match the face keeps the training light: clearly worse.
    co.matchColour = false;
    EXPECT_LT(resynthesise(lit, f.points, co).psnr, matched.psnr - 3.0);
}

INSTANTIATE_TEST_SUITE_P(PlusMinus15Percent, FootageLight,
                         ::testing::Values(std::make_pair(1.15, 20.0), std::make_pair(0.85, -20.0),
                                           std::make_pair(1.0, 38.0), std::make_pair(1.0, -38.0)));

// Bright skin under more contrast clips at 255 (a third of a GRID face at
// +0.08 brightness, ×1.15 contrast): the match must fit the skin that kept
// its values, not pull its gain down to the clipped ones, and the face must
// come out as close to the footage as under unclipped light.
TEST(FootageClippedLight, ClippedSkinDoesNotBiasTheMatch)
{
    const Frame f = syntheticFrame(1, 20);
    CompositorOptions co;
    co.matchColour = true;
    const Resynthesis native = resynthesise(f.bgr, f.points, co);
    // Strong enough that a good part of the face clips.
    const double gain = 1.3, shift = 55.0;
    const cv::Mat lit = relit(f.bgr, gain, shift);
    cv::Mat face = cv::Mat::zeros(lit.size(), CV_8UC1);
    std::vector<cv::Point> hull;
    for (int p = 0; p < kNumLandmarks; ++p) hull.emplace_back(int(f.points(p, 0)), int(f.points(p, 1)));
    cv::convexHull(std::vector<cv::Point>(hull), hull);
    cv::fillConvexPoly(face, hull, 255);
    cv::Mat maxChannel;
    cv::Mat channels[3];
    cv::split(lit, channels);
    cv::max(channels[0], channels[1], maxChannel);
    cv::max(maxChannel, channels[2], maxChannel);
    const double clippedShare = double(cv::countNonZero((maxChannel >= 251) & face)) / cv::countNonZero(face);
    ASSERT_GT(clippedShare, 0.15) << "the test needs clipped skin";
    const Resynthesis matched = resynthesise(lit, f.points, co);
    std::printf("clipped share %.2f: fitted gain %.3f of %.2f, face PSNR %.2f dB (native %.2f)\n", clippedShare,
                matched.fit.colourGain / native.fit.colourGain, gain, matched.psnr, native.psnr);
    EXPECT_NEAR(matched.fit.colourGain / native.fit.colourGain, gain, 0.06);
    EXPECT_GE(matched.psnr, native.psnr - 2.0) << "native " << native.psnr << ", clipped share " << clippedShare;
}

// hierface resynth's pass 1: every node's c at the model's scale, the
// colours chosen for them; the mean face keeps c empty, "own" light takes
// the frame's α, β.
TEST(FrameAnalysis, EveryNodesParametersAndTheirColours)
{
    const Frame f = syntheticFrame(0, 20);
    cv::Mat big;
    cv::resize(f.bgr, big, f.bgr.size() * 2, 0, 0, cv::INTER_CUBIC);
    const Landmarks at = rescaleLandmarks(f.points, f.bgr.cols, f.bgr.rows, big.cols, big.rows);
    Reconstructor recon(model1());
    const double scale = pasteScale(recon.meanFaceShape(), at, {});
    ASSERT_NEAR(scale, 2.0, 0.2);

    cv::Mat analysed;
    Landmarks points;
    toModelScale(big, at, scale, analysed, points);
    const shape::Shape2d ext = model::extendedShape(points);
    const auto& nodes = recon.model().nodes;
    std::vector<Eigen::VectorXd> c;
    std::vector<model::NodeAnalysis> direct;
    for (const auto& n : nodes) {
        direct.push_back(n.analyse(analysed, ext, recon.model().sampling));
        c.push_back(direct.back().c);
    }
    Reconstructor reference(model1());
    const std::vector<NodeColour> colours = reference.chooseColours(c);

    const FrameAnalysis a = analyseFrame(recon, big, at, scale);
    ASSERT_EQ(a.c.size(), nodes.size());
    ASSERT_EQ(a.colours.size(), nodes.size());
    for (size_t k = 0; k < nodes.size(); ++k) {
        EXPECT_EQ(a.c[k], c[k]) << nodes[k].name << ": analysed at the model's scale";
        EXPECT_EQ(a.colours[k].lutRow, colours[k].lutRow) << nodes[k].name;
        EXPECT_EQ(a.colours[k].alpha, colours[k].alpha) << nodes[k].name;
    }

    const FrameAnalysis mean = analyseFrame(recon, big, at, scale, {true, false});
    const std::vector<NodeColour> meanColours = reference.chooseColours(std::vector<Eigen::VectorXd>(nodes.size()));
    for (size_t k = 0; k < nodes.size(); ++k) {
        EXPECT_EQ(mean.c[k].size(), 0) << nodes[k].name;
        EXPECT_EQ(mean.colours[k].lutRow, meanColours[k].lutRow) << nodes[k].name;
    }

    const FrameAnalysis own = analyseFrame(recon, big, at, scale, {false, true});
    for (size_t k = 0; k < nodes.size(); ++k) {
        EXPECT_EQ(own.colours[k].alpha, direct[k].alpha) << nodes[k].name;
        EXPECT_EQ(own.colours[k].beta, direct[k].beta) << nodes[k].name;
        EXPECT_EQ(own.colours[k].lutRow, colours[k].lutRow) << "the LUT row is still chosen";
    }
    EXPECT_NE(own.colours[0].alpha, colours[0].alpha) << "the example must tell the frame's light from the LUT's";
}

}  // namespace
}  // namespace hf::render

namespace hf::eval {
namespace {

// Frames from memory; counts how many were read.
class Frames : public FrameSource {
public:
    std::vector<cv::Mat> frames;
    int read = 0;
    bool next(cv::Mat& bgr, double& pts, bool& corrupted) override
    {
        if (read >= int(frames.size())) return false;
        bgr = frames[size_t(read)];
        pts = 0.04 * read++;
        corrupted = false;
        return true;
    }
};

}  // namespace

// The model's own kind of footage fits it (ratio near 1, far below the
// warning's 4); the same face with its colours inverted does not; frames
// without a face give NaN and are never read beyond the last sampled one.
TEST(FaceFit, TrainingLikeFootageFitsAndInvertedFootageDoesNot)
{
    const auto m = test::syntheticModel1();
    const int mouth = m->find("mouth");
    ASSERT_GE(mouth, 0);
    const model::NodeModel& node = m->nodes[size_t(mouth)];
    Frames own, inverted;
    std::vector<Landmarks> lm;
    for (int k = 0; k < 12; ++k) {
        render::Frame f = render::syntheticFrame(1, 3 * k);
        own.frames.push_back(f.bgr);
        cv::Mat inv;
        cv::bitwise_not(f.bgr, inv);
        inverted.frames.push_back(inv);
        lm.push_back(f.points);
    }
    const double ownRatio = footageFitRatio(node, m->sampling, own, lm, 6);
    const double invRatio = footageFitRatio(node, m->sampling, inverted, lm, 6);
    std::printf("fit ratio: own footage %.2f, inverted %.2f\n", ownRatio, invRatio);
    EXPECT_LT(ownRatio, kBadFitRatio);
    EXPECT_GT(invRatio, kBadFitRatio);
    EXPECT_EQ(own.read, 11);  // samples 0, 2, ..., 10: frame 11 is never decoded
    EXPECT_NEAR(fitResidualRatio(node, m->sampling, own.frames[0], lm[0]), ownRatio, 3 * ownRatio);

    std::vector<Landmarks> none(lm.size());
    for (auto& l : none) l.setConstant(std::numeric_limits<double>::quiet_NaN());
    Frames again;
    again.frames = own.frames;
    EXPECT_TRUE(std::isnan(footageFitRatio(node, m->sampling, again, none)));
    EXPECT_EQ(again.read, 0);
}

}  // namespace hf::eval
