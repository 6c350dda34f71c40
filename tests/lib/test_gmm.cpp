// Tests for the full-covariance Gaussian and the EM-fitted Gaussian mixture
// of lib/stats. All data is drawn from known parameters with fixed seeds.
#include "hierface/core/error.hpp"
#include "hierface/stats/gaussian.hpp"
#include "hierface/stats/gmm.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "em_report_checks.hpp"

namespace hf::stats {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kLog2Pi = 1.8378770664093454836;

MatrixXd normals(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal;
    MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
    return m;
}

// Q diag(λ) Qᵀ with a random rotation Q and eigenvalues evenly spread in
// [low, high].
MatrixXd randomCovariance(int dims, double low, double high, std::uint64_t seed)
{
    Eigen::HouseholderQR<MatrixXd> qr(normals(dims, dims, seed));
    const MatrixXd q = qr.householderQ();
    VectorXd lambda = VectorXd::LinSpaced(dims, low, high);
    if (dims == 1) lambda(0) = high;
    return q * lambda.asDiagonal() * q.transpose();
}

// Density straight from the formula, with an explicit inverse and
// determinant (independent of the Cholesky path under test).
double referenceLogDensity(const VectorXd& x, const VectorXd& mean, const MatrixXd& cov)
{
    const VectorXd d = x - mean;
    return -0.5 * (static_cast<double>(x.size()) * kLog2Pi + std::log(cov.determinant()) +
                   d.dot(cov.inverse() * d));
}

struct Truth {
    VectorXd weights;
    std::vector<VectorXd> means;
    std::vector<MatrixXd> covariances;
};

// Three components whose means are 12 apart along different axes, with
// covariance eigenvalues in [0.5, 2]: the nearest other mean is at least
// 12 / √2 ≈ 8.5 standard deviations away.
Truth threeSeparated(int dims)
{
    Truth t;
    t.weights = VectorXd(3);
    t.weights << 0.5, 0.3, 0.2;
    for (int c = 0; c < 3; ++c) {
        VectorXd m = VectorXd::Zero(dims);
        if (c > 0) m(c - 1) = 12.0;
        m(dims - 1) += 1.0;  // off the origin in every case
        t.means.push_back(m);
        t.covariances.push_back(randomCovariance(dims, 0.5, 2.0, 100 + c));
    }
    return t;
}

// Exactly round(w_c · n) samples of component c, in component order.
MatrixXd drawMixture(const Truth& t, int n, std::uint64_t seed, std::vector<int>* labels)
{
    MatrixXd x(t.means.front().size(), 0);
    for (std::size_t c = 0; c < t.means.size(); ++c) {
        const Eigen::Index count = std::lround(t.weights(static_cast<Eigen::Index>(c)) * n);
        const MatrixXd block = Gaussian(t.means[c], t.covariances[c]).sample(count, seed + c);
        x.conservativeResize(Eigen::NoChange, x.cols() + count);
        x.rightCols(count) = block;
        if (labels)
            labels->insert(labels->end(), static_cast<std::size_t>(count), static_cast<int>(c));
    }
    return x;
}

// The fitted component nearest to each true mean; asserts it is a bijection.
std::vector<int> matchComponents(const MatrixXd& fittedMeans,
                                 const std::vector<VectorXd>& trueMeans)
{
    std::vector<int> match;
    for (const VectorXd& m : trueMeans) {
        Eigen::Index j = 0;
        (fittedMeans.colwise() - m).colwise().squaredNorm().minCoeff(&j);
        match.push_back(static_cast<int>(j));
    }
    std::vector<int> sorted = match;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_TRUE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end())
        << "two true components matched one fitted component";
    return match;
}

// ------------------------------------------------------------------ Gaussian

TEST(Gaussian, DensityAndDistanceMatchTheFormula)
{
    const int d = 4;
    const MatrixXd cov = randomCovariance(d, 0.3, 3.0, 11);
    const VectorXd mean = normals(d, 1, 12).col(0);
    const Gaussian g(mean, cov);
    const MatrixXd x = 2.0 * normals(d, 25, 13);

    EXPECT_NEAR(g.logDeterminant(), std::log(cov.determinant()), 1e-12);
    EXPECT_LE((g.choleskyFactor() * g.choleskyFactor().transpose() - cov).norm(), 1e-12);
    const VectorXd batched = g.logDensities(x);
    const VectorXd distances = g.mahalanobisDistances(x);
    for (int i = 0; i < x.cols(); ++i) {
        const VectorXd diff = x.col(i) - mean;
        EXPECT_NEAR(g.mahalanobis(x.col(i)), diff.dot(cov.inverse() * diff), 1e-10);
        EXPECT_NEAR(distances(i), g.mahalanobis(x.col(i)), 1e-12);
        EXPECT_NEAR(g.logDensity(x.col(i)), referenceLogDensity(x.col(i), mean, cov), 1e-10);
        EXPECT_NEAR(batched(i), g.logDensity(x.col(i)), 1e-12);
    }
}

