// Tests for lib/model: building the hierarchical model on synthetic clips
// (exact landmarks), analysis → reconstruction accuracy, mode meanings,
// block-merged vs direct texture PCA, file round trip and damaged files.
#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/model/colour_lut.hpp"
#include "hierface/model/model_builder.hpp"
#include "hierface/render/reconstructor.hpp"
#include "hierface/shape/procrustes.hpp"
#include "hierface/synthetic/grid_speech.hpp"
#include "hierface/synthetic/speaker.hpp"

#include "synthetic_frames.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>

namespace hf::model {
namespace {

using test::RenderedFrames;

const test::SyntheticCorpus& corpus()
{
    return test::syntheticCorpus();
}

BuildOptions smallBlocks(const std::string& layout)
{
    return test::smallBlockOptions(layout);
}

const SpeakerModel& model2()
{
    static const SpeakerModel m = [] {
        RenderedFrames f(corpus());
        return buildSpeakerModel(corpus().training, f, smallBlocks("model2"));
    }();
    return m;
}

// The partial-distance search must return the brute-force nearest row for
// PCA-like coefficients (decaying variance), with or without a hint, and
// for a query that equals a row.
TEST(ColourLutSearch, AgreesWithBruteForce)
{
    std::mt19937 rng(5);
    std::normal_distribution<float> gauss;
    const int rows = 3000, modes = 37;  // 37: the last block is partial
    Eigen::MatrixXf y(rows, modes);
    for (int j = 0; j < modes; ++j)
        for (int r = 0; r < rows; ++r) y(r, j) = gauss(rng) * 100.0f / static_cast<float>(1 + j);
    const ColourLut lut(y, Eigen::MatrixXf::Zero(rows, 2), Eigen::MatrixXf::Zero(rows, 2), Eigen::VectorXf::Ones(rows),
                        Eigen::VectorXf::Zero(rows));
    for (int t = 0; t < 300; ++t) {
        Eigen::VectorXf v(modes);
        for (int j = 0; j < modes; ++j) v(j) = gauss(rng) * 100.0f / static_cast<float>(1 + j);
        if (t % 50 == 0) v = y.row(t).transpose();
        Eigen::Index expected = 0;
        (y.rowwise() - v.transpose()).rowwise().squaredNorm().minCoeff(&expected);
        EXPECT_EQ(lut.nearest(v), expected) << "query " << t;
        EXPECT_EQ(lut.nearest(v, (t * 7) % rows), expected) << "query " << t << " with a hint";
    }
}

TEST(ModelBuild, Model2HasItsNodesAndTables)
{
    const SpeakerModel& m = model2();
    ASSERT_EQ(m.nodes.size(), 2u);
    EXPECT_EQ(m.nodes[0].name, "face");
    EXPECT_FALSE(m.nodes[0].animated);
    EXPECT_EQ(m.nodes[0].points.size(), 78u);  // 68 + virtual forehead
    const NodeModel& mouth = m.node("mouth");
    EXPECT_TRUE(mouth.animated);
    long frames = 0;
    for (const auto& c : corpus().clips) frames += static_cast<long>(c.frames.size());
    EXPECT_EQ(m.corpus.framesUsed, frames);
    EXPECT_EQ(mouth.lut.rows(), frames);
    EXPECT_EQ(mouth.trainingParams().rows(), frames);
    EXPECT_EQ(mouth.trainingParams().cols(), mouth.appearance.modes());
    EXPECT_GE(mouth.appearance.combined().keptEnergy(), 0.98 - 1e-9);
    // The mesh covers the mean shape's hull.
    EXPECT_GT(mouth.pixels(), 500);
    EXPECT_GT(m.nodes[0].pixels(), mouth.pixels());
}

TEST(ModelBuild, ReconstructsTrainingFramesFromTheirOwnParameters)
{
    const SpeakerModel& m = model2();
    const NodeModel& mouth = m.node("mouth");
    const auto& c = corpus().clips[1];
    double shapeSq = 0, lumSq = 0;
    long shapeN = 0, lumN = 0;
    cv::Mat bgr;
    for (int k = 0; k < static_cast<int>(c.frames.size()); k += 5) {
        corpus().speaker->renderFrame(c, k, bgr);
        const shape::Shape2d ext = extendedShape(c.frames[static_cast<size_t>(k)].landmarks);
        const NodeAnalysis a = mouth.analyse(bgr, ext);
        const NodeSynthesis s = mouth.synthesise(a.c);
        const shape::Shape2d truth = selectPoints(ext, mouth.points);
        shapeSq += (a.pose.apply(s.shape) - truth).squaredNorm();
        shapeN += truth.size();
        const Eigen::VectorXf lum = mouth.denormalise(s.grey, a.alpha, a.beta);
        lumSq += (lum - a.y).squaredNorm();
        lumN += lum.size();
    }
    const double shapeRms = std::sqrt(shapeSq / shapeN), lumRms = std::sqrt(lumSq / lumN);
    RecordProperty("shape_rms_px", std::to_string(shapeRms));
    RecordProperty("luminance_rms", std::to_string(lumRms));
    EXPECT_LT(shapeRms, 0.5);
    EXPECT_LT(lumRms, 8.0);
    // A wrong parameter vector must reconstruct clearly worse.
    corpus().speaker->renderFrame(c, 10, bgr);
    const shape::Shape2d ext = extendedShape(c.frames[10].landmarks);
    const NodeAnalysis a = mouth.analyse(bgr, ext);
    const NodeSynthesis mean = mouth.synthesise(Eigen::VectorXd::Zero(mouth.appearance.modes()) + 3 * mouth.appearance.standardDeviations());
    EXPECT_GT((mouth.denormalise(mean.grey, a.alpha, a.beta) - a.y).norm() / std::sqrt(double(a.y.size())), 8.0);
}

TEST(ModelBuild, MouthModeMeaningFollowsTheLipGap)
{
    const NodeModel& mouth = model2().node("mouth");
    ASSERT_EQ(mouth.meanings.size(), 1u);
    EXPECT_EQ(mouth.meanings[0].feature, Feature::MouthOpen);
    EXPECT_GT(mouth.meanings[0].correlation, 0.8);
    // Moving along the mode with its sign opens the synthesised lips.
    const ModeMeaning& mm = mouth.meanings[0];
    Eigen::VectorXd c = Eigen::VectorXd::Zero(mouth.appearance.modes());
    c(mm.mode) = 2.0 * mm.sign * mouth.appearance.standardDeviations()(mm.mode);
    const shape::Shape2d open = mouth.synthesise(c).shape;
    c = -c;
    const shape::Shape2d closed = mouth.synthesise(c).shape;
    // Inner lip points 61..67 are rows 13..19 of the node (48..67 come first).
    const auto gap = [](const shape::Shape2d& s) { return (s.row(14) - s.row(18)).norm(); };
    EXPECT_GT(gap(open), gap(closed) + 1.0);
}

TEST(ModelBuild, Model1FindsEyeAndBrowModes)
{
    RenderedFrames f(corpus());
    const SpeakerModel m = buildSpeakerModel(corpus().training, f, smallBlocks("model1"));
    ASSERT_EQ(m.nodes.size(), 7u);
    for (const char* eye : {"eye_l", "eye_r"}) {
        const NodeModel& n = m.node(eye);
        ASSERT_EQ(n.meanings.size(), 1u) << eye;
        EXPECT_EQ(n.meanings[0].feature, Feature::EyeOpen);
        EXPECT_GT(n.meanings[0].correlation, 0.7) << eye;
    }
    for (const char* brow : {"brow_l", "brow_r"}) {
        const NodeModel& n = m.node(brow);
        ASSERT_EQ(n.meanings.size(), 1u) << brow;
        EXPECT_EQ(n.meanings[0].feature, Feature::BrowRaise);
        EXPECT_GT(n.meanings[0].correlation, 0.5) << brow;
    }
    EXPECT_FALSE(m.node("lower_face").animated);
    EXPECT_TRUE(m.node("mouth").animated);
}

TEST(ModelBuild, BlockMergedTexturePcaAgreesWithDirect)
{
    BuildOptions direct = smallBlocks("model2");
    long frames = 0;
    for (const auto& c : corpus().clips) frames += static_cast<long>(c.frames.size());
    direct.blockSize = static_cast<int>(frames);  // one block: a direct fit
    RenderedFrames f(corpus());
    const SpeakerModel d = buildSpeakerModel(corpus().training, f, direct);
    const TextureModel& a = model2().node("mouth").grey;
    const TextureModel& b = d.node("mouth").grey;
    ASSERT_EQ(a.modes(), b.modes());
    EXPECT_NEAR(a.totalVariance(), b.totalVariance(), 1e-9 * b.totalVariance());
    for (int k = 0; k < std::min(5, a.modes()); ++k) {
        EXPECT_NEAR(a.eigenvalues()(k), b.eigenvalues()(k), 1e-6 * b.eigenvalues()(0)) << k;
        EXPECT_NEAR(std::abs(a.basis().col(k).dot(b.basis().col(k))), 1.0, 1e-5) << k;
    }
}

TEST(ModelFile, RoundTripGivesIdenticalOutputs)
{
    const std::string dir = test::scratchDir("model_roundtrip");
    const std::string p1 = dir + "/a.hface", p2 = dir + "/b.hface";
    {
        io::ModelWriter w = io::ModelWriter::create(p1);
        model2().save(w);
        w.commit();
    }
    const SpeakerModel l1 = SpeakerModel::load(p1);
    {
        io::ModelWriter w = io::ModelWriter::create(p2);
        l1.save(w);
        w.commit();
    }
    const SpeakerModel l2 = SpeakerModel::load(p2);
    const auto& c = corpus().clips[2];
    cv::Mat bgr;
    corpus().speaker->renderFrame(c, 30, bgr);
    const shape::Shape2d ext = extendedShape(c.frames[30].landmarks);
    const NodeAnalysis a0 = model2().node("mouth").analyse(bgr, ext);
    const NodeAnalysis a1 = l1.node("mouth").analyse(bgr, ext);
    const NodeAnalysis a2 = l2.node("mouth").analyse(bgr, ext);
    // Bases are stored as float32: the first load differs by rounding only,
    // a second save/load changes nothing.
    EXPECT_LT((a0.c - a1.c).norm(), 1e-3 * (1 + a0.c.norm()));
    EXPECT_EQ(a1.c, a2.c);
    const cv::Mat r1 = l1.node("mouth").renderShapeFree(a1.c), r2 = l2.node("mouth").renderShapeFree(a2.c);
    EXPECT_EQ(cv::norm(r1, r2, cv::NORM_INF), 0.0);
    EXPECT_EQ(l1.node("mouth").triangles, model2().node("mouth").triangles);
    EXPECT_EQ(l2.corpus.frameIndex, model2().corpus.frameIndex);
    EXPECT_EQ(l2.node("mouth").meanings.size(), model2().node("mouth").meanings.size());
    // How the frames were sampled is kept (a default build reads them with
    // cubic interpolation); a file without the attribute reads as bilinear.
    EXPECT_EQ(model2().sampling, shape::Interpolation::Cubic);
    EXPECT_EQ(l2.sampling, shape::Interpolation::Cubic);
    {
        io::ModelWriter w = io::ModelWriter::update(p2);
        w.setAttribute("/nodes", "sampling", std::string("lanczos"));
        w.commit();
    }
    EXPECT_THROW(SpeakerModel::load(p2), FormatError);
}

TEST(ModelFile, DamagedFilesGiveClearErrors)
{
    const std::string dir = test::scratchDir("model_damaged");
    const std::string good = dir + "/good.hface";
    {
        io::ModelWriter w = io::ModelWriter::create(good);
        model2().save(w);
        w.commit();
    }
    // Truncated.
    const std::string cut = dir + "/cut.hface";
    std::filesystem::copy_file(good, cut);
    std::filesystem::resize_file(cut, std::filesystem::file_size(good) / 2);
    EXPECT_THROW(SpeakerModel::load(cut), FormatError);
    // Foreign file.
    const std::string foreign = dir + "/foreign.hface";
    std::ofstream(foreign) << "not a model\n";
    EXPECT_THROW(SpeakerModel::load(foreign), FormatError);
    // A model without the appearance part says so.
    const std::string empty = dir + "/empty.hface";
    io::ModelWriter::create(empty).commit();
    try {
        SpeakerModel::load(empty);
        FAIL() << "loaded a model without /nodes";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("hierface build"), std::string::npos) << e.what();
    }
    // Inconsistent dimensions name the dataset.
    const std::string bad = dir + "/bad.hface";
    std::filesystem::copy_file(good, bad);
    {
        io::ModelWriter w = io::ModelWriter::update(bad);
        w.writeMatrix("/nodes/mouth/grey/basis", Eigen::MatrixXd::Zero(7, 3));
        w.commit();
    }
    try {
        SpeakerModel::load(bad);
        FAIL() << "loaded a model with a wrong basis";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("grey/basis"), std::string::npos) << e.what();
    }
}

