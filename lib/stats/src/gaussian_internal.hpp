// Unchecked core of weightedGaussian() for the EM loops, which validate
// their data once and call it k times per iteration.
#pragma once

#include "hierface/stats/gaussian.hpp"

namespace hf::stats::detail {

// weightedGaussian(data, weights, ridge) without argument checks; weights
// must sum to a positive value. scratch (resized to D × N) is overwritten.
Gaussian weightedGaussianUnchecked(const Eigen::MatrixXd& data,
                                   const Eigen::Ref<const Eigen::VectorXd>& weights, double ridge,
                                   Eigen::MatrixXd& scratch);

}  // namespace hf::stats::detail
