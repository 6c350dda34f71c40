// k-means clustering with k-means++ seeding (Arthur & Vassilvitskii 2007),
// used to pick the k tracker start shapes from the training b_shape
// (docs/method.md §1, step 3).
//
// Data holds one SAMPLE PER COLUMN (D × N), as in pca.hpp.
//
// Thread safety: kmeans() is reentrant; it keeps no state between calls.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace hf::stats {

struct KMeansOptions {
    int k = 4;                  // clusters, 1 <= k <= N
    int maxIterations = 100;    // Lloyd iterations per restart (>= 1)
    int restarts = 4;           // independent seedings; the lowest inertia wins (>= 1)
    std::uint64_t seed = 1;     // std::mt19937_64 seed: equal seeds give equal results
};

struct KMeansResult {
    Eigen::MatrixXd centres;  // D × k
    Eigen::VectorXi labels;   // N, label of each sample in 0..k-1
    double inertia = 0.0;     // Σ_i ‖x_i − centre(label_i)‖²
    int iterations = 0;       // Lloyd iterations of the winning restart
};

// Requires: data D × N with D >= 1, finite values, and options in range
// (else hf::InvalidArgument); N >= k (else hf::DataError).
// Ensures: every cluster is non-empty when the data has at least k distinct
// samples (an emptied cluster is re-seeded at the sample farthest from its
// centre); each sample is labelled with its nearest centre; deterministic
// for a given seed.
KMeansResult kmeans(const Eigen::MatrixXd& data, const KMeansOptions& options = {});

}  // namespace hf::stats
