// k-means++ seeding followed by Lloyd iterations, best of several restarts.
#include "hierface/stats/kmeans.hpp"

#include "hierface/core/checks.hpp"
#include "hierface/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

namespace hf::stats {

namespace {

// Draws an index with probability weight(i) / Σ weight; falls back to a
// uniform draw when all weights are zero (all samples on existing centres).
Eigen::Index drawWeighted(const Eigen::VectorXd& weight, std::mt19937_64& rng)
{
    const double total = weight.sum();
    const Eigen::Index n = weight.size();
    if (!(total > 0.0)) return std::uniform_int_distribution<Eigen::Index>(0, n - 1)(rng);
    const double u = std::uniform_real_distribution<double>(0.0, total)(rng);
    double acc = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
        acc += weight(i);
        if (u < acc && weight(i) > 0.0) return i;
    }
    // Round-off left u just past the sum: the last sample with weight.
    for (Eigen::Index i = n - 1; i > 0; --i)
        if (weight(i) > 0.0) return i;
    return 0;
}

void seedPlusPlus(const Eigen::MatrixXd& data, int k, std::mt19937_64& rng,
                  Eigen::MatrixXd& centres, Eigen::VectorXd& nearest)
{
    const Eigen::Index n = data.cols();
    centres.col(0) = data.col(std::uniform_int_distribution<Eigen::Index>(0, n - 1)(rng));
    for (Eigen::Index i = 0; i < n; ++i) nearest(i) = (data.col(i) - centres.col(0)).squaredNorm();
    for (int c = 1; c < k; ++c) {
        centres.col(c) = data.col(drawWeighted(nearest, rng));
        for (Eigen::Index i = 0; i < n; ++i)
            nearest(i) = std::min(nearest(i), (data.col(i) - centres.col(c)).squaredNorm());
    }
}

// Labels every sample with its nearest centre; returns the inertia and
// leaves each sample's squared distance in `dist`.
double assign(const Eigen::MatrixXd& data, const Eigen::MatrixXd& centres, Eigen::VectorXi& labels,
              Eigen::VectorXd& dist)
{
    double inertia = 0.0;
    for (Eigen::Index i = 0; i < data.cols(); ++i) {
        int bestC = 0;
        double bestD = std::numeric_limits<double>::infinity();
        for (Eigen::Index c = 0; c < centres.cols(); ++c) {
            const double d2 = (data.col(i) - centres.col(c)).squaredNorm();
            if (d2 < bestD) {
                bestD = d2;
                bestC = static_cast<int>(c);
            }
        }
        labels(i) = bestC;
        dist(i) = bestD;
        inertia += bestD;
    }
    return inertia;
}

}  // namespace

KMeansResult kmeans(const Eigen::MatrixXd& data, const KMeansOptions& options)
{
    requireAtLeast(options.k, 1, "k-means k");
    requireAtLeast(options.maxIterations, 1, "k-means maxIterations");
    requireAtLeast(options.restarts, 1, "k-means restarts");
    if (data.rows() < 1) throw InvalidArgument("k-means data has zero dimensions.");
    if (!data.allFinite()) throw InvalidArgument("k-means data has a non-finite value.");
    if (data.cols() < options.k)
        throw DataError("k-means cannot make " + std::to_string(options.k) + " clusters of " +
                        std::to_string(data.cols()) + " samples.");

    const Eigen::Index dims = data.rows();
    const Eigen::Index n = data.cols();
    const int k = options.k;
    std::mt19937_64 rng(options.seed);

    KMeansResult best;
    best.inertia = std::numeric_limits<double>::infinity();
    Eigen::MatrixXd centres(dims, k), sums(dims, k);
    Eigen::VectorXi labels(n), sizes(k);
    Eigen::VectorXd dist(n);

    for (int restart = 0; restart < options.restarts; ++restart) {
        seedPlusPlus(data, k, rng, centres, dist);
        double inertia = assign(data, centres, labels, dist);
        int it = 0;
        while (it < options.maxIterations) {
            ++it;
            sums.setZero();
            sizes.setZero();
            for (Eigen::Index i = 0; i < n; ++i) {
                sums.col(labels(i)) += data.col(i);
                ++sizes(labels(i));
            }
            for (int c = 0; c < k; ++c) {
                if (sizes(c) > 0) {
                    centres.col(c) = sums.col(c) / sizes(c);
                } else {
                    // Re-seed an empty cluster at the worst-served sample
                    // and stop that sample from being taken twice.
                    Eigen::Index far = 0;
                    dist.maxCoeff(&far);
                    centres.col(c) = data.col(far);
                    dist(far) = 0.0;
                }
            }
            const Eigen::VectorXi previous = labels;
            inertia = assign(data, centres, labels, dist);
            if (labels == previous) break;
        }
        if (inertia < best.inertia) {
            best.centres = centres;
            best.labels = labels;
            best.inertia = inertia;
            best.iterations = it;
        }
    }
    return best;
}

}  // namespace hf::stats
