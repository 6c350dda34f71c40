#include "hierface/speech2face/knn_regression.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace hf::speech2face {

namespace {

constexpr Eigen::Index kQueryBlock = 256;  // input frames per matrix product
constexpr Eigen::Index kFrameChunk = 1024; // training frames per product: its distance block stays in cache

// Screening state of one input frame: its k best float distances so far (a
// max-heap) and every frame that may still be a true neighbour.
struct Screen {
    std::vector<std::pair<float, int>> best;        // heap on .first, largest on top
    std::vector<std::pair<float, int>> candidates;  // float distance, index
    float margin = 0;                               // 2 × the rounding-error bound

    float threshold() const { return best.front().first + margin; }

    void offer(float d, int i, size_t k)
    {
        if (best.size() < k) {
            best.emplace_back(d, i);
            std::push_heap(best.begin(), best.end());
            candidates.emplace_back(d, i);
            return;
        }
        if (d > threshold()) return;
        candidates.emplace_back(d, i);
        if (d < best.front().first) {
            std::pop_heap(best.begin(), best.end());
            best.back() = {d, i};
            std::push_heap(best.begin(), best.end());
        }
        // The threshold only falls: drop what it has left behind now and then.
        if (candidates.size() > 8 * k + 256) prune();
    }

    void prune()
    {
        const float t = threshold();
        candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                        [t](const std::pair<float, int>& c) { return c.first > t; }),
                         candidates.end());
    }
};

}  // namespace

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
    if (!speech_.allFinite()) throw DataError("k-NN regression: a training frame's speech is not finite.");
    mean_ = speech_.colwise().mean();
    const Eigen::RowVectorXd sd = ((speech_.rowwise() - mean_).colwise().squaredNorm() / double(speech_.rows())).cwiseSqrt();
    invSd_ = sd.unaryExpr([](double v) { return v > 1e-12 ? 1.0 / v : 1.0; });
    const Eigen::MatrixXd standard = (speech_.rowwise() - mean_).array().rowwise() * invSd_.array();
    const Eigen::MatrixXf single = standard.cast<float>();
    screen_ = -2.0f * single;  // exact: a power of two
    screenNorm_ = single.cast<double>().rowwise().squaredNorm().cast<float>();
    maxNorm_ = standard.rowwise().norm().maxCoeff();
    speech_ = standard.transpose();
}

Eigen::MatrixXi KnnRegression::neighbours(const Eigen::MatrixXd& speech) const
{
    const Eigen::Index S = speech_.rows(), N = speech_.cols(), T = speech.rows();
    if (speech.cols() != S)
        throw InvalidArgument("k-NN regression takes " + std::to_string(S) + " speech values per frame.");
    if (!speech.allFinite()) throw InvalidArgument("k-NN regression: an input frame's speech is not finite.");
    const size_t k = static_cast<size_t>(k_);
    // Rounding-error bound of a float32 distance |x|² − 2 q·x against the
    // exact one of the double vectors: storing x and q in float (2u each),
    // the S-term dot product (S·u), the norm and the final sum (u each),
    // all relative to |x|² + 2|x||q| <= R² + 2R|q|; u = 2⁻²⁴. With 8 for 6
    // and 10 % spare it holds for any summation order of the product.
    const double u = std::ldexp(1.0, -24), c = 1.1 * (double(S) + 8.0) * u;

    Eigen::MatrixXi out(T, k_);
    std::vector<Screen> screens;
    std::vector<std::pair<double, int>> ranked;
    for (Eigen::Index b = 0; b < T; b += kQueryBlock) {
        const Eigen::Index n = std::min(kQueryBlock, T - b);
        const Eigen::MatrixXd q = ((speech.middleRows(b, n).rowwise() - mean_).array().rowwise() * invSd_.array()).transpose();
        const Eigen::MatrixXf qf = q.cast<float>();  // S × n
        screens.assign(static_cast<size_t>(n), Screen{});
        for (Eigen::Index i = 0; i < n; ++i) {
            const double qn = q.col(i).norm();
            const double m = 2.0 * c * (maxNorm_ * maxNorm_ + 2.0 * maxNorm_ * qn);
            // Beyond float range the screen says nothing: every frame stays.
            screens[static_cast<size_t>(i)].margin =
                m < 1e30 && qn < 1e15 ? static_cast<float>(m) : std::numeric_limits<float>::infinity();
        }
        Eigen::MatrixXf d(kFrameChunk, n);
        for (Eigen::Index f = 0; f < N; f += kFrameChunk) {
            const Eigen::Index m = std::min(kFrameChunk, N - f);
            d.topRows(m).noalias() = screen_.middleRows(f, m) * qf;
            d.topRows(m).colwise() += screenNorm_.segment(f, m);
            for (Eigen::Index i = 0; i < n; ++i) {
                Screen& s = screens[static_cast<size_t>(i)];
                const float* col = d.col(i).data();
                for (Eigen::Index r = 0; r < m; ++r) s.offer(col[r], static_cast<int>(f + r), k);
            }
        }
        // Every true neighbour is within the margin of the k-th float
        // distance; rank the survivors by exact distance.
        for (Eigen::Index i = 0; i < n; ++i) {
            Screen& s = screens[static_cast<size_t>(i)];
            s.prune();
            ranked.clear();
            for (const auto& cand : s.candidates)
                ranked.emplace_back((speech_.col(cand.second) - q.col(i)).squaredNorm(), cand.second);
            std::partial_sort(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(k), ranked.end());
            for (size_t j = 0; j < k; ++j) out(b + i, static_cast<Eigen::Index>(j)) = ranked[j].second;
        }
    }
    return out;
}

Eigen::MatrixXd KnnRegression::predict(const Eigen::MatrixXd& speech) const
{
    const Eigen::MatrixXi nn = neighbours(speech);
    Eigen::MatrixXd out(speech.rows(), appearance_.cols());
    for (Eigen::Index t = 0; t < nn.rows(); ++t) {
        Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(appearance_.cols());
        for (Eigen::Index j = 0; j < nn.cols(); ++j) sum += appearance_.row(nn(t, j));
        out.row(t) = sum / double(k_);
    }
    return out;
}

}  // namespace hf::speech2face
