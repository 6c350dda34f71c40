// Searches through a trellis of candidate training frames (thesis §8.2;
// docs/method.md §9): column t holds the candidates that may be shown at
// speech frame t, and a search picks one per column.
//
// Two searches:
//  - thesisSearch: the thesis's per-column choice (eq 8.1–8.3). Column 1
//    takes the candidate whose speech is nearest the input's (Mahalanobis
//    under the column's speech covariance); every later column takes the
//    candidate minimising [Σ over ALL candidates i of the previous column of
//    the appearance Mahalanobis distance (c_j − c_i)ᵀ Σ_A⁻¹ (c_j − c_i)] ×
//    [speech Mahalanobis distance to the input frame]. Greedy: no column
//    looks at the choice made in the one before.
//  - viterbiSearch: a dynamic programme minimising
//      Σ_t target(t, j_t) + joinWeight · Σ_t join(j_{t−1}, j_t)
//    where join is the squared Euclidean distance of the candidates' join
//    vectors (appearance whitened to s.d. units), zero when j_t is the
//    training frame that followed j_{t−1} in its own sentence (a natural
//    continuation: runs of real frames, "pathlets", cost nothing to join).
//    Beam pruning keeps the `beam` best partial paths per column.
//
// Thread safety: pure functions.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace hf::speech2face {

// One column of the trellis: candidate ids (rows of the candidate tables)
// and their target costs against the input frame (same length).
struct TrellisColumn {
    std::vector<int> ids;
    Eigen::VectorXd target;
};

// The candidates' data the searches need: join vectors (N × p) and, for
// each candidate, the id of the training frame that followed it in its
// sentence (-1 at a sentence's end).
struct CandidateJoins {
    Eigen::MatrixXd join;
    std::vector<int> next;
};

struct ViterbiOptions {
    double joinWeight = 1.0;  // weight of the join cost against the target cost (>= 0)
    int beam = 200;           // partial paths kept per column (>= 1)
};

// Requires non-empty columns, ids within the tables (else hf::InvalidArgument).
// Returns the chosen id per column.
std::vector<int> viterbiSearch(const std::vector<TrellisColumn>& columns, const CandidateJoins& joins,
                               const ViterbiOptions& options);

// The thesis's choice. `appearance` holds each candidate's (energy-truncated)
// appearance vector (N × p); `appearancePrecision[t]` is Σ_A⁻¹ of column t's
// state (p × p); columns[t].target holds the speech Mahalanobis distances.
std::vector<int> thesisSearch(const std::vector<TrellisColumn>& columns, const Eigen::MatrixXd& appearance,
                              const std::vector<const Eigen::MatrixXd*>& appearancePrecision);

}  // namespace hf::speech2face
