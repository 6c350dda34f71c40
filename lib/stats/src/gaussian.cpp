// Full-covariance Gaussian: Cholesky factor, densities and distances in
// batches through one triangular solve per D × N block.
#include "hierface/stats/gaussian.hpp"

#include "hierface/core/error.hpp"
#include "gaussian_internal.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace hf::stats {

namespace {

constexpr double kLog2Pi = 1.8378770664093454836;

std::string dimsText(Eigen::Index rows, Eigen::Index cols)
{
    return std::to_string(rows) + " × " + std::to_string(cols);
}

void checkGaussianSet(const std::vector<Gaussian>& gaussians, const Eigen::MatrixXd& data)
{
    if (gaussians.empty()) throw InvalidArgument("The set of Gaussians is empty.");
    for (const Gaussian& g : gaussians)
        if (g.dims() != data.rows())
            throw InvalidArgument("A Gaussian of dimension " + std::to_string(g.dims()) +
                                  " cannot score data of " + dimsText(data.rows(), data.cols()) +
                                  ".");
    if (!data.allFinite()) throw InvalidArgument("The data to score has a non-finite value.");
}

}  // namespace

Gaussian::Gaussian(Eigen::VectorXd mean, const Eigen::MatrixXd& covariance, double ridge)
    : mean_(std::move(mean))
{
    const Eigen::Index d = mean_.size();
    if (d < 1) throw InvalidArgument("A Gaussian needs at least one dimension.");
    if (covariance.rows() != d || covariance.cols() != d)
        throw InvalidArgument("A Gaussian of dimension " + std::to_string(d) +
                              " cannot take a covariance of " +
                              dimsText(covariance.rows(), covariance.cols()) + ".");
    if (!mean_.allFinite()) throw InvalidArgument("The Gaussian mean has a non-finite value.");
    if (!(ridge >= 0.0) || !std::isfinite(ridge))
        throw InvalidArgument("The Gaussian ridge " + std::to_string(ridge) +
                              " must be finite and non-negative.");
    // Symmetrise from the lower triangle (weighted fits only fill that one).
    covariance_ = covariance.selfadjointView<Eigen::Lower>();
    if (!covariance_.allFinite())
        throw InvalidArgument("The Gaussian covariance has a non-finite value.");
    covariance_.diagonal().array() += ridge;

    Eigen::LLT<Eigen::MatrixXd> llt(covariance_);
    factor_ = llt.matrixL();
    if (llt.info() != Eigen::Success || !(factor_.diagonal().array() > 0.0).all())
        throw DataError("A Gaussian covariance (dimension " + std::to_string(d) +
                        ") is not positive definite; raise the regularisation.");
    logDet_ = 2.0 * factor_.diagonal().array().log().sum();
    logNormaliser_ = -0.5 * (static_cast<double>(d) * kLog2Pi + logDet_);
}

void Gaussian::checkSamples(Eigen::Index rows) const
{
    if (rows != mean_.size())
        throw InvalidArgument("A Gaussian of dimension " + std::to_string(mean_.size()) +
                              " cannot score samples of dimension " + std::to_string(rows) + ".");
}

double Gaussian::mahalanobis(const Eigen::Ref<const Eigen::VectorXd>& x) const
{
    checkSamples(x.size());
    // A D-vector: the solve's temporary is small; per-frame callers use the
    // batched form.
    const Eigen::VectorXd z = factor_.triangularView<Eigen::Lower>().solve(x - mean_);
    return z.squaredNorm();
}

double Gaussian::logDensity(const Eigen::Ref<const Eigen::VectorXd>& x) const
{
    return logNormaliser_ - 0.5 * mahalanobis(x);
}

void Gaussian::mahalanobisDistances(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                    Eigen::Ref<Eigen::VectorXd> out,
                                    Eigen::MatrixXd& scratch) const
{
    checkSamples(x.rows());
    if (out.size() != x.cols())
        throw InvalidArgument("The output of a batched Gaussian score has " +
                              std::to_string(out.size()) + " entries for " +
                              std::to_string(x.cols()) + " samples.");
    scratch.resize(x.rows(), x.cols());
    scratch.noalias() = x.colwise() - mean_;
    factor_.triangularView<Eigen::Lower>().solveInPlace(scratch);
    out = scratch.colwise().squaredNorm().transpose();
}

void Gaussian::logDensities(const Eigen::Ref<const Eigen::MatrixXd>& x,
                            Eigen::Ref<Eigen::VectorXd> out, Eigen::MatrixXd& scratch) const
{
    mahalanobisDistances(x, out, scratch);
    out = (logNormaliser_ - 0.5 * out.array()).matrix();
}