// Issue 12: a model loads without reading its large tables, and a pipeline
// reads only what it uses. Model 2's face has no input when only the mouth
// is driven (hierrecon with speech), so its grey-level basis and training
// parameters are never read — even damaged, they change nothing — and are
// reported, naming the dataset, as soon as the face is driven.
TEST(ModelFile, AMouthOnlyRenderNeverReadsTheFacesGreyLevelBasis)
{
    HF_REQUIRE_PYTHON_MODULE("h5py");  // to find the chunk to damage
    const std::string dir = test::scratchDir("model_lazy");
    const std::string good = dir + "/good.hface", damaged = dir + "/damaged.hface";
    {
        io::ModelWriter w = io::ModelWriter::create(good);
        model2().save(w);
        w.commit();
    }
    std::filesystem::copy_file(good, damaged);
    {
        // The same values, stored compressed (as a double array) so that a
        // damaged chunk can be made without touching the header.
        io::ModelWriter w = io::ModelWriter::update(damaged);
        const SpeakerModel m = SpeakerModel::load(good);
        w.writeMatrix("/nodes/face/grey/basis", m.node("face").grey.basis().cast<double>(), false);
        w.commit();
    }
    ASSERT_TRUE(test::damageFirstChunk(damaged, "/nodes/face/grey/basis")) << "the face's basis is not chunked";

    const auto render = [](const SpeakerModel& m, bool driveFace) {
        render::Reconstructor r(std::make_shared<const SpeakerModel>(m));
        std::vector<Eigen::VectorXd> params(m.nodes.size());
        const NodeModel& mouth = m.node("mouth");
        params[static_cast<size_t>(m.find("mouth"))] = mouth.trainingParams().row(7).transpose().cast<double>();
        if (driveFace)
            params[static_cast<size_t>(m.find("face"))] = m.node("face").trainingParams().row(7).transpose().cast<double>();
        render::FaceRender out;
        r.render(params, out);
        return out.rgba.clone();
    };
    const SpeakerModel intact = SpeakerModel::load(good), broken = SpeakerModel::load(damaged);
    for (const SpeakerModel* m : {&intact, &broken}) {
        const NodeModel& face = m->node("face");
        EXPECT_FALSE(face.grey.basisFetched());
        EXPECT_FALSE(face.y.basisFetched());
        EXPECT_FALSE(face.trainingParamsTable.fetched());
        EXPECT_FALSE(m->node("mouth").grey.basisFetched());
    }
    const cv::Mat a = render(intact, false), b = render(broken, false);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
    for (const SpeakerModel* m : {&intact, &broken}) {
        EXPECT_FALSE(m->node("face").grey.basisFetched());
        EXPECT_FALSE(m->node("face").trainingParamsTable.fetched());
        EXPECT_TRUE(m->node("face").y.basisFetched());  // the parent approximation projects through it
        EXPECT_TRUE(m->node("mouth").grey.basisFetched());
    }
    // Driving the face needs its basis: the intact model renders, the
    // damaged one names what it cannot read.
    EXPECT_GT(cv::norm(render(intact, true), a, cv::NORM_INF), 0.0);
    try {
        render(broken, true);
        FAIL() << "rendered the face through a damaged basis";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("/nodes/face/grey/basis"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(damaged), std::string::npos) << e.what();
    }
}

