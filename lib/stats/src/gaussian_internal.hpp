// Batched kernels behind gaussian.hpp's many-Gaussian functions and the EM
// M steps (mixture_em.cpp). No argument checks: callers validate once.
#pragma once

#include "hierface/stats/gaussian.hpp"

#include <vector>

namespace hf::stats::detail {

// Squared Mahalanobis distance of every column of data (D × N) to each of
// the k Gaussians gaussians[0..k) (all of dimension D), written to out as a
// k × N column-major array (out[j + k·i]). One product of the stacked
// inverse factors (kD × D) with a chunk of shifted columns at a time.
void stackedMahalanobis(const Gaussian* gaussians, Eigen::Index k,
                        const Eigen::Ref<const Eigen::MatrixXd>& data, double* out);

// Weighted ML Gaussians of the k rows of weights (k × N, >= 0) over data
// (D × N), ridge added, all from two products with the weights: first and
// second moments about the mean of all the data. Relative to the centred
// two-pass sums this loses about ε·(|μ_j − x̄| / σ_j)² to cancellation,
// far below any useful ridge. Only rows j with wanted[j] (whose sum must be
// positive) are computed into out[j]; the others are left untouched.
void weightedGaussians(const Eigen::MatrixXd& data, const Eigen::MatrixXd& weights, double ridge,
                       const std::vector<bool>& wanted, std::vector<Gaussian>& out);

}  // namespace hf::stats::detail
