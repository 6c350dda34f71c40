// Pieces shared by the EM fits of gmm.cpp and hmm.cpp: option checks,
// per-restart seeds, the k-means start and the weighted M step of the
// Gaussian components with re-seeding of empty ones.
#pragma once

#include "hierface/stats/em_report.hpp"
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

// Responsibility sums below this always count as empty, whatever
// minOccupancy says: moments divided by less are round-off.
inline constexpr double kOccupancyFloor = 1e-6;

// M step of the components: component j becomes the weighted Gaussian of
// data under row j of weights (k × N), ridge added. A component whose row
// sums to less than max(minOccupancy, kOccupancyFloor) is re-seeded at the
// not yet used sample of lowest fitQuality (N, e.g. log p(x_i)), with the
// average covariance of the re-estimated ones. occupancy (k) receives the
// row sums, re-seeded rows set to 1. Returns the number of re-seeded
// components.
int reestimateComponents(const Eigen::MatrixXd& data, const Eigen::MatrixXd& weights,
                         double ridge, double minOccupancy, const Eigen::VectorXd& fitQuality,
                         std::vector<Gaussian>& components, Eigen::VectorXd& occupancy);

// The bookkeeping of one restart: history, stopping rule, progress calls.
class RestartTrace {
public:
    RestartTrace(const EmSettings& settings, Eigen::Index samples, int restart,
                 const FitProgress& progress);
    // Records the log-likelihood of the E step just done and reports it;
    // true when the restart is over: the M-step budget is spent, or the
    // mean gain per sample fell below the tolerance (not checked right
    // after a re-seed, which may lower the likelihood).
    bool afterEStep(double logLikelihood);
    void afterMStep(int reseeded);
    // Files the finished restart into report (restartLogLikelihoods, and
    // the summary fields when it beats the best so far); returns whether it
    // did, so that the caller keeps its model.
    bool fileInto(EmReport& report);

private:
    const EmSettings& settings_;
    Eigen::Index samples_;
    int restart_;
    const FitProgress& progress_;
    std::vector<double> history_;
    int reseeds_ = 0;
    bool reseededLast_ = false;
    bool converged_ = false;
};

// Reads the shared fields of GmmOptions / HmmOptions.
template <class Options>
EmSettings emSettings(const char* what, int k, const Options& o)
{
    return {what, k, o.maxIterations, o.tolerance, o.restarts, o.regularisation,
            o.kmeansIterations, o.minOccupancy};
}

// An empty report whose best log-likelihood any restart beats.
EmReport emptyReport();

}  // namespace hf::stats::detail