// Float16 colour tables (issue 12: half their bytes): a table rounded in
// memory renders exactly as it does after saving and loading, close to the
// float32 one, and the file is smaller by about half the tables' size.
TEST(ModelFile, Float16ColourTablesRenderAsTheyWillLoad)
{
    const std::string dir = test::scratchDir("model_lut16");
    const std::string wide = dir + "/f32.hface", half = dir + "/f16.hface";
    SpeakerModel rounded = model2();
    long tableBytes = 0;
    for (auto& n : rounded.nodes) {
        tableBytes += 4L * n.lut.rows() * (n.y.modes() + n.i.modes() + n.q.modes());
        n.lut.setPrecision(LutPrecision::Float16);
    }
    for (const auto& [path, m] : {std::pair{wide, &model2()}, std::pair{half, static_cast<const SpeakerModel*>(&rounded)}}) {
        io::ModelWriter w = io::ModelWriter::create(path);
        m->save(w);
        w.commit();
    }
    const SpeakerModel loaded = SpeakerModel::load(half);
    EXPECT_EQ(loaded.node("mouth").lut.precision(), LutPrecision::Float16);
    EXPECT_EQ(SpeakerModel::load(wide).node("mouth").lut.precision(), LutPrecision::Float32);
    const long saved = static_cast<long>(std::filesystem::file_size(wide)) - static_cast<long>(std::filesystem::file_size(half));
    EXPECT_GT(saved, tableBytes * 45 / 100);
    EXPECT_LT(saved, tableBytes * 55 / 100);
    for (int row : {0, 17, 40}) {
        const Eigen::VectorXd c = model2().node("mouth").trainingParams().row(row).transpose().cast<double>();
        const cv::Mat a = rounded.node("mouth").renderShapeFree(c), b = loaded.node("mouth").renderShapeFree(c),
                      f = model2().node("mouth").renderShapeFree(c);
        EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << row;
        EXPECT_LE(cv::norm(a, f, cv::NORM_INF), 2.0) << row;
        const int r = loaded.node("mouth").lut.nearest(loaded.node("mouth").y.project(
            loaded.node("mouth").denormalise(loaded.node("mouth").synthesise(c).grey, 1.0, 0.0)));
        EXPECT_LT((loaded.node("mouth").lut.iRow(r) - model2().node("mouth").lut.iRow(r)).cwiseAbs().maxCoeff(),
                  1e-3 * (1.0 + model2().node("mouth").lut.iRow(r).cwiseAbs().maxCoeff()));
    }
}