TEST(Gaussian, ManyGaussiansScoreManySamplesAsOneByOne)
{
    // 300 samples cross the batch chunks unevenly; the offset of 1000 tests
    // that shifting before the products keeps the cancellation harmless.
    const int d = 3;
    std::vector<Gaussian> g;
    for (int j = 0; j < 5; ++j)
        g.emplace_back((normals(d, 1, 50 + j).col(0).array() + 1000.0).matrix(),
                       randomCovariance(d, 0.01 * (j + 1), 2.0, 60 + j));
    const MatrixXd x = (3.0 * normals(d, 300, 70)).array() + 1000.0;
    const MatrixXd logD = logDensityMatrix(g, x);
    MatrixXd dist;
    const Eigen::VectorXi labels = nearestByMahalanobis(g, x, &dist);
    ASSERT_EQ(logD.rows(), 5);
    ASSERT_EQ(logD.cols(), 300);
    for (int i = 0; i < 300; ++i) {
        for (int j = 0; j < 5; ++j) {
            const double ref = referenceLogDensity(x.col(i), g[j].mean(), g[j].covariance());
            EXPECT_NEAR(logD(j, i), ref, 1e-9 * std::max(1.0, std::abs(ref)));
            EXPECT_NEAR(dist(j, i), g[j].mahalanobis(x.col(i)), 1e-9 * std::max(1.0, dist(j, i)));
        }
        Eigen::Index best = 0;
        dist.col(i).minCoeff(&best);
        EXPECT_EQ(labels(i), best);
    }
    const VectorXd one = g[2].logDensities(x);
    EXPECT_LE((one.transpose() - logD.row(2)).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Gaussian, RidgeIsAddedAndRescuesASingularCovariance)
{
    MatrixXd singular = MatrixXd::Zero(3, 3);
    singular(0, 0) = 1.0;
    EXPECT_THROW(Gaussian(VectorXd::Zero(3), singular), DataError);
    const Gaussian g(VectorXd::Zero(3), singular, 0.25);
    EXPECT_DOUBLE_EQ(g.covariance()(0, 0), 1.25);
    EXPECT_DOUBLE_EQ(g.covariance()(2, 2), 0.25);
    EXPECT_NEAR(g.logDeterminant(), std::log(1.25 * 0.25 * 0.25), 1e-12);
}

TEST(Gaussian, SymmetrisesFromTheLowerTriangle)
{
    MatrixXd lowerOnly(2, 2);
    lowerOnly << 2.0, 99.0,  // the upper entry is ignored
        0.5, 1.0;
    const Gaussian g(VectorXd::Zero(2), lowerOnly);
    EXPECT_DOUBLE_EQ(g.covariance()(0, 1), 0.5);
    EXPECT_DOUBLE_EQ(g.covariance()(1, 0), 0.5);
}

TEST(Gaussian, WeightedFitIsTheWeightedSampleMoments)
{
    const MatrixXd x = normals(3, 40, 21);
    VectorXd w(40);
    for (int i = 0; i < 40; ++i) w(i) = (i % 4 == 0) ? 0.0 : 0.1 * (1 + i % 7);
    const Gaussian g = weightedGaussian(x, w, 0.0);
    VectorXd mean = VectorXd::Zero(3);
    for (int i = 0; i < 40; ++i) mean += w(i) * x.col(i);
    mean /= w.sum();
    MatrixXd cov = MatrixXd::Zero(3, 3);
    for (int i = 0; i < 40; ++i) cov += w(i) * (x.col(i) - mean) * (x.col(i) - mean).transpose();
    cov /= w.sum();
    EXPECT_LE((g.mean() - mean).norm(), 1e-12);
    EXPECT_LE((g.covariance() - cov).norm(), 1e-12);
    // Scaling every weight changes nothing.
    EXPECT_LE((weightedGaussian(x, 7.0 * w, 0.0).covariance() - cov).norm(), 1e-12);
    EXPECT_THROW(weightedGaussian(x, VectorXd::Zero(40), 0.1), InvalidArgument);
    EXPECT_THROW(weightedGaussian(x, -w, 0.1), InvalidArgument);
    EXPECT_THROW(weightedGaussian(x, w.head(10), 0.1), InvalidArgument);
}

TEST(Gaussian, SamplesHaveTheDistributionsMoments)
{
    const MatrixXd cov = randomCovariance(3, 0.5, 2.0, 31);
    VectorXd mean(3);
    mean << 1.0, -2.0, 3.0;
    const MatrixXd x = Gaussian(mean, cov).sample(20000, 32);
    const Gaussian fit = weightedGaussian(x, VectorXd::Ones(x.cols()), 0.0);
    // σ/√n ≈ 0.01 per coordinate; covariance entries ≈ 2/√n ≈ 0.014.
    EXPECT_LE((fit.mean() - mean).norm(), 0.05);
    EXPECT_LE((fit.covariance() - cov).cwiseAbs().maxCoeff(), 0.08);
    EXPECT_EQ(Gaussian(mean, cov).sample(5, 9), Gaussian(mean, cov).sample(5, 9));
}

TEST(Gaussian, NearestByMahalanobisIsNotNearestByEuclid)
{
    // A is broad along x, B narrow: x = (4, 0) is Euclid-closer to B (2 vs
    // 4) but Mahalanobis-closer to A (16/100 vs 4).
    MatrixXd broad = MatrixXd::Identity(2, 2);
    broad(0, 0) = 100.0;
    std::vector<Gaussian> g{
        Gaussian(VectorXd::Zero(2), broad),
        Gaussian((VectorXd(2) << 6.0, 0.0).finished(), MatrixXd::Identity(2, 2))};
    MatrixXd x(2, 3);
    x << 4.0, 5.5, -3.0,  //
        0.0, 0.0, 0.0;
    MatrixXd d;
    const Eigen::VectorXi labels = nearestByMahalanobis(g, x, &d);
    EXPECT_EQ(labels(0), 0);
    EXPECT_EQ(labels(1), 1);  // A: 0.3025, B: 0.25
    EXPECT_EQ(labels(2), 0);
    EXPECT_NEAR(d(0, 0), 0.16, 1e-12);
    EXPECT_NEAR(d(1, 0), 4.0, 1e-12);
    EXPECT_THROW(nearestByMahalanobis({}, x), InvalidArgument);
    EXPECT_THROW(nearestByMahalanobis(g, MatrixXd::Zero(3, 2)), InvalidArgument);

    const MatrixXd logD = logDensityMatrix(g, x);
    ASSERT_EQ(logD.rows(), 2);
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(logD(j, i), g[j].logDensity(x.col(i)), 1e-12);
}

TEST(Gaussian, InvalidInputsThrow)
{
    EXPECT_THROW(Gaussian(VectorXd(0), MatrixXd(0, 0)), InvalidArgument);
    EXPECT_THROW(Gaussian(VectorXd::Zero(2), MatrixXd::Identity(3, 3)), InvalidArgument);
    EXPECT_THROW(Gaussian(VectorXd::Zero(2), MatrixXd::Identity(2, 2), -1.0), InvalidArgument);
    VectorXd nanMean = VectorXd::Zero(2);
    nanMean(1) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(Gaussian(nanMean, MatrixXd::Identity(2, 2)), InvalidArgument);
    const Gaussian g(VectorXd::Zero(2), MatrixXd::Identity(2, 2));
    EXPECT_THROW(g.logDensity(VectorXd::Zero(3)), InvalidArgument);
    VectorXd out(4);
    EXPECT_THROW(g.logDensities(MatrixXd::Zero(2, 5), out), InvalidArgument);
}

// ---------------------------------------------------------------------- GMM

class GmmRecovery : public ::testing::TestWithParam<int> {};

TEST_P(GmmRecovery, RecoversThreeWellSeparatedComponents)
{
    const int dims = GetParam();
    const Truth truth = threeSeparated(dims);
    std::vector<int> labels;
    const MatrixXd x = drawMixture(truth, 3000, 40 + dims, &labels);

    GmmOptions o;
    o.k = 3;
    o.restarts = 3;
    o.seed = 5;
    const GmmFit fit = fitGmm(x, o);
    ASSERT_EQ(fit.model.components(), 3);
    ASSERT_EQ(fit.model.dims(), dims);
    EXPECT_NEAR(fit.model.weights().sum(), 1.0, 1e-12);
    EXPECT_TRUE(fit.converged);
    EXPECT_EQ(fit.reseeds, 0);

    const std::vector<int> match = matchComponents(fit.model.means(), truth.means);
    const std::vector<MatrixXd> covs = fit.model.covariances();
    for (int c = 0; c < 3; ++c) {
        const int j = match[static_cast<std::size_t>(c)];
        // Against the sample moments of the true cluster (ridge included):
        // at 12 apart only a rare tail sample has a cross-responsibility
        // above 1e-6; allowing 0.1 samples' worth in all, at distance 12,
        // the weights may move by 0.1 / 3000, the means by 0.1 · 12 / 600
        // and the covariances by 0.1 · 12² / 600.
        VectorXd member(x.cols());
        for (int i = 0; i < x.cols(); ++i) member(i) = labels[static_cast<std::size_t>(i)] == c;
        const Gaussian sample = weightedGaussian(x, member, o.regularisation * meanVariance(x));
        EXPECT_LE((fit.model.means().col(j) - sample.mean()).norm(), 2e-3);
        EXPECT_LE((covs[static_cast<std::size_t>(j)] - sample.covariance()).norm(), 0.025);
        EXPECT_NEAR(fit.model.weights()(j), truth.weights(c), 3.5e-5);  // counts are exact
        // Against the truth: the sample mean of n >= 600 draws is within
        // √(2/600) ≈ 0.06 per coordinate (1 s.d.), the covariance entries
        // within about 2/√600 ≈ 0.08; the bounds are about 5 s.d.
        EXPECT_LE((fit.model.means().col(j) - truth.means[static_cast<std::size_t>(c)]).norm(),
                  0.3 * std::sqrt(dims / 2.0));
        EXPECT_LE(
            (covs[static_cast<std::size_t>(j)] - truth.covariances[static_cast<std::size_t>(c)])
                .cwiseAbs()
                .maxCoeff(),
            0.4);
    }
    // Every sample is assigned (by Mahalanobis) to its true component.
    const Eigen::VectorXi assigned = fit.model.assign(x);
    for (int i = 0; i < x.cols(); ++i)
        ASSERT_EQ(assigned(i),
                  match[static_cast<std::size_t>(labels[static_cast<std::size_t>(i)])]);
}

INSTANTIATE_TEST_SUITE_P(Dims, GmmRecovery, ::testing::Values(2, 5));

// Four overlapping components: EM needs many iterations.
MatrixXd overlapping(std::uint64_t seed)
{
    Truth t;
    t.weights = VectorXd::Constant(4, 0.25);
    for (int c = 0; c < 4; ++c) {
        t.means.push_back((VectorXd(2) << 1.5 * c, (c % 2) * 1.5).finished());
        t.covariances.push_back(randomCovariance(2, 0.3, 1.5, seed + c));
    }
    return drawMixture(t, 800, seed, nullptr);
}

TEST(Gmm, LogLikelihoodNeverDecreasesAndMatchesTheModel)
{
    const MatrixXd x = overlapping(300);
    GmmOptions o;
    o.k = 4;
    o.restarts = 2;
    o.tolerance = 1e-9;
    o.maxIterations = 400;
    std::vector<std::vector<double>> seen(2);
    const GmmFit fit = fitGmm(x, o, [&](int restart, int iteration, double ll) {
        ASSERT_EQ(static_cast<int>(seen[static_cast<std::size_t>(restart)].size()), iteration);
        seen[static_cast<std::size_t>(restart)].push_back(ll);
    });
    ASSERT_GE(fit.history.size(), 10u);  // a real EM run, not one step
    EXPECT_EQ(fit.reseeds, 0);
    for (std::size_t i = 1; i < fit.history.size(); ++i)
        EXPECT_GE(fit.history[i], fit.history[i - 1] - 1e-9 * std::abs(fit.history[i - 1]))
            << "at iteration " << i;
    EXPECT_GT(fit.history.back(), fit.history.front() + 1.0);
    EXPECT_EQ(fit.history.back(), fit.logLikelihood);
    EXPECT_EQ(static_cast<int>(fit.history.size()) - 1, fit.iterations);
    EXPECT_EQ(seen[static_cast<std::size_t>(fit.restart)], fit.history);
    EXPECT_NEAR(fit.model.logLikelihood(x), fit.logLikelihood, 1e-9 * std::abs(fit.logLikelihood));

    // Log densities from the textbook formula; responsibilities sum to 1.
    const VectorXd logp = fit.model.logDensities(x);
    const MatrixXd resp = fit.model.responsibilities(x);
    for (int i = 0; i < x.cols(); i += 37) {
        double p = 0.0;
        for (int j = 0; j < 4; ++j)
            p += fit.model.weights()(j) *
                 std::exp(referenceLogDensity(x.col(i), fit.model.gaussians()[j].mean(),
                                              fit.model.gaussians()[j].covariance()));
        EXPECT_NEAR(logp(i), std::log(p), 1e-10);
        EXPECT_NEAR(resp.col(i).sum(), 1.0, 1e-12);
        for (int j = 0; j < 4; ++j)
            EXPECT_NEAR(resp(j, i),
                        fit.model.weights()(j) *
                            std::exp(fit.model.gaussians()[j].logDensity(x.col(i))) / p,
                        1e-10);
    }
}

TEST(Gmm, RestartsPickTheBestAndAreIndependentOfTheirCount)
{
    const MatrixXd x = overlapping(500);
    GmmOptions o;
    o.k = 6;  // more components than the data has: many local optima
    o.restarts = 8;
    o.maxIterations = 60;
    o.seed = 3;
    const GmmFit fit = fitGmm(x, o);
    test::expectTheBestRestartWon(fit, 8);

    o.restarts = 3;
    const GmmFit fewer = fitGmm(x, o);
    for (std::size_t r = 0; r < 3; ++r)
        EXPECT_EQ(fewer.restartLogLikelihoods[r], fit.restartLogLikelihoods[r]);
    const GmmFit again = fitGmm(x, o);
    EXPECT_EQ(again.model.means(), fewer.model.means());
    EXPECT_EQ(again.history, fewer.history);
}

TEST(Gmm, SingleComponentIsTheSampleGaussianEvenFarFromTheOrigin)
{
    // The M step's moments are taken about the data mean: an offset of 1e4
    // must not cost precision against the centred two-pass estimate.
    const MatrixXd x = (normals(4, 500, 91).array() * 0.01 + 1e4).matrix();
    GmmOptions o;
    o.k = 1;
    o.restarts = 1;
    const GmmFit fit = fitGmm(x, o);
    const Gaussian ref =
        weightedGaussian(x, VectorXd::Ones(500), o.regularisation * meanVariance(x));
    EXPECT_LE((fit.model.means().col(0) - ref.mean()).norm(), 1e-10);
    EXPECT_LE((fit.model.covariances()[0] - ref.covariance()).norm(),
              1e-9 * ref.covariance().norm());
    EXPECT_NEAR(fit.logLikelihood, ref.logDensities(x).sum(), 1e-9 * std::abs(fit.logLikelihood));
}

TEST(Gmm, DuplicatePointsMakeARidgeSizedComponent)
{
    // Two Gaussian clusters and 60 copies of one point far from both.
    Truth t = threeSeparated(2);
    MatrixXd x = drawMixture(t, 400, 61, nullptr);
    const VectorXd point = (VectorXd(2) << -15.0, -15.0).finished();
    x.conservativeResize(Eigen::NoChange, x.cols() + 60);
    x.rightCols(60).colwise() = point;

    GmmOptions o;
    o.k = 4;
    o.restarts = 2;
    const GmmFit fit = fitGmm(x, o);
    ASSERT_TRUE(std::isfinite(fit.logLikelihood));
    Eigen::Index j = 0;
    (fit.model.means().colwise() - point).colwise().norm().minCoeff(&j);
    EXPECT_LE((fit.model.means().col(j) - point).norm(), 1e-9);
    EXPECT_NEAR(fit.model.weights()(j), 60.0 / x.cols(), 1e-9);
    // Zero spread plus the ridge: regularisation · mean variance of the data.
    const double ridge = o.regularisation * meanVariance(x);
    EXPECT_LE(
        (fit.model.covariances()[static_cast<std::size_t>(j)] - ridge * MatrixXd::Identity(2, 2))
            .norm(),
        1e-6 * ridge);
}

TEST(Gmm, FewerDistinctPointsThanComponentsStillFits)
{
    MatrixXd x(2, 40);
    for (int i = 0; i < 40; ++i) x.col(i) = (i % 2 == 0) ? VectorXd::Zero(2) : VectorXd::Ones(2);
    GmmOptions o;
    o.k = 3;
    o.restarts = 2;
    const GmmFit fit = fitGmm(x, o);
    EXPECT_TRUE(std::isfinite(fit.logLikelihood));
    EXPECT_NEAR(fit.model.weights().sum(), 1.0, 1e-12);
    const Eigen::VectorXi labels = fit.model.assign(x);
    for (int i = 2; i < 40; ++i) EXPECT_EQ(labels(i), labels(i % 2));
    EXPECT_NE(labels(0), labels(1));
}

TEST(Gmm, StarvedComponentIsReseededAtTheWorstExplainedSample)
{
    // Three clusters and a far group of 8: with minOccupancy 20 a component
    // covering the group never holds enough responsibility, so components
    // keep being re-seeded. EM is deterministic, so the fit stopped one M
    // step earlier is the model whose worst-explained sample the next
    // re-seed must use.
    Truth t = threeSeparated(2);
    MatrixXd x = drawMixture(t, 400, 71, nullptr);
    x.conservativeResize(Eigen::NoChange, x.cols() + 8);
    x.rightCols(8) = (0.3 * normals(2, 8, 72)).colwise() + VectorXd::Constant(2, 40.0);

    GmmOptions o;
    o.k = 4;
    o.restarts = 1;
    o.minOccupancy = 20.0;
    o.maxIterations = 1;
    GmmFit before = fitGmm(x, o);
    bool checked = false;
    for (int m = 2; m <= 8 && !checked; ++m) {
        o.maxIterations = m;
        const GmmFit after = fitGmm(x, o);
        EXPECT_FALSE(after.converged);  // a re-seed is never taken for convergence
        if (after.reseeds == before.reseeds + 1) {
            Eigen::Index worst = 0;
            before.model.logDensities(x).minCoeff(&worst);
            int found = -1;
            for (int j = 0; j < 4; ++j)
                if (after.model.means().col(j) == x.col(worst)) found = j;
            ASSERT_GE(found, 0) << "no component sits on the worst-explained sample " << worst;
            // It carries one sample's worth of weight.
            EXPECT_GT(after.model.weights()(found), 0.5 / x.cols());
            EXPECT_LT(after.model.weights()(found), 2.0 / x.cols());
            checked = true;
        }
        before = after;
    }
    EXPECT_TRUE(checked) << "no M step re-seeded exactly one component";
}

TEST(Gmm, InvalidInputsThrow)
{
    const MatrixXd x = normals(2, 30, 81);
    GmmOptions o;
    o.k = 2;
    o.restarts = 1;
    GmmOptions bad = o;
    bad.k = 31;
    EXPECT_THROW(fitGmm(x, bad), DataError);
    EXPECT_THROW(fitGmm(MatrixXd::Ones(2, 30), o), DataError);  // zero variance
    MatrixXd nan = x;
    nan(1, 7) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(fitGmm(nan, o), InvalidArgument);
    MatrixXd inf = x;
    inf(0, 3) = std::numeric_limits<double>::infinity();
    EXPECT_THROW(fitGmm(inf, o), InvalidArgument);
    EXPECT_THROW(fitGmm(MatrixXd(0, 30), o), InvalidArgument);
    for (auto change : std::vector<void (*)(GmmOptions&)>{
             [](GmmOptions& b) { b.k = 0; }, [](GmmOptions& b) { b.maxIterations = 0; },
             [](GmmOptions& b) { b.restarts = 0; }, [](GmmOptions& b) { b.tolerance = -1.0; },
             [](GmmOptions& b) { b.regularisation = -1e-3; },
             [](GmmOptions& b) { b.kmeansIterations = 0; },
             [](GmmOptions& b) { b.minOccupancy = -1.0; }}) {
        bad = o;
        change(bad);
        EXPECT_THROW(fitGmm(x, bad), InvalidArgument);
    }
    const GmmFit fit = fitGmm(x, o);
    EXPECT_THROW(fit.model.logLikelihood(MatrixXd::Zero(3, 4)), InvalidArgument);
    EXPECT_THROW(GaussianMixture(VectorXd::Constant(2, 0.4), fit.model.gaussians()),
                 InvalidArgument);
}

}  // namespace
}  // namespace hf::stats
