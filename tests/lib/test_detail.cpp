// Tests for the sample-based detail layer (lib/model detail_layer.hpp,
// detail_builder.hpp) and its use by the reconstructor: the nearest stored
// frame against brute force, the weight ramp, the high-pass, a save/load
// round trip, and on model 1 of the synthetic speaker that a training
// frame rendered from its own parameters comes back closer to the footage
// with its detail than without, while parameters unlike every stored frame
// get none.
#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/model/detail_builder.hpp"
#include "hierface/render/reconstructor.hpp"

#include "synthetic_frames.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <random>

namespace hf::model {
namespace {

DetailLayer randomLayer(int rows, int modes, int pixels, unsigned seed, Eigen::MatrixXf& keys, Eigen::VectorXd& sd)
{
    std::mt19937 rng(seed);
    std::normal_distribution<float> n(0.0f, 1.0f);
    sd = Eigen::VectorXd::LinSpaced(modes, 3.0, 0.5);
    keys.resize(rows, modes);
    for (int r = 0; r < rows; ++r)
        for (int j = 0; j < modes; ++j) keys(r, j) = static_cast<float>(sd(j)) * n(rng);
    io::Int8Rows res(rows, pixels);
    for (int r = 0; r < rows; ++r)
        for (int p = 0; p < pixels; ++p) res(r, p) = static_cast<std::int8_t>((r * 7 + p * 3) % 41 - 20);
    std::vector<int> frames;
    for (int r = 0; r < rows; ++r) frames.push_back(3 * r + 1);
    return DetailLayer(frames, res, 0.5, 2.0, keys, sd);
}

TEST(DetailLayer, NearestAgreesWithBruteForce)
{
    Eigen::MatrixXf keys;
    Eigen::VectorXd sd;
    const DetailLayer layer = randomLayer(300, 37, 5, 4, keys, sd);
    std::mt19937 rng(9);
    std::normal_distribution<double> n(0.0, 1.0);
    for (int t = 0; t < 50; ++t) {
        Eigen::VectorXd c(37);
        for (int j = 0; j < 37; ++j) c(j) = sd(j) * n(rng);
        if (t == 0) c = keys.row(17).transpose().cast<double>();
        int best = -1;
        double bestD = 1e300;
        for (int r = 0; r < 300; ++r) {
            const double d = ((keys.row(r).transpose().cast<double>() - c).array() / sd.array()).square().sum();
            if (d < bestD) {
                bestD = d;
                best = r;
            }
        }
        const DetailLayer::Match m = layer.nearest(c);
        EXPECT_EQ(m.row, best);
        EXPECT_NEAR(layer.distance(m.row, c), m.distance, 1e-5);
        EXPECT_NEAR(m.distance, std::sqrt(bestD / 37), 1e-4);
        if (t == 0) {
            EXPECT_EQ(m.row, 17);
            EXPECT_NEAR(m.distance, 0.0, 1e-5);
        }
    }
    EXPECT_THROW(layer.nearest(Eigen::VectorXd::Zero(3)), InvalidArgument);
}

TEST(DetailLayer, WeightRampAndAdding)
{
    EXPECT_EQ(detailWeight(0.2, 0.6, 1.2), 1.0f);
    EXPECT_EQ(detailWeight(0.6, 0.6, 1.2), 1.0f);
    EXPECT_NEAR(detailWeight(0.9, 0.6, 1.2), 0.5f, 1e-6);
    EXPECT_EQ(detailWeight(1.2, 0.6, 1.2), 0.0f);
    EXPECT_EQ(detailWeight(std::nan(""), 0.6, 1.2), 0.0f);
    Eigen::MatrixXf keys;
    Eigen::VectorXd sd;
    const DetailLayer layer = randomLayer(4, 3, 5, 1, keys, sd);
    Eigen::VectorXf y = Eigen::VectorXf::Constant(5, 100.0f);
    layer.addTo(2, 0.5f, y);
    for (int p = 0; p < 5; ++p) EXPECT_FLOAT_EQ(y(p), 100.0f + 0.5f * 0.5f * float((2 * 7 + p * 3) % 41 - 20));
    EXPECT_THROW(layer.addTo(4, 1.0f, y), InvalidArgument);
    EXPECT_THROW(DetailLayer({1, 1}, io::Int8Rows(2, 5), 0.5, 2.0, Eigen::MatrixXf(2, 3), sd), InvalidArgument);
}

TEST(DetailLayer, SavedAndLoadedWithItsNodesTrainingParameters)
{
    Eigen::MatrixXf keys;
    Eigen::VectorXd sd;
    const DetailLayer layer = randomLayer(6, 4, 9, 2, keys, sd);
    Eigen::MatrixXf params = Eigen::MatrixXf::Zero(20, 4);
    for (int r = 0; r < 6; ++r) params.row(3 * r + 1) = keys.row(r);
    const std::string path = test::scratchDir("detail_layer") + "/m.hface";
    {
        io::ModelWriter w = io::ModelWriter::create(path);
        layer.save(w, "/nodes/mouth/detail");
        w.commit();
    }
    const io::ModelReader r(path);
    const io::FloatTable table{io::RowMatrix<float>(params)}, first10{io::RowMatrix<float>(params.topRows(10))};
    const DetailLayer back = DetailLayer::load(r, "/nodes/mouth/detail", table, sd, 9);
    EXPECT_EQ(back.frames(), layer.frames());
    EXPECT_EQ(back.residual(), layer.residual());
    EXPECT_DOUBLE_EQ(back.step(), 0.5);
    EXPECT_EQ(back.nearest(params.row(7).transpose().cast<double>()).row, 2);
    EXPECT_THROW(DetailLayer::load(r, "/nodes/mouth/detail", table, sd, 8), FormatError);
    EXPECT_THROW(DetailLayer::load(r, "/nodes/mouth/detail", first10, sd, 9), FormatError);
}

TEST(DetailLayer, HighPassRemovesSlowChangesAndKeepsFineOnes)
{
    const shape::Shape2d ref = (shape::Shape2d(4, 2) << 1, 1, 40, 1, 40, 30, 1, 30).finished();
    const shape::PiecewiseAffineWarp warp(ref, {{0, 1, 2}, {0, 2, 3}}, cv::Size(42, 32));
    const int n = warp.pixelCount();
    const cv::Mat mask = warp.mask();
    Eigen::VectorXf ramp(n), board(n);
    int k = 0;
    for (int y = 0; y < mask.rows; ++y)
        for (int x = 0; x < mask.cols; ++x)
            if (mask.at<std::uint8_t>(y, x)) {
                ramp(k) = 50.0f + 0.5f * x;
                board(k) = (x + y) % 2 ? 10.0f : -10.0f;
                ++k;
            }
    // A linear ramp is its own blur away from the border: nearly nothing left.
    EXPECT_LT(highPass(warp, ramp, 2.0).cwiseAbs().mean(), 0.3);
    // A checkerboard is all detail: kept almost whole.
    EXPECT_NEAR(highPass(warp, board, 2.0).cwiseAbs().mean(), 10.0, 0.5);
    EXPECT_EQ(highPass(warp, board, 0.0), board);
}

// ---- with the reconstructor, on the synthetic speaker --------------------

struct DetailModel {
    std::shared_ptr<SpeakerModel> model;
    int mouth = -1;
};

const DetailModel& model1WithMouthDetail()
{
    static const DetailModel dm = [] {
        const auto& corpus = test::syntheticCorpus();
        test::RenderedFrames f(corpus);
        DetailModel d;
        d.model = std::make_shared<SpeakerModel>(buildSpeakerModel(corpus.training, f, test::smallBlockOptions("model1")));
        d.mouth = d.model->find("mouth");
        DetailOptions o;
        o.stride = 3;
        o.gain = 1.0;  // the stored residual exactly once: a stored frame comes back whole
        DetailBuilder b(d.model->nodes[static_cast<size_t>(d.mouth)], o);
        const auto& tables = d.model->corpus;
        cv::Mat bgr;
        for (size_t j = 0; j < tables.frameClip.size(); ++j) {
            if (!b.wants(static_cast<int>(j))) continue;
            const auto& clip = corpus.clips[static_cast<size_t>(tables.frameClip[j])];
            const int fi = tables.frameIndex[j];
            corpus.speaker->renderFrame(clip, fi, bgr);
            b.add(static_cast<int>(j), bgr, extendedShape(clip.frames[static_cast<size_t>(fi)].landmarks));
        }
        d.model->nodes[static_cast<size_t>(d.mouth)].detail = b.finish();
        return d;
    }();
    return dm;
}

// RMS of the fine part (high-passed, σ 2 px) of the grey difference over the
// mouth node's frame between a render and the footage it should reproduce,
// both sampled (cubic) at their own points: the detail a render misses.
double mouthDetailRms(const SpeakerModel& m, int mouth, const render::FaceRender& out, const cv::Mat& footage,
                      const shape::Shape2d& ext)
{
    const NodeModel& n = m.nodes[static_cast<size_t>(mouth)];
    cv::Mat bgrOut;
    cv::cvtColor(out.rgba, bgrOut, cv::COLOR_RGBA2BGR);
    const shape::Shape2d outPts = selectPoints(out.extended, n.points), realPts = selectPoints(ext, n.points);
    cv::Mat a = n.warp->sample(bgrOut, outPts, shape::Interpolation::Cubic);
    cv::Mat b = n.warp->sample(footage, realPts, shape::Interpolation::Cubic), ga, gb;
    cv::cvtColor(a, ga, cv::COLOR_BGR2GRAY);
    cv::cvtColor(b, gb, cv::COLOR_BGR2GRAY);
    cv::Mat fa, fb;
    ga.convertTo(fa, CV_32F);
    gb.convertTo(fb, CV_32F);
    const Eigen::VectorXf d = highPass(*n.warp, n.warp->gather(fa) - n.warp->gather(fb), 2.0);
    return std::sqrt(d.squaredNorm() / double(d.size()));
}

// hierface build stores detail from its own spilled training patches instead
// of decoding the clips again: the same frames and, up to the int8 step,
// the same residuals as a DetailBuilder fed the decoded frames (the build
// samples with cubic interpolation, as DetailBuilder::add does).
TEST(DetailLayer, TheBuildersOwnPatchesGiveTheLayerTheDecodedFramesGive)
{
    const DetailModel& d = model1WithMouthDetail();
    const DetailLayer& decoded = d.model->nodes[static_cast<size_t>(d.mouth)].detail;
    const auto& corpus = test::syntheticCorpus();
    test::RenderedFrames f(corpus);
    BuildOptions o = test::smallBlockOptions("model1");
    DetailRequest mouth;
    mouth.node = "mouth";
    mouth.options.stride = 3;
    mouth.options.gain = 1.0;
    o.detail = {mouth};
    const SpeakerModel built = buildSpeakerModel(corpus.training, f, o);
    const DetailLayer& spilled = built.node("mouth").detail;
    EXPECT_TRUE(built.node("face").detail.empty());
    ASSERT_EQ(spilled.frames(), decoded.frames());
    double diff = 0, size = 0;
    for (int r = 0; r < spilled.rows(); ++r) {
        Eigen::VectorXf a = Eigen::VectorXf::Zero(spilled.pixels()), b = a;
        spilled.addTo(r, 1.0f, a);
        decoded.addTo(r, 1.0f, b);
        diff += (a - b).squaredNorm();
        size += b.squaredNorm();
    }
    std::printf("detail from the build's patches vs decoded frames: relative RMS difference %.4f over %d rows\n",
                std::sqrt(diff / size), spilled.rows());
    EXPECT_LT(std::sqrt(diff / size), 0.05) << "relative RMS difference of the residuals";

    DetailRequest chin = mouth;
    chin.node = "chin";
    o.detail = {chin};
    EXPECT_THROW(buildSpeakerModel(corpus.training, f, o), InvalidArgument);
}

TEST(DetailRender, AStoredTrainingFrameComesBackCloserWithItsDetail)
{
    const DetailModel& d = model1WithMouthDetail();
    const DetailLayer& layer = d.model->nodes[static_cast<size_t>(d.mouth)].detail;
    ASSERT_GT(layer.rows(), 10);
    const auto& corpus = test::syntheticCorpus();
    const auto& tables = d.model->corpus;
    double with = 0, without = 0, projected = 0;
    int tried = 0;
    for (int row : {2, layer.rows() / 2, layer.rows() - 3}) {
        const int j = layer.frames()[static_cast<size_t>(row)];
        const auto& clip = corpus.clips[static_cast<size_t>(tables.frameClip[static_cast<size_t>(j)])];
        const int fi = tables.frameIndex[static_cast<size_t>(j)];
        cv::Mat bgr;
        corpus.speaker->renderFrame(clip, fi, bgr);
        const shape::Shape2d ext = extendedShape(clip.frames[static_cast<size_t>(fi)].landmarks);
        std::vector<Eigen::VectorXd> params(d.model->nodes.size());
        for (size_t k = 0; k < params.size(); ++k)
            if (d.model->nodes[k].animated) params[k] = d.model->nodes[k].trainingParams().row(j).transpose().cast<double>();
        render::ReconstructOptions on, off, thesis;
        off.detail = false;
        thesis.parentDetailSigma = 0;  // the parent approximation projects the child's own fine texture away
        render::Reconstructor a(d.model, on), b(d.model, off), c(d.model, thesis);
        render::FaceRender ra, rb, rc;
        a.render(params, ra);
        b.render(params, rb);
        c.render(params, rc);
        const render::DetailUse& use = a.detailUse()[static_cast<size_t>(d.mouth)];
        EXPECT_EQ(use.trainingFrame, j);
        EXPECT_NEAR(use.distance, 0.0, 1e-4);
        EXPECT_FLOAT_EQ(use.weight, 1.0f);
        EXPECT_EQ(b.detailUse()[static_cast<size_t>(d.mouth)].trainingFrame, -1);
        with += mouthDetailRms(*d.model, d.mouth, ra, bgr, ext);
        without += mouthDetailRms(*d.model, d.mouth, rb, bgr, ext);
        projected += mouthDetailRms(*d.model, d.mouth, rc, bgr, ext);
        ++tried;
    }
    std::printf("mouth high-pass RMS against the frame: with detail %.3f, without %.3f, with detail through the "
                "thesis's parent approximation %.3f\n",
                with / tried, without / tried, projected / tried);
    // The residual is what the render of these very frames missed beside
    // the child's own fine texture, which the parent approximation must keep.
    EXPECT_LT(with, 0.8 * projected);
    // The residual is the fine part the render of these very frames missed.
    EXPECT_LT(with, 0.7 * without) << "with " << with / tried << " without " << without / tried;
}

TEST(DetailRender, ParametersUnlikeEveryStoredFrameGetNoDetail)
{
    const DetailModel& d = model1WithMouthDetail();
    std::vector<Eigen::VectorXd> params(d.model->nodes.size());
    const NodeModel& mouth = d.model->nodes[static_cast<size_t>(d.mouth)];
    params[static_cast<size_t>(d.mouth)] = 3.0 * mouth.appearance.standardDeviations();
    render::ReconstructOptions off;
    off.detail = false;
    render::Reconstructor a(d.model), b(d.model, off);
    render::FaceRender ra, rb;
    a.render(params, ra);
    b.render(params, rb);
    EXPECT_GT(a.detailUse()[static_cast<size_t>(d.mouth)].distance, 1.2);
    EXPECT_EQ(a.detailUse()[static_cast<size_t>(d.mouth)].weight, 0.0f);
    EXPECT_EQ(cv::norm(ra.rgba, rb.rgba, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace hf::model
