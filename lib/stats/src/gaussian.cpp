// Full-covariance Gaussian: Cholesky and inverse factor, densities and
// distances of one sample or one block of samples, moments, sampling.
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
    inverseFactor_ = factor_.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(d, d));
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
    return (inverseFactor_.triangularView<Eigen::Lower>() * (x - mean_)).squaredNorm();
}

double Gaussian::logDensity(const Eigen::Ref<const Eigen::VectorXd>& x) const
{
    return logNormaliser_ - 0.5 * mahalanobis(x);
}

void Gaussian::mahalanobisDistances(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                    Eigen::Ref<Eigen::VectorXd> out) const
{
    checkSamples(x.rows());
    if (out.size() != x.cols())
        throw InvalidArgument("The output of a batched Gaussian score has " +
                              std::to_string(out.size()) + " entries for " +
                              std::to_string(x.cols()) + " samples.");
    detail::stackedMahalanobis(this, 1, x, out.data());
}

void Gaussian::logDensities(const Eigen::Ref<const Eigen::MatrixXd>& x,
                            Eigen::Ref<Eigen::VectorXd> out) const
{
    mahalanobisDistances(x, out);
    out = (logNormaliser_ - 0.5 * out.array()).matrix();
}

Eigen::VectorXd Gaussian::mahalanobisDistances(const Eigen::MatrixXd& x) const
{
    Eigen::VectorXd out(x.cols());
    mahalanobisDistances(x, out);
    return out;
}

Eigen::VectorXd Gaussian::logDensities(const Eigen::MatrixXd& x) const
{
    Eigen::VectorXd out(x.cols());
    logDensities(x, out);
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

double meanVariance(const Eigen::MatrixXd& data)
{
    if (data.rows() < 1 || data.cols() < 1)
        throw InvalidArgument("The mean variance needs at least one sample of one dimension.");
    if (!data.allFinite()) throw InvalidArgument("The data has a non-finite value.");
    const Eigen::VectorXd mean = data.rowwise().mean();
    return (data.colwise() - mean).squaredNorm() / static_cast<double>(data.size());
}

Gaussian weightedGaussian(const Eigen::MatrixXd& data, const Eigen::VectorXd& weights, double ridge)
{
    if (data.rows() < 1) throw InvalidArgument("A weighted Gaussian needs at least one dimension.");
    if (weights.size() != data.cols())
        throw InvalidArgument("A weighted Gaussian got " + std::to_string(weights.size()) +
                              " weights for " + std::to_string(data.cols()) + " samples.");
    if (!data.allFinite()) throw InvalidArgument("The data has a non-finite value.");
    if (!weights.allFinite() || (weights.array() < 0.0).any())
        throw InvalidArgument("Gaussian weights must be finite and non-negative.");
    if (!(weights.sum() > 0.0)) throw InvalidArgument("Gaussian weights sum to zero.");

    const double total = weights.sum();
    const Eigen::VectorXd mean = data * weights / total;
    // Centred samples scaled by √w: the covariance is then one rank update.
    const Eigen::MatrixXd scaled =
        (data.colwise() - mean).array().rowwise() * weights.cwiseSqrt().transpose().array();
    Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(data.rows(), data.rows());
    covariance.selfadjointView<Eigen::Lower>().rankUpdate(scaled, 1.0 / total);
    return Gaussian(mean, covariance, ridge);
}

}  // namespace hf::stats
