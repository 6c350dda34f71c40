// Tests for lib/stats: PCA (direct, Turk–Pentland, merging, block-wise),
// k-means, Nelder–Mead and summary statistics. All data is synthetic with
// fixed seeds.
#include "hierface/core/error.hpp"
#include "hierface/stats/kmeans.hpp"
#include "hierface/stats/nelder_mead.hpp"
#include "hierface/stats/pca.hpp"
#include "hierface/stats/summary.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <limits>
#include <ostream>
#include <random>
#include <vector>

#include "alloc_counter.hpp"

namespace hf::stats {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd gaussian(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    MatrixXd m(rows, cols);
    for (Eigen::Index j = 0; j < cols; ++j)
        for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = normal(rng);
    return m;
}

// x = μ + A diag(s) z + noise·e with s_i = 3 / (1 + i): distinct, well
// separated eigenvalues, so eigenvectors are comparable one by one.
MatrixXd lowRankData(int dims, int n, int rank, double noise, std::uint64_t seed)
{
    Eigen::HouseholderQR<MatrixXd> qr(gaussian(dims, rank, seed));
    const MatrixXd a = qr.householderQ() * MatrixXd::Identity(dims, rank);
    VectorXd s(rank);
    for (int i = 0; i < rank; ++i) s(i) = 3.0 / (1.0 + i);
    MatrixXd x = a * s.asDiagonal() * gaussian(rank, n, seed + 1);
    x.colwise() += gaussian(dims, 1, seed + 2).col(0) * 5.0;
    if (noise > 0.0) x += noise * gaussian(dims, n, seed + 3);
    return x;
}

// Full-rank data with a spread of scales per dimension.
MatrixXd fullRankData(int dims, int n, std::uint64_t seed)
{
    return lowRankData(dims, n, std::min(dims, n), 0.0, seed);
}

// Largest sine of the principal angles between span(u) and span(v)
// (orthonormal columns, same count): ‖(I − UUᵀ)V‖₂.
double maxPrincipalSine(const MatrixXd& u, const MatrixXd& v)
{
    EXPECT_EQ(u.cols(), v.cols());
    const MatrixXd r = v - u * (u.transpose() * v);
    Eigen::SelfAdjointEigenSolver<MatrixXd> eig(r.transpose() * r);
    return std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
}

double maxRelError(const VectorXd& a, const VectorXd& b)
{
    EXPECT_EQ(a.size(), b.size());
    return ((a - b).cwiseAbs().array() / b.cwiseAbs().array()).maxCoeff();
}

PcaOptions fullOptions()
{
    PcaOptions o;
    o.energy = 1.0;
    o.workingEnergy = 1.0;
    o.maxWorkingModes = 100000;
    return o;
}

void expectSameModel(const PcaModel& got, const PcaModel& want, double eigTol, double sineTol)
{
    ASSERT_EQ(got.dims(), want.dims());
    ASSERT_EQ(got.modes(), want.modes());
    EXPECT_EQ(got.count(), want.count());
    EXPECT_LE((got.mean() - want.mean()).cwiseAbs().maxCoeff(), 1e-12 * want.mean().norm() + 1e-14);
    EXPECT_NEAR(got.totalVariance(), want.totalVariance(), 1e-12 * want.totalVariance());
    EXPECT_LE(maxRelError(got.eigenvalues(), want.eigenvalues()), eigTol);
    EXPECT_LE(maxPrincipalSine(want.basis(), got.basis()), sineTol);
    const MatrixXd gram = got.basis().transpose() * got.basis();
    EXPECT_LE((gram - MatrixXd::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff(), 1e-10);
    // Distinct eigenvalues + the sign convention: columns agree one by one.
    EXPECT_LE((got.basis() - want.basis()).cwiseAbs().maxCoeff(), 1e3 * sineTol);
}

// ---------------------------------------------------------------- direct fits

TEST(Pca, DirectFitIsThePopulationCovarianceEigensystem)
{
    const MatrixXd x = fullRankData(8, 50, 11);
    const VectorXd mu = x.rowwise().mean();
    const MatrixXd g = x.colwise() - mu;
    const MatrixXd c = g * g.transpose() / 50.0;  // 1/N, not 1/(N-1)
    Eigen::SelfAdjointEigenSolver<MatrixXd> eig(c);
    const VectorXd want = eig.eigenvalues().reverse();

    for (const PcaModel& m : {fitPcaSvd(x, fullOptions()), fitPcaTurkPentland(x, fullOptions()),
                              fitPca(x, fullOptions())}) {
        ASSERT_EQ(m.modes(), 8);
        EXPECT_LE(maxRelError(m.eigenvalues(), want), 1e-10);
        EXPECT_NEAR(m.totalVariance(), c.trace(), 1e-12 * c.trace());
        EXPECT_NEAR(m.keptEnergy(), 1.0, 1e-12);
        EXPECT_LE((m.mean() - mu).norm(), 1e-12);
        EXPECT_LE((m.basis().transpose() * m.basis() - MatrixXd::Identity(8, 8)).norm(), 1e-12);
        EXPECT_LE((c * m.basis() - m.basis() * m.eigenvalues().asDiagonal()).norm(), 1e-10);
        EXPECT_EQ(m.count(), 50);
    }
}

TEST(Pca, TurkPentlandEqualsSvdWhenFewerSamplesThanDimensions)
{
    const MatrixXd x = lowRankData(300, 40, 12, 0.05, 21);
    const PcaModel svd = fitPcaSvd(x, fullOptions());
    const PcaModel tp = fitPcaTurkPentland(x, fullOptions());
    EXPECT_EQ(svd.modes(), 39);  // centred N samples span N − 1 directions
    expectSameModel(tp, svd, 1e-9, 1e-8);
}

TEST(Pca, DropsNumericallyZeroModes)
{
    const MatrixXd x = lowRankData(60, 30, 5, 0.0, 31);
    EXPECT_EQ(fitPcaTurkPentland(x, fullOptions()).modes(), 5);
    EXPECT_EQ(fitPcaSvd(x, fullOptions()).modes(), 5);
    EXPECT_EQ(fitPcaBlockwise(x, [] {
                  PcaOptions o = fullOptions();
                  o.blockSize = 7;
                  return o;
              }()).modes(),
              5);
}

TEST(Pca, SignConventionMakesTheLargestComponentPositive)
{
    const MatrixXd x = lowRankData(50, 30, 6, 0.01, 41);
    for (const PcaModel& m : {fitPcaSvd(x), fitPcaTurkPentland(x), fitPcaBlockwise(x, [] {
                                  PcaOptions o;
                                  o.blockSize = 8;
                                  return o;
                              }())}) {
        for (int j = 0; j < m.modes(); ++j) {
            Eigen::Index i = 0;
            m.basis().col(j).cwiseAbs().maxCoeff(&i);
            EXPECT_GT(m.basis()(i, j), 0.0) << "mode " << j;
        }
    }
    // −x has the same covariance, so the same (sign-fixed) basis.
    EXPECT_LE((fitPcaSvd(-x).basis() - fitPcaSvd(x).basis()).cwiseAbs().maxCoeff(), 1e-9);
}

// ------------------------------------------------------------------- merging

struct MergeCase {
    int dims, n, split;
};
std::ostream& operator<<(std::ostream& os, const MergeCase& c)
{
    return os << "D=" << c.dims << " N=" << c.n << " split=" << c.split;
}

class PcaMerge : public ::testing::TestWithParam<MergeCase> {};

TEST_P(PcaMerge, MergingTwoPartsEqualsPcaOfTheWhole)
{
    const MergeCase c = GetParam();
    const MatrixXd x = fullRankData(c.dims, c.n, 51 + c.dims);
    const PcaModel whole = fitPca(x, fullOptions());
    const PcaModel a = fitPca(x.leftCols(c.split), fullOptions());
    const PcaModel b = fitPca(x.rightCols(c.n - c.split), fullOptions());
    expectSameModel(mergePca(a, b, fullOptions()), whole, 1e-9, 1e-8);
    expectSameModel(mergePca(b, a, fullOptions()), whole, 1e-9, 1e-8);
}

INSTANTIATE_TEST_SUITE_P(Shapes, PcaMerge,
                         ::testing::Values(MergeCase{12, 300, 150},  // D < N: SVD halves
                                           MergeCase{12, 300, 40},   // unequal weights
                                           MergeCase{150, 80, 40},   // N < D: Turk–Pentland
                                           MergeCase{150, 80, 2}));

TEST(Pca, MergeTracksTotalVarianceExactlyWhenModelsAreTruncated)
{
    const MatrixXd x = fullRankData(40, 200, 61);
    PcaOptions o;
    o.energy = 0.8;
    const PcaModel a = fitPca(x.leftCols(70), o);
    const PcaModel b = fitPca(x.rightCols(130), o);
    ASSERT_LT(a.modes(), 40);
    const PcaModel m = mergePca(a, b, fullOptions());
    const PcaModel whole = fitPca(x, fullOptions());
    EXPECT_NEAR(m.totalVariance(), whole.totalVariance(), 1e-12 * whole.totalVariance());
    EXPECT_LT(m.keptEnergy(), 1.0 - 1e-3);  // truncated variance is not pretended kept
    EXPECT_NEAR(m.keptEnergy(), m.eigenvalues().sum() / whole.totalVariance(), 1e-12);
    EXPECT_EQ(m.count(), 200);
}

TEST(Pca, MergeOfModelsSpanningAlmostTheSameSubspace)
{
    // Both halves share one 5-D subspace up to 1e-6 noise: the residual of
    // U_Y against U_X is tiny, where a careless orthogonalisation breaks.
    const MatrixXd x = lowRankData(80, 200, 5, 1e-6, 65);
    PcaOptions o = fullOptions();
    const PcaModel whole = fitPca(x, o);
    const PcaModel m = mergePca(fitPca(x.leftCols(100), o), fitPca(x.rightCols(100), o), o);
    ASSERT_GE(m.modes(), 5);
    EXPECT_LE(maxRelError(m.eigenvalues().head(5), whole.eigenvalues().head(5)), 1e-9);
    EXPECT_LE(maxPrincipalSine(whole.basis().leftCols(5), m.basis().leftCols(5)), 1e-8);
    const MatrixXd gram = m.basis().transpose() * m.basis();
    EXPECT_LE((gram - MatrixXd::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_NEAR(m.totalVariance(), whole.totalVariance(), 1e-12 * whole.totalVariance());
}

TEST(Pca, MergeWithASingleSampleModel)
{
    const MatrixXd x = fullRankData(10, 31, 71);
    const PcaModel a = fitPca(x.leftCols(30), fullOptions());
    const PcaModel one(x.col(30), MatrixXd(10, 0), VectorXd(0), 0.0, 1);
    expectSameModel(mergePca(a, one, fullOptions()), fitPca(x, fullOptions()), 1e-9, 1e-8);
}

// ---------------------------------------------------------------- block-wise

struct BlockCase {
    int dims, n, blockSize;
};
std::ostream& operator<<(std::ostream& os, const BlockCase& c)
{
    return os << "D=" << c.dims << " N=" << c.n << " blockSize=" << c.blockSize;
}

class PcaBlockwise : public ::testing::TestWithParam<BlockCase> {};

TEST_P(PcaBlockwise, EqualsDirectPca)
{
    const BlockCase c = GetParam();
    const MatrixXd x = fullRankData(c.dims, c.n, 81 + c.blockSize);
    PcaOptions o = fullOptions();
    o.blockSize = c.blockSize;
    expectSameModel(fitPcaBlockwise(x, o), fitPca(x, fullOptions()), 1e-8, 1e-7);
}

INSTANTIATE_TEST_SUITE_P(
    BlockSizes, PcaBlockwise,
    ::testing::Values(BlockCase{30, 151, 7},     // blocks by Turk–Pentland, partial block of 4
                      BlockCase{30, 151, 25},    // final block of one sample
                      BlockCase{30, 151, 64},    // blocks by SVD, partial block of 23
                      BlockCase{30, 151, 151},   // one block
                      BlockCase{30, 151, 1000},  // one partial block
                      BlockCase{200, 151, 40},   // N < D, partial block of 31
                      BlockCase{200, 151, 50}));  // N < D, exact blocks

TEST(Pca, BlockwiseWithDefaultWorkingTruncationKeepsTheSignalModes)
{
    // 6 signal modes + isotropic noise, running model capped at blockSize.
    const MatrixXd x = lowRankData(120, 400, 6, 0.01, 91);
    PcaOptions o;
    o.energy = 0.97;
    o.blockSize = 50;
    const PcaModel block = fitPcaBlockwise(x, o);
    const PcaModel direct = fitPca(x, o);
    ASSERT_EQ(block.modes(), direct.modes());
    EXPECT_GE(block.keptEnergy(), 0.97);
    EXPECT_NEAR(block.totalVariance(), direct.totalVariance(), 1e-12 * direct.totalVariance());
    EXPECT_LE(maxRelError(block.eigenvalues(), direct.eigenvalues()), 1e-3);
    EXPECT_LE(maxPrincipalSine(direct.basis(), block.basis()), 1e-3);
}

TEST(Pca, BuilderGivesTheSameModelForAnyChunking)
{
    const MatrixXd x = fullRankData(20, 97, 101);
    PcaOptions o = fullOptions();
    o.blockSize = 16;
    const PcaModel whole = fitPcaBlockwise(x, o);

    BlockPcaBuilder one(20, o);
    for (int j = 0; j < x.cols(); ++j) one.add(VectorXd(x.col(j)));
    BlockPcaBuilder chunks(20, o);
    for (int j = 0, w = 1; j < x.cols(); j += w, w = w % 23 + 5)
        chunks.add(x.middleCols(j, std::min<int>(w, static_cast<int>(x.cols()) - j)));
    EXPECT_EQ(chunks.count(), 97);

    for (BlockPcaBuilder* b : {&one, &chunks}) {
        const PcaModel m = b->finish();
        EXPECT_EQ(b->count(), 0);
        // Same block boundaries, same arithmetic: bit-identical.
        EXPECT_EQ(m.basis(), whole.basis());
        EXPECT_EQ(m.eigenvalues(), whole.eigenvalues());
        EXPECT_EQ(m.totalVariance(), whole.totalVariance());
    }
}

// ---------------------------------------------------------------- truncation

TEST(Pca, TruncationKeepsTheRequestedEnergyWithTheFewestModes)
{
    const MatrixXd x = fullRankData(25, 200, 111);
    const PcaModel full = fitPca(x, fullOptions());
    for (double e : {0.3, 0.5, 0.9, 0.99, 0.999}) {
        PcaOptions o;
        o.energy = e;
        for (const PcaModel& m : {fitPca(x, o), fitPcaSvd(x, o), fitPcaTurkPentland(x, o),
                                  full.truncatedToEnergy(e), fitPcaBlockwise(x, [&] {
                                      PcaOptions ob = o;
                                      ob.blockSize = 60;
                                      ob.maxWorkingModes = 100;
                                      return ob;
                                  }())}) {
            ASSERT_GE(m.modes(), 1);
            EXPECT_GE(m.keptEnergy(), e);
            EXPECT_LT(full.truncated(m.modes() - 1).keptEnergy(), e) << "energy " << e;
        }
    }
    PcaOptions capped;
    capped.energy = 0.999;
    capped.maxModes = 3;
    EXPECT_EQ(fitPca(x, capped).modes(), 3);
    EXPECT_EQ(full.truncated(4).basis(), full.basis().leftCols(4));
    EXPECT_EQ(full.truncated(4).totalVariance(), full.totalVariance());
}

TEST(Pca, ProjectReconstructRoundTrip)
{
    const MatrixXd x = lowRankData(40, 60, 4, 0.0, 121);
    const PcaModel m = fitPca(x, fullOptions());
    ASSERT_EQ(m.modes(), 4);
    // Samples inside the model's subspace come back exactly.
    EXPECT_LE((m.reconstruct(m.project(x)) - x).cwiseAbs().maxCoeff(), 1e-10);
    const MatrixXd b = gaussian(4, 9, 122);
    EXPECT_LE((m.project(m.reconstruct(b)) - b).cwiseAbs().maxCoeff(), 1e-12);
    // The single-sample overload agrees with the matrix one.
    VectorXd bi(4);
    m.project(x.col(7), bi);
    EXPECT_LE((bi - m.project(MatrixXd(x.col(7)))).cwiseAbs().maxCoeff(), 1e-12);
    // Outside the subspace the residual is orthogonal to the basis.
    const MatrixXd y = gaussian(40, 3, 123);
    EXPECT_LE((m.basis().transpose() * (y - m.reconstruct(m.project(y)))).norm(), 1e-10);
}

// ------------------------------------------------------------ invalid inputs

TEST(Pca, InvalidInputsThrow)
{
    MatrixXd x = fullRankData(6, 20, 131);
    MatrixXd bad = x;
    bad(2, 5) = std::numeric_limits<double>::quiet_NaN();
    MatrixXd inf = x;
    inf(0, 0) = std::numeric_limits<double>::infinity();
    for (const MatrixXd* m : {&bad, &inf}) {
        EXPECT_THROW(fitPca(*m), InvalidArgument);
        EXPECT_THROW(fitPcaSvd(*m), InvalidArgument);
        EXPECT_THROW(fitPcaTurkPentland(*m), InvalidArgument);
        EXPECT_THROW(fitPcaBlockwise(*m), InvalidArgument);
    }
    EXPECT_THROW(fitPca(x.leftCols(1)), DataError);
    EXPECT_THROW(fitPcaTurkPentland(MatrixXd(6, 0)), DataError);
    EXPECT_THROW(fitPcaBlockwise(x.leftCols(1)), DataError);

    PcaOptions o;
    for (double e : {0.0, -0.1, 1.5, std::numeric_limits<double>::quiet_NaN()}) {
        o.energy = e;
        EXPECT_THROW(fitPca(x, o), InvalidArgument) << e;
    }
    o = {};
    o.blockSize = 0;
    EXPECT_THROW(BlockPcaBuilder(6, o), InvalidArgument);
    EXPECT_THROW(BlockPcaBuilder(0), InvalidArgument);

    BlockPcaBuilder builder(6);
    EXPECT_THROW(builder.add(MatrixXd(5, 3)), InvalidArgument);
    EXPECT_THROW(builder.add(bad), InvalidArgument);
    EXPECT_EQ(builder.count(), 0);  // a rejected add leaves the builder as it was
    builder.add(x.col(0));
    EXPECT_THROW(builder.finish(), DataError);

    const PcaModel m = fitPca(x);
    const PcaModel other = fitPca(fullRankData(7, 20, 132));
    EXPECT_THROW(mergePca(m, other), InvalidArgument);
    EXPECT_THROW(mergePca(m, PcaModel()), InvalidArgument);
    EXPECT_THROW(m.project(MatrixXd(5, 2)), InvalidArgument);
    EXPECT_THROW(m.reconstruct(MatrixXd(m.modes() + 1, 2)), InvalidArgument);
    VectorXd small(m.modes() + 1);
    EXPECT_THROW(m.project(x.col(0), small), InvalidArgument);
    EXPECT_THROW(m.truncated(m.modes() + 1), InvalidArgument);
    EXPECT_THROW(m.truncatedToEnergy(0.0), InvalidArgument);
    EXPECT_THROW(PcaModel(VectorXd(3), MatrixXd(4, 2), VectorXd(2), 1.0, 5), InvalidArgument);
    EXPECT_THROW(PcaModel(VectorXd(3), MatrixXd(3, 2), VectorXd(2), 1.0, 0), InvalidArgument);
}

// ------------------------------------------------------------------- k-means

TEST(KMeans, RecoversWellSeparatedGaussianCentres)
{
    MatrixXd truth(3, 4);
    truth << 0, 20, 0, 20,  //
        0, 0, 20, 20,       //
        0, 5, -5, 10;
    const int per = 100;
    MatrixXd x = 0.5 * gaussian(3, 4 * per, 141);
    for (int c = 0; c < 4; ++c) x.middleCols(c * per, per).colwise() += truth.col(c);

    KMeansOptions o;
    o.k = 4;
    o.seed = 7;
    const KMeansResult r = kmeans(x, o);
    ASSERT_EQ(r.centres.cols(), 4);
    ASSERT_EQ(r.labels.size(), 4 * per);
    std::vector<int> labelOf(4, -1);
    for (int c = 0; c < 4; ++c) {
        // All samples of one true cluster share one label...
        const int l = r.labels(c * per);
        for (int i = 0; i < per; ++i) ASSERT_EQ(r.labels(c * per + i), l);
        labelOf[c] = l;
        // ...whose centre is the true one (σ/√n ≈ 0.05 per coordinate).
        EXPECT_LE((r.centres.col(l) - truth.col(c)).norm(), 0.3);
    }
    for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b) EXPECT_NE(labelOf[a], labelOf[b]);
    double inertia = 0.0;
    for (int i = 0; i < x.cols(); ++i) inertia += (x.col(i) - r.centres.col(r.labels(i))).squaredNorm();
    EXPECT_NEAR(r.inertia, inertia, 1e-9 * inertia);

    const KMeansResult again = kmeans(x, o);
    EXPECT_EQ(again.centres, r.centres);
    EXPECT_EQ(again.labels, r.labels);
}

TEST(KMeans, InvalidInputsThrow)
{
    const MatrixXd x = gaussian(2, 5, 151);
    KMeansOptions o;
    o.k = 6;
    EXPECT_THROW(kmeans(x, o), DataError);
    o.k = 0;
    EXPECT_THROW(kmeans(x, o), InvalidArgument);
    o.k = 2;
    o.restarts = 0;
    EXPECT_THROW(kmeans(x, o), InvalidArgument);
    MatrixXd bad = x;
    bad(1, 1) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(kmeans(bad, KMeansOptions{2, 10, 1, 1}), InvalidArgument);
}

// --------------------------------------------------------------- Nelder–Mead

double rosenbrock(const VectorXd& v)
{
    const double a = 1.0 - v(0), b = v(1) - v(0) * v(0);
    return a * a + 100.0 * b * b;
}

TEST(NelderMead, FindsTheRosenbrockMinimum)
{
    NelderMeadOptions o;
    o.fTolerance = 1e-14;
    o.xTolerance = 1e-10;
    NelderMead nm(o);
    const VectorXd x0 = (VectorXd(2) << -1.2, 1.0).finished();
    const NelderMeadResult& r = nm.minimize(rosenbrock, x0);
    EXPECT_TRUE(r.converged);
    EXPECT_NEAR(r.x(0), 1.0, 1e-6);
    EXPECT_NEAR(r.x(1), 1.0, 1e-6);
    EXPECT_LE(r.f, 1e-12);
    EXPECT_DOUBLE_EQ(r.f, rosenbrock(r.x));
    EXPECT_LE(r.evaluations, o.maxEvaluations + 3);
    EXPECT_GT(r.iterations, 20);
}

TEST(NelderMead, FindsTheMinimumOfAShiftedQuadratic)
{
    const VectorXd centre = (VectorXd(6) << 3.0, -2.0, 0.5, 10.0, -7.5, 1.25).finished();
    const VectorXd weight = (VectorXd(6) << 1.0, 4.0, 0.5, 2.0, 9.0, 1.5).finished();
    int calls = 0;
    auto f = [&](const VectorXd& v) {
        ++calls;
        return 2.0 + (weight.array() * (v - centre).array().square()).sum();
    };
    NelderMeadOptions o;
    o.initialStep = VectorXd::Constant(6, 1.0);
    o.maxIterations = 5000;
    o.maxEvaluations = 10000;
    o.fTolerance = 1e-14;
    o.xTolerance = 1e-9;
    const NelderMeadResult r = nelderMead(f, VectorXd::Zero(6), o);
    EXPECT_TRUE(r.converged);
    EXPECT_LE((r.x - centre).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_NEAR(r.f, 2.0, 1e-10);
    EXPECT_EQ(r.evaluations, calls);
}

TEST(NelderMead, StopsOnItsBudgetAndTreatsNanAsRejection)
{
    NelderMeadOptions o;
    o.maxIterations = 10;
    NelderMead nm(o);
    const NelderMeadResult& r = nm.minimize(rosenbrock, (VectorXd(2) << -1.2, 1.0).finished());
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.iterations, 10);

    // Minimum at 3, but the objective refuses x > 2: the answer is the edge.
    nm.setOptions({});
    auto walled = [](const VectorXd& v) {
        return v(0) > 2.0 ? std::numeric_limits<double>::quiet_NaN()
                          : (v(0) - 3.0) * (v(0) - 3.0);
    };
    const NelderMeadResult& w = nm.minimize(walled, VectorXd::Zero(1));
    EXPECT_LE(w.x(0), 2.0);
    EXPECT_GT(w.x(0), 1.999);

    EXPECT_THROW(nm.minimize(rosenbrock, VectorXd(0)), InvalidArgument);
    NelderMeadOptions badStep;
    badStep.initialStep = VectorXd::Ones(3);
    nm.setOptions(badStep);
    EXPECT_THROW(nm.minimize(rosenbrock, VectorXd::Zero(2)), InvalidArgument);
    badStep.maxIterations = 0;
    EXPECT_THROW(nm.setOptions(badStep), InvalidArgument);
}

#if defined(HF_CAN_COUNT_ALLOCS)
TEST(NelderMead, RepeatedCallsDoNotAllocate)
{
    NelderMead nm;
    const VectorXd x0 = (VectorXd(2) << -1.2, 1.0).finished();
    const VectorXd x1 = (VectorXd(2) << 0.5, -0.3).finished();
    nm.minimize(rosenbrock, x0);  // sizes the buffers
    gAllocs = 0;
    gCountAllocs = true;
    const NelderMeadResult& r = nm.minimize(rosenbrock, x1);
    gCountAllocs = false;
    EXPECT_EQ(gAllocs.load(), 0);
    EXPECT_NEAR(r.x(0), 1.0, 1e-3);
    // The counter works: allocating code is seen.
    gAllocs = 0;
    gCountAllocs = true;
    const VectorXd v = VectorXd::Zero(1000);
    gCountAllocs = false;
    EXPECT_GE(gAllocs.load(), 1);
    EXPECT_EQ(v.size(), 1000);
}
#endif

// Summary statistics: known values, NaN and inf skipped and counted, and an
// s.d. that survives a large mean where the one-pass formula cancels.
TEST(Summary, KnownValuesOfAnOddAndAnEvenCount)
{
    const Summary odd = summarise({4.0, 1.0, 3.0, 2.0, 10.0});
    EXPECT_EQ(odd.count, 5u);
    EXPECT_EQ(odd.skipped, 0u);
    EXPECT_DOUBLE_EQ(odd.mean, 4.0);
    EXPECT_DOUBLE_EQ(odd.sd, std::sqrt(12.5));  // deviations 0,-3,-1,-2,6: 50 / 4
    EXPECT_EQ(odd.median, 3.0);
    EXPECT_EQ(odd.upperMedian, 3.0);
    EXPECT_EQ(odd.min, 1.0);
    EXPECT_EQ(odd.max, 10.0);

    const Summary even = summarise({4.0, 1.0, 3.0, 2.0});
    EXPECT_EQ(even.median, 2.5);       // the mean of the two middle values
    EXPECT_EQ(even.upperMedian, 3.0);  // the upper of them: one of the values
}

TEST(Summary, NonFiniteValuesAreSkippedAndCounted)
{
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    const Summary s = summarise({nan, 2.0, inf, 4.0, -inf, nan});
    EXPECT_EQ(s.count, 2u);
    EXPECT_EQ(s.skipped, 4u);
    EXPECT_EQ(s.mean, 3.0);
    EXPECT_DOUBLE_EQ(s.sd, std::sqrt(2.0));
    EXPECT_EQ(s.median, 3.0);
    EXPECT_EQ(s.min, 2.0);
    EXPECT_EQ(s.max, 4.0);

    const Summary none = summarise({nan, nan});
    EXPECT_EQ(none.count, 0u);
    EXPECT_EQ(none.skipped, 2u);
    for (double v : {none.mean, none.sd, none.median, none.upperMedian, none.min, none.max}) EXPECT_TRUE(std::isnan(v));
    EXPECT_TRUE(std::isnan(summarise({}).mean));

    const Summary one = summarise({7.0, nan});
    EXPECT_EQ(one.mean, 7.0);
    EXPECT_EQ(one.sd, 0.0);  // one value: no spread (not NaN), as the reports have always printed
}

TEST(Summary, SdOfValuesNearALargeMeanIsExact)
{
    const std::vector<double> v = {1e9 + 1, 1e9 + 2, 1e9 + 3};
    EXPECT_EQ(summarise(v).sd, 1.0);
    // The one-pass formula the eval report used before gets it wrong here.
    double n = 0, sum = 0, squares = 0;
    for (double x : v) n += 1, sum += x, squares += x * x;
    const double m = sum / n, onePass = std::sqrt(std::max(0.0, (squares - n * m * m) / (n - 1)));
    EXPECT_GT(std::abs(onePass - 1.0), 0.1) << "the example no longer shows the cancellation";
}

}  // namespace
}  // namespace hf::stats