TEST(ModelBuild, BadInputIsCountedOrRefused)
{
    // Frames without a face are skipped and counted.
    std::vector<TrainingClip> t = corpus().training;
    for (int k = 0; k < 10; ++k) {
        t[0].track.frames[static_cast<size_t>(k)].method = "none";
        t[0].track.frames[static_cast<size_t>(k)].points.setConstant(std::nan(""));
    }
    RenderedFrames f(corpus());
    BuildReport report;
    const SpeakerModel m = buildSpeakerModel(t, f, smallBlocks("model2"), {}, &report);
    EXPECT_EQ(report.framesNoFace, 10);
    long total = 0;
    for (const auto& c : corpus().clips) total += static_cast<long>(c.frames.size());
    EXPECT_EQ(m.corpus.framesUsed, total - 10);
    // A video shorter than its landmark file: warned, frames dropped.
    RenderedFrames shortVideo(corpus(), 60);
    BuildReport r2;
    const SpeakerModel m2 = buildSpeakerModel(corpus().training, shortVideo, smallBlocks("model2"), {}, &r2);
    EXPECT_EQ(m2.corpus.framesUsed, 4 * 60);
    EXPECT_FALSE(r2.warnings.empty());
    // No faces at all: refused.
    std::vector<TrainingClip> none = {corpus().training[0]};
    for (auto& fr : none[0].track.frames) fr.method = "none";
    EXPECT_THROW(buildSpeakerModel(none, f, smallBlocks("model2")), DataError);
    // A layout that does not exist.
    BuildOptions o = smallBlocks("/nonexistent/x.layout");
    EXPECT_THROW(buildSpeakerModel(corpus().training, f, o), IoError);
    o = smallBlocks("model2");
    o.energy = 1.5;
    EXPECT_THROW(buildSpeakerModel(corpus().training, f, o), InvalidArgument);
}

}  // namespace
}  // namespace hf::model
