// Tests for lib/render's reconstruction (docs/method.md §11) on a model 1 built
// from synthetic clips: mean render, reconstruction of an analysed frame,
// shape precedence/anchors, the inverse-s.d. filter, bad parameters, that
// reusing the last frame's work changes nothing, and that the parent
// approximation reduces seams.
#include "hierface/core/error.hpp"
#include "hierface/render/reconstructor.hpp"
#include "hierface/render/temporal_filter.hpp"
#include "hierface/shape/procrustes.hpp"

#include "synthetic_frames.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace hf::render {
namespace {

std::shared_ptr<const model::SpeakerModel> model1() { return test::syntheticModel1(); }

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
        if (r.model().nodes[n].animated) params[n] = r.model().nodes[n].analyse(bgr, ext, r.model().sampling).c;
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

// Parameters of the animated nodes analysed from a synthetic frame.
std::vector<Eigen::VectorXd> analysedParams(const model::SpeakerModel& m, int clip, int frame, cv::Mat* bgrOut = nullptr,
                                            shape::Shape2d* extOut = nullptr)
{
    const auto& corpus = test::syntheticCorpus();
    const auto& c = corpus.clips[static_cast<size_t>(clip)];
    cv::Mat bgr;
    corpus.speaker->renderFrame(c, frame, bgr);
    const shape::Shape2d ext = model::extendedShape(c.frames[static_cast<size_t>(frame)].landmarks);
    std::vector<Eigen::VectorXd> params(m.nodes.size());
    for (size_t n = 0; n < params.size(); ++n)
        if (m.nodes[n].animated) params[n] = m.nodes[n].analyse(bgr, ext, m.sampling).c;
    if (bgrOut) *bgrOut = bgr;
    if (extOut) *extOut = ext;
    return params;
}

// A reconstructor reuses each node's work while its parameters repeat; a
// stale reuse would show as a difference from a fresh reconstructor.
TEST(Reconstruct, ReusingTheLastFrameChangesNothing)
{
    const auto m = model1();
    const auto a = analysedParams(*m, 0, 20), b = analysedParams(*m, 2, 55);
    auto mixed = a;  // mouth from b, the rest from a
    const int mouth = m->find("mouth");
    mixed[static_cast<size_t>(mouth)] = b[static_cast<size_t>(mouth)];
    Reconstructor running(m);
    FaceRender out, fresh;
    const std::vector<Eigen::VectorXd>* sequence[] = {&a, &b, &b, &mixed, &a};
    for (const auto* p : sequence) {
        running.render(*p, out);
        Reconstructor once(m);
        once.render(*p, fresh);
        EXPECT_EQ(cv::norm(out.rgba, fresh.rgba, cv::NORM_INF), 0.0);
        EXPECT_EQ((out.extended - fresh.extended).cwiseAbs().maxCoeff(), 0.0);
    }
    // Same parameters, different (caller-filtered) colours: the texture follows the colours.
    auto colours = running.chooseColours(a);
    running.compose(a, colours, out);
    for (auto& c : colours) c.beta += 20.0;
    FaceRender brighter;
    running.compose(a, colours, brighter);
    std::vector<cv::Mat> c0, c1;
    cv::split(out.rgba, c0);
    cv::split(brighter.rgba, c1);
    EXPECT_GT(cv::mean(c1[1], c1[3])[0], cv::mean(c0[1], c0[3])[0] + 5.0);
}

// Where node k's render lands in the root's shape-free frame (255 there).
cv::Mat childFootprint(const model::SpeakerModel& m, size_t k)
{
    const model::NodeModel& root = m.nodes[0];
    const model::NodeModel& n = m.nodes[k];
    std::vector<int> rows;
    for (int p : n.points)
        rows.push_back(static_cast<int>(std::find(root.points.begin(), root.points.end(), p) - root.points.begin()));
    cv::Mat painted(root.frameSize, CV_8UC1, cv::Scalar(0));
    n.warp->render(cv::Mat(n.frameSize, CV_8UC1, cv::Scalar(255)), model::selectPoints(root.reference, rows), painted);
    return painted;
}

// Seam error: how far the render's gradients are from the true frame's
// along the borders where children are pasted onto their parents, both
// sampled into the root's shape-free frame. Plain merging leaves steps
// there (a child's real lighting next to its parent's mean); the parent
// approximation should bring them closer to the truth.
double seamError(const Reconstructor& r, const FaceRender& render, const cv::Mat& truth, const shape::Shape2d& truthShape)
{
    const model::SpeakerModel& m = r.model();
    const model::NodeModel& root = m.nodes[0];
    cv::Mat band(root.frameSize, CV_8UC1, cv::Scalar(0));
    for (size_t k = 1; k < m.nodes.size(); ++k) {
        const cv::Mat painted = childFootprint(m, k);
        cv::Mat in, out;
        cv::erode(painted, in, cv::Mat());
        cv::dilate(painted, out, cv::Mat());
        band |= out - in;
    }
    cv::Mat inner;
    cv::erode(root.warp->mask(), inner, cv::Mat(), cv::Point(-1, -1), 2);  // not the root's own outline
    band &= inner;
    cv::Mat bgr;
    cv::cvtColor(render.rgba, bgr, cv::COLOR_RGBA2BGR);
    const auto gradients = [&](const cv::Mat& image, const shape::Shape2d& shape, cv::Mat& gx, cv::Mat& gy) {
        cv::Mat grey;
        cv::cvtColor(root.warp->sample(image, shape), grey, cv::COLOR_BGR2GRAY);
        grey.convertTo(grey, CV_32F);
        cv::Sobel(grey, gx, CV_32F, 1, 0);
        cv::Sobel(grey, gy, CV_32F, 0, 1);
    };
    cv::Mat rx, ry, tx, ty;
    gradients(bgr, render.extended, rx, ry);
    gradients(truth, truthShape, tx, ty);
    const cv::Mat err = cv::abs(rx - tx) + cv::abs(ry - ty);
    return cv::mean(err, band)[0];
}

TEST(Reconstruct, ParentApproximationReducesSeams)
{
    const auto m = model1();
    ReconstructOptions plainOptions;
    plainOptions.parentApproximation = false;
    Reconstructor withParent(m), plain(m, plainOptions);
    double sumParent = 0, sumPlain = 0;
    int frames = 0;
    for (int clip = 0; clip < 4; ++clip)
        for (int frame : {12, 40, 63}) {
            cv::Mat truth;
            shape::Shape2d truthShape;
            const auto params = analysedParams(*m, clip, frame, &truth, &truthShape);
            FaceRender a, b;
            withParent.render(params, a);
            plain.render(params, b);
            sumParent += seamError(withParent, a, truth, truthShape);
            sumPlain += seamError(plain, b, truth, truthShape);
            ++frames;
        }
    std::printf("seam error (mean |grad render - grad truth| on child borders): parent approximation %.2f, plain %.2f\n",
                sumParent / frames, sumPlain / frames);
    EXPECT_LT(sumParent, 0.9 * sumPlain);
}

// The fine part (grey, high-passed at σ 2 px) of a render inside the
// children's regions, at least 8 px from any child's border, sampled into
// the root's frame: RMS of that texture detail.
double innerFineRms(const Reconstructor& r, const FaceRender& render)
{
    const model::SpeakerModel& m = r.model();
    const model::NodeModel& root = m.nodes[0];
    cv::Mat painted(root.frameSize, CV_8UC1, cv::Scalar(0));
    for (size_t k = 1; k < m.nodes.size(); ++k) painted |= childFootprint(m, k);
    cv::Mat inner;
    cv::erode(painted & root.warp->mask(), inner, cv::Mat(), cv::Point(-1, -1), 8);
    cv::Mat bgr, g;
    cv::cvtColor(render.rgba, bgr, cv::COLOR_RGBA2BGR);
    cv::cvtColor(root.warp->sample(bgr, render.extended, shape::Interpolation::Cubic), g, cv::COLOR_BGR2GRAY);
    g.convertTo(g, CV_32F);
    cv::Mat blur;
    cv::GaussianBlur(g, blur, cv::Size(0, 0), 2.0);
    const cv::Mat fine = g - blur;
    return std::sqrt(cv::mean(fine.mul(fine), inner)[0]);
}

// The thesis's parent approximation projects the children's texture
// through the root's PCA, which may have no room for their fine detail
// (a detail layer, measured against the child's own render, then restores
// only part of it: DetailRender.AStoredTrainingFrameComesBackCloserWithItsDetail).
// The high-pass it drops is added back away from the seams: inside the
// children the fine texture is the merged one's again, while the seams stay
// as much better than plain merging as before. (The synthetic root's PCA
// holds most of its children's fine texture, so the projection removes
// only a little of it here.)
TEST(Reconstruct, ParentDetailKeepsTheChildrensFineTextureNotTheirSeams)
{
    const auto m = model1();
    ReconstructOptions thesis, plainOptions;
    thesis.parentDetailSigma = 0;
    plainOptions.parentApproximation = false;
    Reconstructor kept(m), projected(m, thesis), plain(m, plainOptions);
    ASSERT_GT(ReconstructOptions{}.parentDetailSigma, 0);
    double fineKept = 0, fineProjected = 0, finePlain = 0, seamKept = 0, seamPlain = 0;
    for (int clip = 0; clip < 4; ++clip)
        for (int frame : {12, 40, 63}) {
            cv::Mat truth;
            shape::Shape2d truthShape;
            const auto params = analysedParams(*m, clip, frame, &truth, &truthShape);
            FaceRender a, b, c;
            kept.render(params, a);
            projected.render(params, b);
            plain.render(params, c);
            fineKept += innerFineRms(kept, a);
            fineProjected += innerFineRms(projected, b);
            finePlain += innerFineRms(plain, c);
            seamKept += seamError(kept, a, truth, truthShape);
            seamPlain += seamError(plain, c, truth, truthShape);
        }
    std::printf("fine texture RMS inside the children: plain merge %.3f, detail kept %.3f, projected %.3f; "
                "seams: kept %.2f, plain %.2f\n",
                finePlain / 12, fineKept / 12, fineProjected / 12, seamKept / 12, seamPlain / 12);
    EXPECT_NEAR(fineKept / finePlain, 1.0, 0.02);
    EXPECT_GT(fineKept, fineProjected);
    EXPECT_LT(seamKept, 0.9 * seamPlain);
    ReconstructOptions bad;
    bad.parentDetailSigma = -1;
    EXPECT_THROW(Reconstructor(m, bad), InvalidArgument);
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
