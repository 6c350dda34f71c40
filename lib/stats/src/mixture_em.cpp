// Shared EM pieces of the Gaussian mixture and the Gaussian HMM.
#include "mixture_em.hpp"

#include "gaussian_internal.hpp"
#include "hierface/core/error.hpp"
#include "hierface/stats/kmeans.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace hf::stats::detail {

namespace {

void require(bool ok, const EmSettings& s, const std::string& field, const std::string& value,
             const char* range)
{
    if (!ok)
        throw InvalidArgument(std::string(s.what) + " " + field + " " + value + " must be " +
                              range + ".");
}

}  // namespace

void checkEmSettings(const EmSettings& s)
{
    require(s.k >= 1, s, "k", std::to_string(s.k), "at least 1");
    require(s.maxIterations >= 1, s, "maxIterations", std::to_string(s.maxIterations),
            "at least 1");
    require(s.tolerance >= 0.0 && std::isfinite(s.tolerance), s, "tolerance",
            std::to_string(s.tolerance), "finite and non-negative");
    require(s.restarts >= 1, s, "restarts", std::to_string(s.restarts), "at least 1");
    require(s.regularisation >= 0.0 && std::isfinite(s.regularisation), s, "regularisation",
            std::to_string(s.regularisation), "finite and non-negative");
    require(s.kmeansIterations >= 1, s, "kmeansIterations", std::to_string(s.kmeansIterations),
            "at least 1");
    require(s.minOccupancy >= 0.0 && std::isfinite(s.minOccupancy), s, "minOccupancy",
            std::to_string(s.minOccupancy), "finite and non-negative");
}

double checkEmData(const EmSettings& s, const Eigen::MatrixXd& data)
{
    if (data.rows() < 1) throw InvalidArgument(std::string(s.what) + " data has zero dimensions.");
    if (!data.allFinite())
        throw InvalidArgument(std::string(s.what) + " data has a non-finite value.");
    if (data.cols() < s.k)
        throw DataError(std::string(s.what) + " cannot fit " + std::to_string(s.k) +
                        " components to " + std::to_string(data.cols()) + " samples.");
    const double variance = meanVariance(data);
    if (!(variance > 0.0))
        throw DataError(std::string(s.what) + " data has zero variance (all " +
                        std::to_string(data.cols()) + " samples are equal).");
    return s.regularisation * variance;
}

std::uint64_t restartSeed(std::uint64_t seed, int restart)
{
    std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (static_cast<std::uint64_t>(restart) + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

MixtureStart kmeansStart(const Eigen::MatrixXd& data, int k, int kmeansIterations,
                         std::uint64_t seed, double ridge)
{
    KMeansOptions ko;
    ko.k = k;
    ko.maxIterations = kmeansIterations;
    ko.restarts = 1;
    ko.seed = seed;
    const KMeansResult clusters = kmeans(data, ko);

    const Eigen::Index n = data.cols();
    Eigen::MatrixXd membership = Eigen::MatrixXd::Zero(k, n);
    for (Eigen::Index i = 0; i < n; ++i) membership(clusters.labels(i), i) = 1.0;
    MixtureStart start;
    start.weights = membership.rowwise().sum();
    std::vector<bool> wanted(static_cast<std::size_t>(k));
    for (int c = 0; c < k; ++c) wanted[static_cast<std::size_t>(c)] = start.weights(c) >= 2.0;
    start.components.resize(static_cast<std::size_t>(k));
    weightedGaussians(data, membership, ridge, wanted, start.components);
    const Gaussian everything = weightedGaussian(data, Eigen::VectorXd::Ones(n), ridge);
    for (int c = 0; c < k; ++c) {
        if (!wanted[static_cast<std::size_t>(c)])
            start.components[static_cast<std::size_t>(c)] =
                Gaussian(clusters.centres.col(c), everything.covariance());
        // An empty cluster (fewer distinct samples than k) still gets a
        // finite log-weight; EM re-seeds it if it stays empty.
        start.weights(c) = std::max(start.weights(c), 1.0);
    }
    start.weights /= start.weights.sum();
    return start;
}

int reestimateComponents(const Eigen::MatrixXd& data, const Eigen::MatrixXd& weights, double ridge,
                         double minOccupancy, const Eigen::VectorXd& fitQuality,
                         std::vector<Gaussian>& components, Eigen::VectorXd& occupancy)
{
    const Eigen::Index k = weights.rows();
    occupancy = weights.rowwise().sum();
    const double floor = std::max(minOccupancy, kOccupancyFloor);
    std::vector<bool> live(static_cast<std::size_t>(k));
    int liveCount = 0;
    for (Eigen::Index j = 0; j < k; ++j) {
        live[static_cast<std::size_t>(j)] = occupancy(j) >= floor;
        liveCount += live[static_cast<std::size_t>(j)];
    }
    weightedGaussians(data, weights, ridge, live, components);
    if (liveCount == k) return 0;

    // Re-seed: a component-sized Gaussian on the worst-explained samples.
    Eigen::MatrixXd covarianceSum = Eigen::MatrixXd::Zero(data.rows(), data.rows());
    for (Eigen::Index j = 0; j < k; ++j)
        if (live[static_cast<std::size_t>(j)] || liveCount == 0)
            covarianceSum += components[static_cast<std::size_t>(j)].covariance();
    const Eigen::MatrixXd reseedCovariance = covarianceSum / (liveCount > 0 ? liveCount : k);
    std::vector<bool> used(static_cast<std::size_t>(data.cols()), false);
    int reseeded = 0;
    for (Eigen::Index j = 0; j < k; ++j) {
        if (live[static_cast<std::size_t>(j)]) continue;
        Eigen::Index worst = 0;
        double worstQuality = std::numeric_limits<double>::infinity();
        for (Eigen::Index i = 0; i < data.cols(); ++i)
            if (!used[static_cast<std::size_t>(i)] && fitQuality(i) < worstQuality) {
                worst = i;
                worstQuality = fitQuality(i);
            }
        used[static_cast<std::size_t>(worst)] = true;
        components[static_cast<std::size_t>(j)] = Gaussian(data.col(worst), reseedCovariance);
        occupancy(j) = 1.0;
        ++reseeded;
    }
    return reseeded;
}

RestartTrace::RestartTrace(const EmSettings& settings, Eigen::Index samples, int restart,
                           const FitProgress& progress)
    : settings_(settings), samples_(samples), restart_(restart), progress_(progress)
{
}

bool RestartTrace::afterEStep(double logLikelihood)
{
    const int iteration = static_cast<int>(history_.size());
    converged_ =
        iteration > 0 && !reseededLast_ &&
        logLikelihood - history_.back() < settings_.tolerance * static_cast<double>(samples_);
    history_.push_back(logLikelihood);
    if (progress_) progress_(restart_, iteration, logLikelihood);
    return converged_ || iteration >= settings_.maxIterations;
}

void RestartTrace::afterMStep(int reseeded)
{
    reseededLast_ = reseeded > 0;
    reseeds_ += reseeded;
}

bool RestartTrace::fileInto(EmReport& report)
{
    const double ll = history_.back();
    report.restartLogLikelihoods.push_back(ll);
    if (!(ll > report.logLikelihood)) return false;
    report.logLikelihood = ll;
    report.restart = restart_;
    report.iterations = static_cast<int>(history_.size()) - 1;
    report.converged = converged_;
    report.reseeds = reseeds_;
    report.history = std::move(history_);
    return true;
}

EmReport emptyReport()
{
    EmReport r;
    r.logLikelihood = -std::numeric_limits<double>::infinity();
    return r;
}

}  // namespace hf::stats::detail
