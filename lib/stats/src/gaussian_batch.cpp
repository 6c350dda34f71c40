// Many samples against many Gaussians as matrix products: stacked inverse
// factors for distances and densities, weighted moments for the M steps.
#include "gaussian_internal.hpp"
#include "hierface/core/error.hpp"

#include <algorithm>
#include <limits>
#include <string>

namespace hf::stats {

namespace detail {

namespace {

// Columns per product: the kD × chunk result stays in the L2 cache for the
// HMM's k = 120, D = 12 while the product is still a wide GEMM.
constexpr Eigen::Index kChunk = 128;
// Columns per moment product (chunk × D(D+1)/2 products buffer).
constexpr Eigen::Index kMomentChunk = 1024;

}  // namespace

void stackedMahalanobis(const Gaussian* gaussians, Eigen::Index k,
                        const Eigen::Ref<const Eigen::MatrixXd>& data, double* out)
{
    const Eigen::Index dims = data.rows(), n = data.cols();
    // Shift to the mean of the means so that L⁻¹x and L⁻¹μ stay of the
    // order of the spread (their difference is what counts).
    Eigen::VectorXd centre = Eigen::VectorXd::Zero(dims);
    for (Eigen::Index j = 0; j < k; ++j) centre += gaussians[j].mean();
    centre /= static_cast<double>(k);
    Eigen::MatrixXd stacked(k * dims, dims);
    Eigen::VectorXd offset(k * dims);
    for (Eigen::Index j = 0; j < k; ++j) {
        stacked.middleRows(j * dims, dims) = gaussians[j].inverseFactor();
        offset.segment(j * dims, dims) =
            gaussians[j].inverseFactor() * (gaussians[j].mean() - centre);
    }
    Eigen::MatrixXd shifted(dims, kChunk), whitened(k * dims, kChunk);
    for (Eigen::Index first = 0; first < n; first += kChunk) {
        const Eigen::Index c = std::min(kChunk, n - first);
        shifted.leftCols(c) = data.middleCols(first, c).colwise() - centre;
        whitened.leftCols(c).noalias() = stacked * shifted.leftCols(c);
        whitened.leftCols(c).colwise() -= offset;
        // Column i of whitened is [z_0; z_1; ...; z_k−1], each D long: as a
        // D × kc matrix its column norms come out in (state, frame) order.
        const Eigen::Map<const Eigen::MatrixXd> z(whitened.data(), dims, k * c);
        Eigen::Map<Eigen::RowVectorXd>(out + first * k, k * c) = z.colwise().squaredNorm();
    }
}

void weightedGaussians(const Eigen::MatrixXd& data, const Eigen::MatrixXd& weights, double ridge,
                       const std::vector<bool>& wanted, std::vector<Gaussian>& out)
{
    const Eigen::Index dims = data.rows(), n = data.cols(), k = weights.rows();
    const Eigen::Index pairs = dims * (dims + 1) / 2;
    const Eigen::VectorXd centre = data.rowwise().mean();
    Eigen::MatrixXd firstMoments = Eigen::MatrixXd::Zero(dims, k);
    Eigen::MatrixXd secondMoments = Eigen::MatrixXd::Zero(pairs, k);
    Eigen::MatrixXd centred(kMomentChunk, dims), products(kMomentChunk, pairs);
    for (Eigen::Index first = 0; first < n; first += kMomentChunk) {
        const Eigen::Index c = std::min(kMomentChunk, n - first);
        centred.topRows(c) = (data.middleCols(first, c).colwise() - centre).transpose();
        for (Eigen::Index a = 0, r = 0; a < dims; ++a)
            for (Eigen::Index b = a; b < dims; ++b, ++r)
                products.col(r).head(c) =
                    centred.col(a).head(c).cwiseProduct(centred.col(b).head(c));
        const auto w = weights.middleCols(first, c).transpose();  // c × k
        firstMoments.noalias() += centred.topRows(c).transpose() * w;
        secondMoments.noalias() += products.topRows(c).transpose() * w;
    }
    const Eigen::VectorXd occupancy = weights.rowwise().sum();
    Eigen::MatrixXd covariance(dims, dims);
    for (Eigen::Index j = 0; j < k; ++j) {
        if (!wanted[static_cast<std::size_t>(j)]) continue;
        const Eigen::VectorXd mean = firstMoments.col(j) / occupancy(j);
        for (Eigen::Index a = 0, r = 0; a < dims; ++a)
            for (Eigen::Index b = a; b < dims; ++b, ++r)
                covariance(b, a) = secondMoments(r, j) / occupancy(j) - mean(a) * mean(b);
        out[static_cast<std::size_t>(j)] = Gaussian(mean + centre, covariance, ridge);
    }
}

}  // namespace detail

namespace {

void checkGaussianSet(const std::vector<Gaussian>& gaussians, const Eigen::MatrixXd& data)
{
    if (gaussians.empty()) throw InvalidArgument("The set of Gaussians is empty.");
    for (const Gaussian& g : gaussians)
        if (g.dims() != data.rows())
            throw InvalidArgument("A Gaussian of dimension " + std::to_string(g.dims()) +
                                  " cannot score data of " + std::to_string(data.rows()) + " × " +
                                  std::to_string(data.cols()) + ".");
    if (!data.allFinite()) throw InvalidArgument("The data to score has a non-finite value.");
}

Eigen::MatrixXd allDistances(const std::vector<Gaussian>& gaussians, const Eigen::MatrixXd& data)
{
    checkGaussianSet(gaussians, data);
    const Eigen::Index k = static_cast<Eigen::Index>(gaussians.size());
    Eigen::MatrixXd d(k, data.cols());
    detail::stackedMahalanobis(gaussians.data(), k, data, d.data());
    return d;
}

}  // namespace

Eigen::VectorXi nearestByMahalanobis(const std::vector<Gaussian>& gaussians,
                                     const Eigen::MatrixXd& data, Eigen::MatrixXd* distances)
{
    const Eigen::MatrixXd d = allDistances(gaussians, data);
    Eigen::VectorXi labels(data.cols());
    for (Eigen::Index i = 0; i < data.cols(); ++i) {
        Eigen::Index best = 0;
        d.col(i).minCoeff(&best);  // the first minimum: ties go to the lower index
        labels(i) = static_cast<int>(best);
    }
    if (distances) *distances = d;
    return labels;
}

Eigen::MatrixXd logDensityMatrix(const std::vector<Gaussian>& gaussians,
                                 const Eigen::MatrixXd& data)
{
    Eigen::MatrixXd out = allDistances(gaussians, data);
    Eigen::VectorXd normaliser(out.rows());
    for (Eigen::Index j = 0; j < out.rows(); ++j)
        normaliser(j) = gaussians[static_cast<std::size_t>(j)].logNormaliser();
    out = ((-0.5) * out).colwise() + normaliser;
    return out;
}

}  // namespace hf::stats
