// Tests for lib/render's reconstruction (METHOD.md §11) on a model 1 built
// from synthetic clips: mean render, reconstruction of an analysed frame,
// shape precedence/anchors, the inverse-s.d. filter, bad parameters.
#include "hierface/core/error.hpp"
#include "hierface/render/reconstructor.hpp"
#include "hierface/render/temporal_filter.hpp"
#include "hierface/shape/procrustes.hpp"

#include "synthetic_frames.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace hf::render {
namespace {

std::shared_ptr<const model::SpeakerModel> model1()
{
    static const auto m = [] {
        test::RenderedFrames f(test::syntheticCorpus());
        return std::make_shared<const model::SpeakerModel>(
            model::buildSpeakerModel(test::syntheticCorpus().training, f, test::smallBlockOptions("model1")));
    }();
    return m;
}

std::vector<Eigen::VectorXd> meanParams(const model::SpeakerModel& m)
{
    return std::vector<Eigen::VectorXd>(m.nodes.size());
}

TEST(Reconstruct, MeanFaceHasTheRootMeanShapeAndMask)
{
    Reconstructor r(model1());
    FaceRender out;
    r.render(meanParams(r.model()), out);
    ASSERT_EQ(out.rgba.type(), CV_8UC4);
    EXPECT_EQ(out.rgba.size(), r.canvasSize());
    const model::NodeModel& root = r.model().nodes[0];
    // Alpha covers about the root's mesh (same shape, only shifted).
    std::vector<cv::Mat> ch;
    cv::split(out.rgba, ch);
    const double area = cv::countNonZero(ch[3]);
    EXPECT_NEAR(area, root.pixels(), 0.03 * root.pixels());
    // With every c = 0, the merged shape is the root mean (moved).
    const shape::Shape2d expect = root.pdm.meanShape();
    const Eigen::RowVector2d shift = out.extended.colwise().mean() - expect.colwise().mean();
    EXPECT_LT(((out.extended.rowwise() - shift) - expect).cwiseAbs().maxCoeff(), 1e-9);
    // Skin, not black, in the middle of the face.
    const cv::Vec4b mid = out.rgba.at<cv::Vec4b>(cv::Point(static_cast<int>(out.shape(30, 0)), static_cast<int>(out.shape(30, 1))));
    EXPECT_GT(mid[0] + mid[1] + mid[2], 150);
}

TEST(Reconstruct, AnalysedFrameComesBackCloseToTheOriginal)
{
    Reconstructor r(model1());
    const auto& corpus = test::syntheticCorpus();
    const auto& clip = corpus.clips[1];
    const int k = 40;
    cv::Mat bgr;
    corpus.speaker->renderFrame(clip, k, bgr);
    const shape::Shape2d ext = model::extendedShape(clip.frames[k].landmarks);
    std::vector<Eigen::VectorXd> params(r.model().nodes.size());
    for (size_t n = 0; n < params.size(); ++n)
        if (r.model().nodes[n].animated) params[n] = r.model().nodes[n].analyse(bgr, ext).c;
    FaceRender out;
    r.render(params, out);
    // Shape: the merged shape matches the true landmarks up to a similarity.
    const shape::ProcrustesResult fit = shape::procrustes(out.shape, clip.frames[k].landmarks, false);
    const double shapeRms = std::sqrt(fit.residual / kNumLandmarks);
    EXPECT_LT(shapeRms, 1.5);
    // Texture: the render sampled back into the root's frame vs the frame's own.
    const model::NodeModel& root = r.model().nodes[0];
    cv::Mat bgrOut;
    cv::cvtColor(out.rgba, bgrOut, cv::COLOR_RGBA2BGR);
    const cv::Mat a = root.warp->sample(bgrOut, out.extended), b = root.warp->sample(bgr, ext);
    cv::Mat ga, gb;
    cv::cvtColor(a, ga, cv::COLOR_BGR2GRAY);
    cv::cvtColor(b, gb, cv::COLOR_BGR2GRAY);
    const double rms = cv::norm(ga, gb, cv::NORM_L2, root.warp->mask()) / std::sqrt(double(root.pixels()));
    EXPECT_LT(rms, 15.0);
    // The mean face is clearly further from this frame than its reconstruction... of the mouth at least.
    FaceRender mean;
    r.render(meanParams(r.model()), mean);
    EXPECT_GT(shape::procrustes(mean.shape, clip.frames[k].landmarks, false).residual, fit.residual);
}

TEST(Reconstruct, AnchorsKeepTheMeanAndBrowsWinOverEyes)
{
    Reconstructor r(model1());
    const model::SpeakerModel& m = r.model();
    std::vector<Eigen::VectorXd> params = meanParams(m);
    const int brow = m.find("brow_l");
    params[static_cast<size_t>(brow)] = 3.0 * m.nodes[static_cast<size_t>(brow)].appearance.standardDeviations().cwiseProduct(
        Eigen::VectorXd::Unit(m.nodes[static_cast<size_t>(brow)].appearance.modes(), 0));
    FaceRender moved, mean;
    r.render(params, moved);
    r.render(meanParams(m), mean);
    // Anchors 0, 1, 27 of brow_l do not move; its brow points do.
    for (int a : {0, 1, 27}) EXPECT_LT((moved.shape.row(a) - mean.shape.row(a)).norm(), 1e-9) << a;
    double browMove = 0;
    for (int p = 17; p <= 21; ++p) browMove += (moved.shape.row(p) - mean.shape.row(p)).norm();
    EXPECT_GT(browMove / 5, 0.5);
    // Eye points take the brow's displacement (shape_over_children), so
    // driving only eye_l does not move them while brow_l owns them.
    params = meanParams(m);
    const int eye = m.find("eye_l");
    params[static_cast<size_t>(eye)] = 3.0 * m.nodes[static_cast<size_t>(eye)].appearance.standardDeviations().cwiseProduct(
        Eigen::VectorXd::Unit(m.nodes[static_cast<size_t>(eye)].appearance.modes(), 0));
    FaceRender eyeOnly;
    r.render(params, eyeOnly);
    for (int p = 36; p <= 41; ++p) EXPECT_LT((eyeOnly.shape.row(p) - mean.shape.row(p)).norm(), 1e-9) << p;
}

TEST(Reconstruct, RefusesWrongParameterCounts)
{
    Reconstructor r(model1());
    FaceRender out;
    EXPECT_THROW(r.render({}, out), InvalidArgument);
    std::vector<Eigen::VectorXd> params = meanParams(r.model());
    params[1] = Eigen::VectorXd::Zero(r.model().nodes[1].appearance.modes() + 1);
    EXPECT_THROW(r.render(params, out), InvalidArgument);
}

TEST(TemporalFilter, SmoothsSteadyPartsAndKeepsJumps)
{
    Eigen::MatrixXd x(40, 1);
    for (int t = 0; t < 40; ++t) x(t, 0) = (t < 20 ? 0.0 : 10.0) + ((t % 2) ? 0.2 : -0.2);
    const Eigen::MatrixXd y = inverseSdFilter(x);
    // Flicker in the steady parts shrinks...
    double before = 0, after = 0;
    for (int t = 2; t < 17; ++t) {
        before += std::abs(x(t, 0) - x(t - 1, 0));
        after += std::abs(y(t, 0) - y(t - 1, 0));
    }
    EXPECT_LT(after, 0.7 * before);
    // ...while the step keeps its size (least smoothing where change is fastest).
    EXPECT_GT(y(21, 0) - y(18, 0), 8.0);
    EXPECT_THROW(inverseSdFilter(Eigen::MatrixXd::Constant(5, 2, std::nan(""))), InvalidArgument);
    EXPECT_EQ(inverseSdFilter(Eigen::MatrixXd::Ones(2, 3)), Eigen::MatrixXd::Ones(2, 3));
}

}  // namespace
}  // namespace hf::render