Eigen::VectorXd Gaussian::mahalanobisDistances(const Eigen::MatrixXd& x) const
{
    Eigen::VectorXd out(x.cols());
    Eigen::MatrixXd scratch;
    mahalanobisDistances(x, out, scratch);
    return out;
}

Eigen::VectorXd Gaussian::logDensities(const Eigen::MatrixXd& x) const
{
    Eigen::VectorXd out(x.cols());
    Eigen::MatrixXd scratch;
    logDensities(x, out, scratch);
    return out;
}

Eigen::MatrixXd Gaussian::sample(Eigen::Index n, std::uint64_t seed) const
{
    if (n < 0) throw InvalidArgument("A Gaussian cannot draw a negative number of samples.");
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal;
    Eigen::MatrixXd z(mean_.size(), n);
    for (Eigen::Index i = 0; i < z.size(); ++i) z.data()[i] = normal(rng);
    Eigen::MatrixXd x = factor_.triangularView<Eigen::Lower>() * z;
    x.colwise() += mean_;
    return x;
}

namespace detail {

Gaussian weightedGaussianUnchecked(const Eigen::MatrixXd& data,
                                   const Eigen::Ref<const Eigen::VectorXd>& weights, double ridge,
                                   Eigen::MatrixXd& scratch)
{
    const double total = weights.sum();
    const Eigen::VectorXd mean = data * weights / total;
    // Centred samples scaled by √w: the covariance is then one rank update.
    scratch.resize(data.rows(), data.cols());
    scratch.noalias() = data.colwise() - mean;
    scratch.array().rowwise() *= weights.cwiseSqrt().transpose().array();
    Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(data.rows(), data.rows());
    covariance.selfadjointView<Eigen::Lower>().rankUpdate(scratch, 1.0 / total);
    return Gaussian(mean, covariance, ridge);
}

}  // namespace detail

double meanVariance(const Eigen::MatrixXd& data)
{
    if (data.rows() < 1 || data.cols() < 1)
        throw InvalidArgument("The mean variance needs at least one sample of one dimension.");
    if (!data.allFinite()) throw InvalidArgument("The data has a non-finite value.");
    const Eigen::VectorXd mean = data.rowwise().mean();
    return (data.colwise() - mean).squaredNorm() / static_cast<double>(data.size());
}

Gaussian weightedGaussian(const Eigen::MatrixXd& data, const Eigen::VectorXd& weights,
                          double ridge)
{
    if (data.rows() < 1) throw InvalidArgument("A weighted Gaussian needs at least one dimension.");
    if (weights.size() != data.cols())
        throw InvalidArgument("A weighted Gaussian got " + std::to_string(weights.size()) +
                              " weights for " + std::to_string(data.cols()) + " samples.");
    if (!data.allFinite()) throw InvalidArgument("The data has a non-finite value.");
    if (!weights.allFinite() || (weights.array() < 0.0).any())
        throw InvalidArgument("Gaussian weights must be finite and non-negative.");
    if (!(weights.sum() > 0.0)) throw InvalidArgument("Gaussian weights sum to zero.");

    Eigen::MatrixXd scratch;
    return detail::weightedGaussianUnchecked(data, weights, ridge, scratch);
}

Eigen::VectorXi nearestByMahalanobis(const std::vector<Gaussian>& gaussians,
                                     const Eigen::MatrixXd& data, Eigen::MatrixXd* distances)
{
    checkGaussianSet(gaussians, data);
    const Eigen::Index n = data.cols();
    Eigen::VectorXi labels = Eigen::VectorXi::Zero(n);
    Eigen::VectorXd best = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
    Eigen::VectorXd d(n);
    Eigen::MatrixXd scratch;
    if (distances) distances->resize(static_cast<Eigen::Index>(gaussians.size()), n);
    for (std::size_t j = 0; j < gaussians.size(); ++j) {
        gaussians[j].mahalanobisDistances(data, d, scratch);
        if (distances) distances->row(static_cast<Eigen::Index>(j)) = d.transpose();
        for (Eigen::Index i = 0; i < n; ++i)
            if (d(i) < best(i)) {
                best(i) = d(i);
                labels(i) = static_cast<int>(j);
            }
    }
    return labels;
}

Eigen::MatrixXd logDensityMatrix(const std::vector<Gaussian>& gaussians,
                                 const Eigen::MatrixXd& data)
{
    checkGaussianSet(gaussians, data);
    Eigen::MatrixXd out(static_cast<Eigen::Index>(gaussians.size()), data.cols());
    Eigen::VectorXd row(data.cols());
    Eigen::MatrixXd scratch;
    for (std::size_t j = 0; j < gaussians.size(); ++j) {
        gaussians[j].logDensities(data, row, scratch);
        out.row(static_cast<Eigen::Index>(j)) = row.transpose();
    }
    return out;
}

}  // namespace hf::stats
