// Tests for lib/shape: Procrustes, generalised Procrustes and the PDM.
// All data is synthetic with fixed seeds.
#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/shape/pdm.hpp"
#include "hierface/shape/procrustes.hpp"

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace hf::shape {
namespace {

Shape2d randomShape(int n, std::mt19937_64& rng, double spread = 30.0)
{
    std::normal_distribution<double> g(0.0, spread);
    Shape2d s(n, 2);
    for (int i = 0; i < n; ++i) s.row(i) << 100.0 + g(rng), 80.0 + g(rng);
    return s;
}

Similarity makeSimilarity(double scale, double rotation, double tx, double ty)
{
    Similarity t;
    t.scale = scale;
    t.rotation = rotation;
    t.translation << tx, ty;
    return t;
}

TEST(Similarity, InverseAndComposeAreConsistent)
{
    std::mt19937_64 rng(3);
    const Shape2d s = randomShape(7, rng);
    const Similarity a = makeSimilarity(1.3, 0.4, 5.0, -2.0), b = makeSimilarity(0.7, -1.1, -3.0, 8.0);
    EXPECT_TRUE(a.inverse().apply(a.apply(s)).isApprox(s, 1e-12));
    EXPECT_TRUE(a.compose(b).apply(s).isApprox(a.apply(b.apply(s)), 1e-12));
    // Positive rotation turns +x towards +y (clockwise on screen).
    const Eigen::Vector2d p = makeSimilarity(1.0, M_PI / 2, 0, 0).apply(Eigen::Vector2d(1.0, 0.0));
    EXPECT_NEAR(p.x(), 0.0, 1e-12);
    EXPECT_NEAR(p.y(), 1.0, 1e-12);
}

class ProcrustesRecovery : public ::testing::TestWithParam<bool> {};

TEST_P(ProcrustesRecovery, RecoversKnownSimilarity)
{
    const bool withScale = GetParam();
    std::mt19937_64 rng(11);
    for (int trial = 0; trial < 20; ++trial) {
        const Shape2d source = randomShape(12, rng);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        const Similarity truth =
            makeSimilarity(withScale ? 1.0 + 0.5 * u(rng) : 1.0, 2.5 * u(rng), 40.0 * u(rng), 40.0 * u(rng));
        const Shape2d target = truth.apply(source);
        const ProcrustesResult r = procrustes(source, target, withScale);
        EXPECT_NEAR(r.transform.scale, truth.scale, 1e-10);
        EXPECT_NEAR(r.transform.rotation, truth.rotation, 1e-10);
        EXPECT_NEAR((r.transform.translation - truth.translation).norm(), 0.0, 1e-9);
        EXPECT_TRUE(r.aligned.isApprox(target, 1e-10));
        EXPECT_NEAR(r.residual, 0.0, 1e-16 * target.squaredNorm() + 1e-18);
    }
}

INSTANTIATE_TEST_SUITE_P(Scale, ProcrustesRecovery, ::testing::Values(false, true));

TEST(Procrustes, WithoutScaleKeepsSizeAndIsLeastSquares)
{
    std::mt19937_64 rng(5);
    const Shape2d source = randomShape(10, rng);
    const Similarity truth = makeSimilarity(1.5, 0.3, 10.0, -4.0);
    Shape2d target = truth.apply(source);
    std::normal_distribution<double> noise(0.0, 0.5);
    for (Eigen::Index i = 0; i < target.rows(); ++i) target.row(i) += Eigen::RowVector2d(noise(rng), noise(rng));
    const ProcrustesResult r = procrustes(source, target, false);
    EXPECT_DOUBLE_EQ(r.transform.scale, 1.0);
    EXPECT_NEAR(r.transform.rotation, 0.3, 0.02);  // rotation survives an unmodelled scale
    // No small perturbation of the optimum does better.
    for (double d : {-1e-3, 1e-3}) {
        Similarity p = r.transform;
        p.rotation += d;
        EXPECT_GT((p.apply(source) - target).squaredNorm(), r.residual);
        p = r.transform;
        p.translation.x() += d;
        EXPECT_GT((p.apply(source) - target).squaredNorm(), r.residual);
    }
}

TEST(Procrustes, RejectsBadInput)
{
    Shape2d a(3, 2), b(4, 2);
    a.setRandom();
    b.setRandom();
    EXPECT_THROW(procrustes(a, b), InvalidArgument);
    Shape2d same = Shape2d::Constant(3, 2, 1.0);
    EXPECT_THROW(procrustes(same, a), InvalidArgument);
    a(0, 0) = std::nan("");
    EXPECT_THROW(procrustes(a, a), InvalidArgument);
}

// Shapes: a base shape deformed along one known direction, then moved by
// random rotations and translations (and scales when asked).
std::vector<Shape2d> posedSet(int count, bool scaled, std::vector<Similarity>* poses, Shape2d* base,
                              Shape2d* deformation)
{
    std::mt19937_64 rng(21);
    *base = randomShape(9, rng);
    base->rowwise() -= centroid(*base).transpose();
    *deformation = randomShape(9, rng, 1.0);
    deformation->rowwise() -= centroid(*deformation).transpose();
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Shape2d> shapes;
    for (int i = 0; i < count; ++i) {
        const Similarity pose = makeSimilarity(scaled ? 1.0 + 0.3 * u(rng) : 1.0, i == 0 ? 0.0 : 1.2 * u(rng),
                                               50.0 * u(rng), 50.0 * u(rng));
        poses->push_back(pose);
        shapes.push_back(pose.apply(Shape2d(*base + 3.0 * u(rng) * *deformation)));
    }
    return shapes;
}

TEST(GeneralisedProcrustes, RemovesKnownRotations)
{
    std::vector<Similarity> poses;
    Shape2d base, deformation;
    const std::vector<Shape2d> shapes = posedSet(30, false, &poses, &base, &deformation);
    const GeneralisedProcrustesResult r = generalisedProcrustes(shapes);
    ASSERT_TRUE(r.converged);
    EXPECT_LT(r.iterations, 50);
    ASSERT_EQ(r.aligned.size(), shapes.size());
    // The mean is centred, oriented like the first shape and in pixel units.
    EXPECT_NEAR(centroid(r.mean).norm(), 0.0, 1e-9);
    const double rot = procrustes(r.mean, base, false).transform.rotation;
    EXPECT_LT(std::abs(rot), 0.05);
    for (size_t i = 0; i < shapes.size(); ++i) {
        EXPECT_DOUBLE_EQ(r.transforms[i].scale, 1.0);
        // Every shape's own rotation is undone (up to the small rotation the
        // deformation itself induces), relative to shape 0's.
        const double undone = std::remainder(r.transforms[i].rotation + poses[i].rotation -
                                                 (r.transforms[0].rotation + poses[0].rotation),
                                             2.0 * M_PI);
        EXPECT_LT(std::abs(undone), 0.03) << "shape " << i;
        EXPECT_TRUE(r.transforms[i].apply(shapes[i]).isApprox(r.aligned[i], 1e-10));
        // The aligned shape differs from the base only by the deformation.
        const Shape2d back = procrustes(r.aligned[i], base, false).aligned;
        EXPECT_LT((back - base).norm(), 3.1 * deformation.norm());
    }
    // Aligned shapes are far closer to their mean than the posed ones.
    double spreadAligned = 0.0, spreadPosed = 0.0;
    for (size_t i = 0; i < shapes.size(); ++i) {
        spreadAligned += (r.aligned[i] - r.mean).squaredNorm();
        spreadPosed += (shapes[i] - shapes[0]).squaredNorm();
    }
    EXPECT_LT(spreadAligned, 0.02 * spreadPosed);
}

TEST(GeneralisedProcrustes, ScaleOnlyRemovedWhenAsked)
{
    std::vector<Similarity> poses;
    Shape2d base, deformation;
    const std::vector<Shape2d> shapes = posedSet(20, true, &poses, &base, &deformation);
    const GeneralisedProcrustesResult noScale = generalisedProcrustes(shapes);
    for (size_t i = 0; i < shapes.size(); ++i)
        EXPECT_NEAR(noScale.aligned[i].norm(), (shapes[i].rowwise() - centroid(shapes[i]).transpose()).norm(), 1e-9);
    GeneralisedProcrustesOptions o;
    o.withScale = true;
    const GeneralisedProcrustesResult withScale = generalisedProcrustes(shapes, o);
    ASSERT_TRUE(withScale.converged);
    EXPECT_NEAR(withScale.mean.norm(), 1.0, 0.05);
    for (size_t i = 1; i < shapes.size(); ++i) {
        // The recovered relative scale is the inverse of the applied one.
        const double rel = withScale.transforms[i].scale * poses[i].scale / (withScale.transforms[0].scale * poses[0].scale);
        EXPECT_NEAR(rel, 1.0, 0.03) << "shape " << i;
    }
}

TEST(GeneralisedProcrustes, RejectsBadInput)
{
    std::vector<Shape2d> one = {Shape2d::Random(4, 2)};
    EXPECT_THROW(generalisedProcrustes(one), InvalidArgument);
    std::vector<Shape2d> mixed = {Shape2d::Random(4, 2), Shape2d::Random(5, 2)};
    EXPECT_THROW(generalisedProcrustes(mixed), InvalidArgument);
}

// Two known modes (independent amplitudes a, b with s.d. 4 and 1.5) plus
// tiny noise, under random rigid poses.
std::vector<Shape2d> modalSet(int count, Shape2d* base, Shape2d* m1, Shape2d* m2)
{
    std::mt19937_64 rng(33);
    *base = randomShape(8, rng);
    base->rowwise() -= centroid(*base).transpose();
    Eigen::VectorXd v1 = Eigen::VectorXd::Zero(16), v2 = Eigen::VectorXd::Zero(16);
    for (int i = 0; i < 8; ++i) {
        v1(2 * i + 1) = (i % 2 ? 1.0 : -1.0);  // alternate points up/down
        v2(2 * i) = (i < 4 ? 1.0 : -1.0);       // left half left, right half right
    }
    *m1 = unflatten(v1.normalized());
    *m2 = unflatten(v2.normalized());
    std::normal_distribution<double> g(0.0, 1.0);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Shape2d> shapes;
    for (int i = 0; i < count; ++i) {
        Shape2d s = *base + 4.0 * g(rng) * *m1 + 1.5 * g(rng) * *m2;
        for (Eigen::Index j = 0; j < s.rows(); ++j) s.row(j) += 0.01 * Eigen::RowVector2d(g(rng), g(rng));
        shapes.push_back(makeSimilarity(1.0, 0.5 * u(rng), 30.0 * u(rng), 30.0 * u(rng)).apply(s));
    }
    return shapes;
}

TEST(Pdm, VarianceAndRoundTrip)
{
    Shape2d base, m1, m2;
    const std::vector<Shape2d> shapes = modalSet(400, &base, &m1, &m2);
    const Pdm pdm = Pdm::train(shapes);
    ASSERT_EQ(pdm.points(), 8);
    ASSERT_EQ(pdm.modes(), 2);  // the noise is far below 2 % of the variance
    EXPECT_NEAR(std::sqrt(pdm.pca().eigenvalues()(0)), 4.0, 0.4);
    EXPECT_NEAR(std::sqrt(pdm.pca().eigenvalues()(1)), 1.5, 0.2);
    EXPECT_NEAR(pdm.limits()(0), 3.0 * std::sqrt(pdm.pca().eigenvalues()(0)), 1e-12);
    // Round trip: fit a posed training shape, regenerate, pose it back.
    for (int i = 0; i < 10; ++i) {
        const PdmFit f = pdm.fit(shapes[static_cast<size_t>(i)]);
        const Shape2d back = f.pose.apply(pdm.generate(f.b));
        EXPECT_LT((back - shapes[static_cast<size_t>(i)]).cwiseAbs().maxCoeff(), 0.1) << "shape " << i;
        EXPECT_NEAR(f.residual, (back - shapes[static_cast<size_t>(i)]).squaredNorm(), 1e-9);
        EXPECT_DOUBLE_EQ(f.pose.scale, 1.0);
    }
    // Generating clamps at ±3 s.d.
    Eigen::VectorXd big = Eigen::VectorXd::Zero(2);
    big(0) = 100.0 * std::sqrt(pdm.pca().eigenvalues()(0));
    const Eigen::VectorXd back = pdm.pca().project(flatten(pdm.generate(big)));
    EXPECT_NEAR(back(0), pdm.limits()(0), 1e-9);
    Eigen::VectorXd x(16);
    pdm.generateFlat(Eigen::VectorXd::Zero(2), x);
    EXPECT_TRUE(x.isApprox(pdm.mean()));
}

TEST(Pdm, SaveLoadIsIdentical)
{
    Shape2d base, m1, m2;
    const Pdm pdm = Pdm::train(modalSet(50, &base, &m1, &m2));
    const std::string path = hf::test::scratchDir("pdm") + "/pdm.hface";
    {
        io::ModelWriter w = io::ModelWriter::create(path);
        pdm.save(w, "/nodes/test/pdm");
        w.commit();
    }
    const io::ModelReader r(path);
    const Pdm back = Pdm::load(r, "/nodes/test/pdm");
    EXPECT_EQ(back.modes(), pdm.modes());
    EXPECT_TRUE(back.mean() == pdm.mean());
    EXPECT_TRUE(back.pca().basis() == pdm.pca().basis());
    EXPECT_TRUE(back.limits() == pdm.limits());
    EXPECT_THROW(Pdm::load(r, "/nodes/missing"), FormatError);
}

}  // namespace
}  // namespace hf::shape
