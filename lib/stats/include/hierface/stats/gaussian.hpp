// Full-covariance multivariate Gaussian, factored once (Cholesky, Eigen
// LLT, and the inverse factor L⁻¹) so that scoring many samples is matrix
// products: z = L⁻¹ (x − μ) for a block of columns at a time, stacked over
// several Gaussians in logDensityMatrix / nearestByMahalanobis (one GEMM per
// chunk of frames instead of k triangular solves, several times faster for
// the HMM's 12 × 35,000 frame blocks). The building block of the mixture
// model (gmm.hpp) and of the HMM emissions (hmm.hpp); the speech–appearance
// model and the HMCM also use it directly for their per-cluster / per-state
// speech Gaussians (docs/method.md, SAM and HMCM).
//
// Conventions: samples are columns (D × N), as in pca.hpp. "Mahalanobis"
// means the SQUARED distance (x − μ)ᵀ Σ⁻¹ (x − μ) throughout.
//
// Regularisation: the constructor adds an absolute ridge r·I to the given
// covariance before factoring it. Callers that want a ridge relative to the
// scale of their data pass r = reg · meanVariance(data) (the fits in gmm.hpp
// and hmm.hpp do exactly that).
//
// Errors: dimension mismatches, non-finite values, a negative ridge throw
// hf::InvalidArgument; a covariance that is not positive definite after the
// ridge throws hf::DataError.
//
// Thread safety: Gaussian is an immutable value type; every const method
// may be called from several threads at once.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace hf::stats {

class Gaussian {
public:
    Gaussian() = default;  // empty (dims 0); only assignable
    // Requires: mean D (D >= 1), covariance D × D, both finite, ridge >= 0
    // (else hf::InvalidArgument). Only the lower triangle of covariance is
    // read (it is symmetrised from it). Ensures: covariance() is the given
    // one plus ridge·I; throws hf::DataError when that is not positive
    // definite.
    Gaussian(Eigen::VectorXd mean, const Eigen::MatrixXd& covariance, double ridge = 0.0);

    int dims() const { return static_cast<int>(mean_.size()); }
    const Eigen::VectorXd& mean() const { return mean_; }
    const Eigen::MatrixXd& covariance() const { return covariance_; }  // ridge included
    // Lower Cholesky factor L, covariance() = L Lᵀ, and its inverse L⁻¹
    // (lower triangular), so that Σ⁻¹ = L⁻ᵀ L⁻¹.
    const Eigen::MatrixXd& choleskyFactor() const { return factor_; }
    const Eigen::MatrixXd& inverseFactor() const { return inverseFactor_; }
    double logDeterminant() const { return logDet_; }  // log |Σ|
    double logNormaliser() const { return logNormaliser_; }  // −(D log 2π + log |Σ|) / 2

    // Squared Mahalanobis distance and log-density of one sample (D × 1).
    double mahalanobis(const Eigen::Ref<const Eigen::VectorXd>& x) const;
    double logDensity(const Eigen::Ref<const Eigen::VectorXd>& x) const;

    // Batched forms for x D × N: out (size N) receives one value per column.
    // They allocate only two D × 256 buffers, whatever N.
    void mahalanobisDistances(const Eigen::Ref<const Eigen::MatrixXd>& x,
                              Eigen::Ref<Eigen::VectorXd> out) const;
    void logDensities(const Eigen::Ref<const Eigen::MatrixXd>& x,
                      Eigen::Ref<Eigen::VectorXd> out) const;
    // Allocating conveniences of the above.
    Eigen::VectorXd mahalanobisDistances(const Eigen::MatrixXd& x) const;
    Eigen::VectorXd logDensities(const Eigen::MatrixXd& x) const;

    // Draws n samples (D × n) from this Gaussian with the given engine
    // seed (std::mt19937_64); equal seeds give equal samples.
    Eigen::MatrixXd sample(Eigen::Index n, std::uint64_t seed) const;

private:
    void checkSamples(Eigen::Index rows) const;

    Eigen::VectorXd mean_;
    Eigen::MatrixXd covariance_;
    Eigen::MatrixXd factor_;
    Eigen::MatrixXd inverseFactor_;
    double logDet_ = 0.0;
    double logNormaliser_ = 0.0;
};

// Mean variance tr(C) / D of the population covariance C of data (D × N,
// N >= 1): the scale that relative regularisations multiply.
// Requires finite data with D >= 1 and N >= 1 (else hf::InvalidArgument).
double meanVariance(const Eigen::MatrixXd& data);

// Weighted maximum-likelihood Gaussian: μ = Σ w_i x_i / Σ w_i,
// Σ = Σ w_i (x_i − μ)(x_i − μ)ᵀ / Σ w_i, plus ridge·I (e.g. the HMCM's
// γ-weighted speech Gaussian of a state). Requires data D × N and weights N,
// finite, weights >= 0 with a positive sum, ridge >= 0 (else
// hf::InvalidArgument); hf::DataError when the result is not positive
// definite (e.g. ridge 0 and fewer than D + 1 distinct weighted samples).
Gaussian weightedGaussian(const Eigen::MatrixXd& data, const Eigen::VectorXd& weights,
                          double ridge);

// Each column of data goes to the Gaussian of least Mahalanobis distance,
// argmin_j (x − μ_j)ᵀ Σ_j⁻¹ (x − μ_j) (no weights, no log-determinants; ties
// go to the lower index). Requires a non-empty set of Gaussians with the
// dims of data (else hf::InvalidArgument). Returns N labels in 0..k−1; when
// distances is non-null it is resized to k × N and receives every distance.
Eigen::VectorXi nearestByMahalanobis(const std::vector<Gaussian>& gaussians,
                                     const Eigen::MatrixXd& data,
                                     Eigen::MatrixXd* distances = nullptr);

// k × N matrix of log N(x_t; μ_j, Σ_j): row j for Gaussian j (the HMM
// emission matrix). Requires as nearestByMahalanobis. Computed with the
// data shifted to the mean of the means, so L⁻¹x − L⁻¹μ loses little to
// cancellation.
Eigen::MatrixXd logDensityMatrix(const std::vector<Gaussian>& gaussians,
                                 const Eigen::MatrixXd& data);

}  // namespace hf::stats
