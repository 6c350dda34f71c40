// Gaussian mixture model with full covariances, fitted by EM from k-means++
// starts; the clustering of the speech–appearance model (docs/method.md,
// SAM: 10 Lloyd iterations per start, 20 restarts, samples assigned by
// Mahalanobis distance).
//
// Data holds one SAMPLE PER COLUMN (D × N), doubles, as in pca.hpp.
//
// EM, per restart:
//   start: k-means (kmeans.hpp, k-means++ seeding, kmeansIterations Lloyd
//     iterations); weight = cluster share, mean = cluster mean, covariance =
//     cluster covariance (the covariance of all data for clusters of fewer
//     than two samples);
//   E step in log space (log-sum-exp over components);
//   M step: the weighted ML estimates (all components from two matrix
//     products of moments about the data mean), every covariance plus the
//     ridge regularisation · meanVariance(data) · I.
// A component whose responsibility sum falls below minOccupancy samples
// (and always below 1e-6) is re-seeded at the worst-explained sample
// (lowest log p(x) under the mixture): mean there, covariance the average
// of the other components', weight of one sample. Such an iteration may
// lower the likelihood; without re-seeds EM never lowers it (up to
// round-off; the ridge makes the M step approximate, by an amount far below
// the tolerance for small ridges).
// Iteration stops when the mean per-sample log-likelihood gains less than
// tolerance, or after maxIterations M steps. The restart with the highest
// final log-likelihood wins.
//
// Thread safety: GaussianMixture is an immutable value type (const methods
// may be called concurrently); fitGmm() is reentrant.
#pragma once

#include "hierface/stats/em_report.hpp"
#include "hierface/stats/gaussian.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace hf::stats {

struct GmmOptions {
    int k = 120;              // components, 1 <= k <= N (thesis SAM: about 120)
    int maxIterations = 200;  // EM (M step) iterations per restart, >= 1
    double tolerance = 1e-5;  // stop when the mean log-likelihood per sample gains less, >= 0
    int restarts = 20;        // independent k-means++ starts, >= 1 (thesis: 20)
    std::uint64_t seed = 1;   // equal seeds give equal fits
    // Ridge added to every covariance, relative to meanVariance(data), >= 0.
    double regularisation = 1e-6;
    int kmeansIterations = 10;  // Lloyd iterations of each start, >= 1 (thesis: 10)
    // Re-seed a component holding fewer samples' worth of responsibility, >= 0.
    double minOccupancy = 1.0;
};

class GaussianMixture {
public:
    GaussianMixture() = default;  // empty (k 0); only assignable
    // Requires: k >= 1 weights, finite, non-negative, summing to 1 within
    // 1e-9, and k components of one dimension (else hf::InvalidArgument).
    GaussianMixture(Eigen::VectorXd weights, std::vector<Gaussian> components);

    int components() const { return static_cast<int>(components_.size()); }  // k
    int dims() const { return components_.empty() ? 0 : components_.front().dims(); }  // D
    const Eigen::VectorXd& weights() const { return weights_; }
    const std::vector<Gaussian>& gaussians() const { return components_; }
    Eigen::MatrixXd means() const;                     // D × k
    std::vector<Eigen::MatrixXd> covariances() const;  // k of D × D (ridge included)

    // For data D × N (finite, D == dims(), else hf::InvalidArgument):
    // log p(x_i) of every sample (N).
    Eigen::VectorXd logDensities(const Eigen::MatrixXd& data) const;
    // Σ_i log p(x_i).
    double logLikelihood(const Eigen::MatrixXd& data) const;
    // k × N posteriors P(j | x_i); every column sums to 1.
    Eigen::MatrixXd responsibilities(const Eigen::MatrixXd& data) const;
    // Labels argmin_j (x − μ_j)ᵀ Σ_j⁻¹ (x − μ_j) (nearestByMahalanobis).
    Eigen::VectorXi assign(const Eigen::MatrixXd& data) const;

private:
    Eigen::VectorXd weights_;
    std::vector<Gaussian> components_;
};

// The report (em_report.hpp: history, log-likelihood, winning restart...)
// and the winning restart's mixture.
struct GmmFit : EmReport {
    GaussianMixture model;
};

// Requires: data D × N with D >= 1 and finite values, options in range
// (else hf::InvalidArgument); N >= k and data with non-zero variance (else
// hf::DataError). Ensures: deterministic for a given seed; progress (if
// set) is called after every E step of every restart.
GmmFit fitGmm(const Eigen::MatrixXd& data, const GmmOptions& options = {},
              const FitProgress& progress = {});

}  // namespace hf::stats
