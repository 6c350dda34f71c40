// lib/speech2face KnnRegression: its float32-screened search must return
// exactly the k nearest training frames of an exhaustive search (here in
// long double on the raw data, standardised independently), ties to the
// lower index, including where float32 cannot tell the candidates apart.
#include "hierface/core/error.hpp"
#include "hierface/speech2face/knn_regression.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

using hf::speech2face::KnnRegression;

namespace {

// Exhaustive reference: squared standardised distances (population s.d.,
// constant columns left unscaled, as the class documents) of one query to
// every training frame.
std::vector<long double> referenceDistances(const Eigen::MatrixXd& train, const Eigen::RowVectorXd& query)
{
    const Eigen::Index N = train.rows(), S = train.cols();
    std::vector<long double> mean(S, 0.0L), scale(S, 0.0L), d(N, 0.0L);
    for (Eigen::Index j = 0; j < S; ++j) {
        for (Eigen::Index i = 0; i < N; ++i) mean[j] += train(i, j);
        mean[j] /= N;
        long double v = 0;
        for (Eigen::Index i = 0; i < N; ++i) v += (train(i, j) - mean[j]) * (train(i, j) - mean[j]);
        const long double sd = std::sqrt(v / N);
        scale[j] = sd > 1e-12L ? 1.0L / sd : 1.0L;
    }
    for (Eigen::Index i = 0; i < N; ++i)
        for (Eigen::Index j = 0; j < S; ++j) {
            const long double e = (train(i, j) - query(j)) * scale[j];
            d[i] += e * e;
        }
    return d;
}

// Checks that `found` (nearest first) are k smallest reference distances:
// ordered, none outside farther than the farthest inside (to a relative
// 1e-9 of double rounding), and that predict() averages their rows.
void expectExactNeighbours(const KnnRegression& knn, const Eigen::MatrixXd& train, const Eigen::MatrixXd& appearance,
                           const Eigen::MatrixXd& queries)
{
    const Eigen::MatrixXi nn = knn.neighbours(queries);
    const Eigen::MatrixXd pred = knn.predict(queries);
    ASSERT_EQ(nn.rows(), queries.rows());
    ASSERT_EQ(nn.cols(), knn.k());
    for (Eigen::Index t = 0; t < queries.rows(); ++t) {
        const auto d = referenceDistances(train, queries.row(t));
        std::vector<bool> inside(d.size(), false);
        long double farthest = 0;
        for (Eigen::Index j = 0; j < nn.cols(); ++j) {
            const int i = nn(t, j);
            ASSERT_GE(i, 0);
            ASSERT_LT(i, train.rows());
            ASSERT_FALSE(inside[i]) << "frame " << i << " returned twice";
            inside[i] = true;
            if (j > 0) {
                EXPECT_LE(d[nn(t, j - 1)], d[i] * (1 + 1e-9L)) << "query " << t << " not nearest first";
            }
            farthest = std::max(farthest, d[i]);
        }
        for (size_t i = 0; i < d.size(); ++i) {
            if (!inside[i]) {
                ASSERT_GE(d[i] * (1 + 1e-9L), farthest) << "query " << t << " misses frame " << i;
            }
        }
        Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(appearance.cols());
        for (Eigen::Index j = 0; j < nn.cols(); ++j) sum += appearance.row(nn(t, j));
        EXPECT_EQ(pred.row(t), sum / double(knn.k())) << "query " << t;
    }
}

Eigen::MatrixXd gaussian(Eigen::Index rows, Eigen::Index cols, std::mt19937_64& rng, double sd = 1.0)
{
    std::normal_distribution<double> n(0.0, sd);
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = n(rng);
    return m;
}

}  // namespace

// More queries than one product block and more frames than one screening
// chunk, columns of very different scales (standardisation matters).
TEST(KnnRegression, EqualsAnExhaustiveSearch)
{
    std::mt19937_64 rng(11);
    Eigen::MatrixXd train = gaussian(2600, 27, rng);
    for (Eigen::Index j = 0; j < train.cols(); ++j) train.col(j) = train.col(j) * double(j + 1) + Eigen::VectorXd::Constant(train.rows(), 3.0 * j);
    const Eigen::MatrixXd appearance = gaussian(train.rows(), 4, rng);
    Eigen::MatrixXd queries = gaussian(300, 27, rng);
    for (Eigen::Index j = 0; j < queries.cols(); ++j) queries.col(j) = queries.col(j) * double(j + 1) + Eigen::VectorXd::Constant(queries.rows(), 3.0 * j);
    queries.topRows(20) = train.middleRows(100, 20);  // queries that are training frames
    const KnnRegression knn(train, appearance, 10);
    expectExactNeighbours(knn, train, appearance, queries);
    // A training frame is its own nearest neighbour.
    const Eigen::MatrixXi nn = knn.neighbours(queries.topRows(20));
    for (Eigen::Index t = 0; t < 20; ++t) EXPECT_EQ(nn(t, 0), 100 + t);
}

// A tight cluster far from the mean: float32 distances of its frames to a
// query inside it differ by far less than their rounding error, so only
// the exact ranking can order them.
TEST(KnnRegression, ExactWhereFloatCannotSeparateTheFrames)
{
    std::mt19937_64 rng(5);
    Eigen::MatrixXd train = gaussian(1500, 12, rng);
    train.bottomRows(200) = gaussian(200, 12, rng, 1e-4).array() + 50.0;
    const Eigen::MatrixXd appearance = gaussian(train.rows(), 3, rng);
    const Eigen::MatrixXd queries = gaussian(40, 12, rng, 1e-4).array() + 50.0;
    const KnnRegression knn(train, appearance, 7);
    expectExactNeighbours(knn, train, appearance, queries);
}

TEST(KnnRegression, TiesGoToTheLowerIndex)
{
    std::mt19937_64 rng(3);
    Eigen::MatrixXd train = gaussian(50, 4, rng);
    train.row(31) = train.row(7);
    train.row(12) = train.row(7);
    const Eigen::MatrixXd appearance = gaussian(train.rows(), 2, rng);
    const KnnRegression one(train, appearance, 1), three(train, appearance, 3);
    const Eigen::MatrixXi a = one.neighbours(train.row(31)), b = three.neighbours(train.row(31));
    EXPECT_EQ(a(0, 0), 7);
    EXPECT_EQ(b(0, 0), 7);
    EXPECT_EQ(b(0, 1), 12);
    EXPECT_EQ(b(0, 2), 31);
}

TEST(KnnRegression, RefusesBadInput)
{
    std::mt19937_64 rng(1);
    const Eigen::MatrixXd train = gaussian(20, 3, rng), appearance = gaussian(20, 2, rng);
    EXPECT_THROW(KnnRegression(train, appearance, 0), hf::InvalidArgument);
    EXPECT_THROW(KnnRegression(train, appearance, 21), hf::DataError);
    EXPECT_THROW(KnnRegression(train, appearance.topRows(19), 2), hf::InvalidArgument);
    Eigen::MatrixXd bad = train;
    bad(4, 1) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(KnnRegression(bad, appearance, 2), hf::DataError);
    const KnnRegression knn(train, appearance, 2);
    EXPECT_THROW(knn.predict(Eigen::MatrixXd::Zero(3, 4)), hf::InvalidArgument);
    EXPECT_THROW(knn.predict(bad.topRows(5)), hf::InvalidArgument);
}
