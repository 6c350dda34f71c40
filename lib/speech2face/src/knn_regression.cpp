#include "hierface/speech2face/knn_regression.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <numeric>

namespace hf::speech2face {

KnnRegression::KnnRegression(const std::vector<Utterance>& utterances, int k) : k_(k)
{
    stackValidFrames(utterances, &speech_, &appearance_);
    prepare();
}

KnnRegression::KnnRegression(Eigen::MatrixXd speech, Eigen::MatrixXd appearance, int k)
    : k_(k), speech_(std::move(speech)), appearance_(std::move(appearance))
{
    if (speech_.rows() != appearance_.rows()) throw InvalidArgument("k-NN regression: speech and appearance rows differ.");
    prepare();
}

void KnnRegression::prepare()
{
    if (k_ < 1) throw InvalidArgument("k-NN regression needs k >= 1.");
    if (speech_.rows() < k_) throw DataError("k-NN regression needs at least k training frames.");
    mean_ = speech_.colwise().mean();
    const Eigen::RowVectorXd sd = ((speech_.rowwise() - mean_).colwise().squaredNorm() / double(speech_.rows())).cwiseSqrt();
    invSd_ = sd.unaryExpr([](double v) { return v > 1e-12 ? 1.0 / v : 1.0; });
    speech_ = (speech_.rowwise() - mean_).array().rowwise() * invSd_.array();
    speechNorm_ = speech_.rowwise().squaredNorm();
}

Eigen::MatrixXd KnnRegression::predict(const Eigen::MatrixXd& speech) const
{
    if (speech.cols() != speech_.cols())
        throw InvalidArgument("k-NN regression takes " + std::to_string(speech_.cols()) + " speech values per frame.");
    const Eigen::Index T = speech.rows(), N = speech_.rows();
    Eigen::MatrixXd out(T, appearance_.cols());
    constexpr Eigen::Index kBlock = 256;  // query frames per distance block
    std::vector<int> order(static_cast<size_t>(N));
    for (Eigen::Index b = 0; b < T; b += kBlock) {
        const Eigen::Index n = std::min(kBlock, T - b);
        const Eigen::MatrixXd q = (speech.middleRows(b, n).rowwise() - mean_).array().rowwise() * invSd_.array();
        // |q − x|² = |x|² − 2 q·x (+ |q|², the same for every x).
        Eigen::MatrixXd d = -2.0 * q * speech_.transpose();
        d.rowwise() += speechNorm_.transpose();
        for (Eigen::Index i = 0; i < n; ++i) {
            std::iota(order.begin(), order.end(), 0);
            std::nth_element(order.begin(), order.begin() + (k_ - 1), order.end(),
                             [&](int a, int c) { return d(i, a) < d(i, c); });
            Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(appearance_.cols());
            for (int j = 0; j < k_; ++j) sum += appearance_.row(order[static_cast<size_t>(j)]);
            out.row(b + i) = sum / double(k_);
        }
    }
    return out;
}

}  // namespace hf::speech2face
