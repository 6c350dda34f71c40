// lib/stats MLP: it must learn a known non-linear function far better than
// the best linear fit, keep the network of its best held-out epoch, give
// each row the same output whatever rows surround it, and refuse bad input.
#include "hierface/core/error.hpp"
#include "hierface/stats/mlp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>

using namespace hf;
using namespace hf::stats;

namespace {

// y = (sin 2x₀ + x₁², x₀·x₁) + noise of s.d. 0.05, x uniform in [−1.5, 1.5]².
void sample(int n, std::uint64_t seed, Eigen::MatrixXf& x, Eigen::MatrixXf& y)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(-1.5f, 1.5f);
    std::normal_distribution<float> noise(0.0f, 0.05f);
    x.resize(n, 2);
    y.resize(n, 2);
    for (int i = 0; i < n; ++i) {
        x(i, 0) = u(rng);
        x(i, 1) = u(rng);
        y(i, 0) = std::sin(2.0f * x(i, 0)) + x(i, 1) * x(i, 1) + noise(rng);
        y(i, 1) = x(i, 0) * x(i, 1) + noise(rng);
    }
}

double mse(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) { return (a - b).squaredNorm() / double(a.rows()); }

}  // namespace

TEST(Mlp, LearnsANonLinearFunctionFarBetterThanALinearFit)
{
    Eigen::MatrixXf x, y, xv, yv, xt, yt;
    sample(3000, 1, x, y);
    sample(500, 2, xv, yv);
    sample(1000, 3, xt, yt);
    MlpOptions o;
    o.hidden = {32, 32};
    o.maxEpochs = 60;
    o.batch = 64;
    o.learningRate = 3e-3;
    o.patience = 6;
    const MlpFit fit = trainMlp(x, y, xv, yv, o);
    ASSERT_EQ(fit.net.inputDims(), 2);
    ASSERT_EQ(fit.net.outputDims(), 2);

    // Best linear (affine) least-squares fit, the floor a network must beat.
    Eigen::MatrixXd a(x.rows(), 3);
    a << x.cast<double>(), Eigen::VectorXd::Ones(x.rows());
    const Eigen::MatrixXd w = a.colPivHouseholderQr().solve(y.cast<double>());
    Eigen::MatrixXd at(xt.rows(), 3);
    at << xt.cast<double>(), Eigen::VectorXd::Ones(xt.rows());
    const double linear = mse((at * w).cast<float>(), yt);
    const double net = mse(fit.net.predict(xt), yt);
    EXPECT_GT(linear, 0.3);  // the function is far from linear
    EXPECT_LT(net, 0.05) << "linear fit " << linear;
    EXPECT_LT(net, linear / 10.0);

    // Training error falls; the kept network is the best held-out epoch's.
    ASSERT_GE(fit.history.size(), 2u);
    EXPECT_LT(fit.history.back().trainLoss, fit.history.front().trainLoss / 3.0);
    double best = 1e300;
    int bestEpoch = 0;
    for (const auto& e : fit.history)
        if (e.validationLoss < best) best = e.validationLoss, bestEpoch = e.epoch;
    EXPECT_EQ(fit.bestEpoch, bestEpoch);
    EXPECT_DOUBLE_EQ(fit.bestValidationLoss, best);
    EXPECT_NEAR(mse(fit.net.predict(xv), yv), best, 1e-4 * (1.0 + best));
}

TEST(Mlp, ARowsOutputDoesNotDependOnTheRowsAroundIt)
{
    Eigen::MatrixXf x, y;
    sample(400, 4, x, y);
    MlpOptions o;
    o.hidden = {16};
    o.maxEpochs = 3;
    const Mlp net = trainMlp(x, y, {}, {}, o).net;
    const Eigen::MatrixXf all = net.predict(x);
    for (int r : {0, 7, 399}) EXPECT_EQ(net.predict(x.middleRows(r, 1)), all.middleRows(r, 1));
    EXPECT_EQ(net.predict(x.middleRows(5, 30)), all.middleRows(5, 30));
}

TEST(Mlp, SameSeedSameNetworkOtherSeedOtherNetwork)
{
    Eigen::MatrixXf x, y;
    sample(300, 5, x, y);
    MlpOptions o;
    o.hidden = {8};
    o.maxEpochs = 2;
    const Eigen::MatrixXf a = trainMlp(x, y, {}, {}, o).net.predict(x);
    EXPECT_EQ(trainMlp(x, y, {}, {}, o).net.predict(x), a);
    o.seed = 2;
    EXPECT_NE(trainMlp(x, y, {}, {}, o).net.predict(x), a);
}

TEST(Mlp, RefusesBadInputAndInconsistentLayers)
{
    Eigen::MatrixXf x, y;
    sample(50, 6, x, y);
    MlpOptions o;
    EXPECT_THROW(trainMlp(x, y.topRows(10), {}, {}, o), InvalidArgument);
    Eigen::MatrixXf bad = x;
    bad(3, 1) = std::nanf("");
    EXPECT_THROW(trainMlp(bad, y, {}, {}, o), InvalidArgument);
    EXPECT_THROW(trainMlp(x, y, x.leftCols(1), y, o), InvalidArgument);
    o.hidden = {};
    EXPECT_THROW(trainMlp(x, y, {}, {}, o), InvalidArgument);

    MlpLayer a{Eigen::MatrixXf::Ones(4, 2), Eigen::VectorXf::Zero(4)}, b{Eigen::MatrixXf::Ones(1, 3), Eigen::VectorXf::Zero(1)};
    EXPECT_THROW(Mlp({a, b}), InvalidArgument);  // 4 outputs into 3 inputs
    const Mlp ok({a, MlpLayer{Eigen::MatrixXf::Ones(1, 4), Eigen::VectorXf::Zero(1)}});
    EXPECT_THROW(ok.predict(Eigen::MatrixXf::Ones(2, 3)), InvalidArgument);
    // ReLU on the hidden layer: negative sums give zero, the output is linear.
    EXPECT_FLOAT_EQ(ok.predict((Eigen::MatrixXf(1, 2) << 1, 2).finished())(0, 0), 12.0f);
    EXPECT_FLOAT_EQ(ok.predict((Eigen::MatrixXf(1, 2) << -1, -2).finished())(0, 0), 0.0f);
}
