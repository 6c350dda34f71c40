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
// Both also run one column at a time for live input: TrellisViterbi keeps
// the partial paths of the columns not committed yet and commits a column
// from the best path so far (fixed lag); thesisChoice needs only the column
// before. The whole-utterance functions are these run to the end.
//
// Thread safety: pure functions; a TrellisViterbi is one per stream.
#pragma once

#include <Eigen/Core>

#include <deque>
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

// viterbiSearch one column at a time. push() adds a column; commit(u)
// makes columns [committed(), u) final, traced back from the best partial
// path of the newest column; after an early commit (u < pushed()) partial
// paths that disagree with the choice at u − 1 get an infinite cost, so
// later choices join on to it. Without early commits, commit(pushed())
// returns exactly viterbiSearch's path (the same code).
// Memory: the beam's paths of the columns not committed, plus the last one.
class TrellisViterbi {
public:
    // Keeps a reference to `joins` (must outlive it). Throws
    // hf::InvalidArgument as viterbiSearch for bad options or tables.
    TrellisViterbi(const CandidateJoins& joins, const ViterbiOptions& options);
    // Requires a non-empty column with ids within the tables.
    void push(TrellisColumn column);
    // Requires committed() <= upTo <= pushed(). Returns the chosen ids.
    std::vector<int> commit(long upTo);
    long pushed() const { return pushed_; }
    long committed() const { return committed_; }
    int held() const { return static_cast<int>(columns_.size()); }
    void reset();

private:
    struct Column {
        std::vector<int> ids;   // the column's candidates
        std::vector<int> kept;  // positions (into ids) of the partial paths kept
        Eigen::VectorXd cost;   // their costs
        std::vector<int> from;  // the position in the previous column's `kept` each came from
    };
    const Column& at(long t) const { return columns_[static_cast<size_t>(t - base_)]; }
    void prune(Column& c, const Eigen::VectorXd& all, const std::vector<int>& back) const;

    const CandidateJoins& joins_;
    ViterbiOptions options_;
    std::deque<Column> columns_;  // frames [base_, pushed_)
    long base_ = 0, pushed_ = 0, committed_ = 0;
    std::vector<int> position_;   // candidate id -> position in the column being pushed (-1: not in it)
};

// The thesis's choice for one column (eq 8.1 when `previous` is null, else
// eq 8.2–8.3): the index into column.ids. Arguments as thesisSearch's.
Eigen::Index thesisChoice(const TrellisColumn* previous, const TrellisColumn& column,
                          const Eigen::MatrixXd& appearance, const Eigen::MatrixXd* appearancePrecision);

// The thesis's choice. `appearance` holds each candidate's (energy-truncated)
// appearance vector (N × p); `appearancePrecision[t]` is Σ_A⁻¹ of column t's
// state (p × p); columns[t].target holds the speech Mahalanobis distances.
std::vector<int> thesisSearch(const std::vector<TrellisColumn>& columns, const Eigen::MatrixXd& appearance,
                              const std::vector<const Eigen::MatrixXd*>& appearancePrecision);

}  // namespace hf::speech2face
