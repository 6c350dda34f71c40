// Pieces shared by the EM fits of gmm.cpp and hmm.cpp: option checks,
// per-restart seeds, the k-means start and the weighted M step of the
// Gaussian components with re-seeding of empty ones.
#pragma once

#include "hierface/stats/gaussian.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace hf::stats::detail {

// The option fields both fits have; `what` names the fit in messages.
struct EmSettings {
    const char* what;
    int k;
    int maxIterations;
    double tolerance;
    int restarts;
    double regularisation;
    int kmeansIterations;
    double minOccupancy;
};

// Throws hf::InvalidArgument for an option out of range.
void checkEmSettings(const EmSettings& s);

// Checks data (D × N, finite) for a fit of k components: hf::InvalidArgument
// for no dimensions or a non-finite value, hf::DataError for N < k or zero
// variance. Returns the absolute ridge regularisation · meanVariance(data).
double checkEmData(const EmSettings& s, const Eigen::MatrixXd& data);

// Seed of restart r: a splitmix64 scramble of (seed, r), so restarts are
// independent of each other and of how many there are.
std::uint64_t restartSeed(std::uint64_t seed, int restart);

struct MixtureStart {
    Eigen::VectorXd weights;          // k, cluster shares (an empty cluster counts one sample)
    std::vector<Gaussian> components;  // cluster mean and covariance + ridge
};

// k-means start (kmeansIterations Lloyd iterations, one k-means++ seeding).
// Clusters of fewer than two samples get the covariance of all the data.
MixtureStart kmeansStart(const Eigen::MatrixXd& data, int k, int kmeansIterations,
                         std::uint64_t seed, double ridge);

// M step of the components: component j becomes the weightedGaussian of
// data under row j of weights (k × N), ridge added. A component whose row
// sums to less than minOccupancy is re-seeded at the not yet used sample of
// lowest fitQuality (N, e.g. log p(x_i)), with the average covariance of the
// re-estimated ones. occupancy (k) receives the row sums, re-seeded rows
// set to 1. Returns the number of re-seeded components.
int reestimateComponents(const Eigen::MatrixXd& data, const Eigen::MatrixXd& weights,
                         double ridge, double minOccupancy, const Eigen::VectorXd& fitQuality,
                         std::vector<Gaussian>& components, Eigen::VectorXd& occupancy);

// True when the fit should stop after the E step of `iteration` with
// log-likelihood ll (previous: the one before): the budget is spent, or the
// mean gain per sample is below tolerance (not checked right after a
// re-seed, which may lower the likelihood).
bool emShouldStop(int iteration, int maxIterations, double ll, double previous,
                  double tolerance, Eigen::Index samples, bool reseededLast, bool& converged);

}  // namespace hf::stats::detail
