// Viterbi decoding of an HMM one frame at a time with decisions committed
// before the sequence ends (fixed-lag Viterbi, for live input), and the
// same recursion as stats::viterbi when nothing is committed early.
//
// push() extends the best-path scores δ_t(j) = max_i δ_{t−1}(i) + log a_ij
// + log b_j(o_t) by the new emission columns and keeps one back-pointer
// column per frame not committed yet. commit(u) makes frames [committed(),
// u) final: the path traced back from the best state of the newest frame
// (partial traceback). After an early commit (u < pushed()) every state of
// the newest frame whose best path does not pass through the committed
// state of frame u−1 is dropped (δ = −inf), so the decisions that follow
// stay one consistent path through the chain. converged() tells how far
// back all surviving paths already agree: those frames are final whatever
// comes next, and committing them changes nothing.
//
// With no early commit, commit(pushed()) returns exactly stats::viterbi's
// states for the same columns (same arithmetic, ties to the lower state).
//
// Memory: k back-pointers per frame not committed; k scores.
//
// Thread safety: one object per stream; the chain it keeps references to
// must outlive it and not change.
#pragma once

#include <Eigen/Core>

#include <deque>
#include <vector>

namespace hf::stats {

class FixedLagViterbi {
public:
    // Requires a valid chain (hmm.hpp; else hf::InvalidArgument). Keeps
    // references to both.
    FixedLagViterbi(const Eigen::VectorXd& logPrior, const Eigen::MatrixXd& logTransition);

    // Requires logEmission with k rows and finite values (hf::InvalidArgument).
    void push(const Eigen::MatrixXd& logEmission);
    // Requires committed() <= upTo <= pushed() (hf::InvalidArgument).
    // Returns the states of frames [committed(), upTo).
    std::vector<int> commit(long upTo);
    // The first frame at which the surviving paths differ (pushed() when
    // a single state survives); frames before it are final. >= committed().
    long converged() const;

    long pushed() const { return pushed_; }
    long committed() const { return committed_; }
    int held() const { return static_cast<int>(pushed_ - committed_); }  // frames not committed
    void reset();

private:
    // States of frames [from, pushed()) on the best path into `last` (a
    // state of the newest frame); from >= committed().
    std::vector<int> trace(int last, long from) const;

    const Eigen::VectorXd& logPrior_;
    const Eigen::MatrixXd& logTransition_;
    Eigen::VectorXd delta_, next_;
    // back_[i]: for frame committed_ + 1 + i, the best predecessor of each state.
    std::deque<Eigen::VectorXi> back_;
    long pushed_ = 0, committed_ = 0;
};

}  // namespace hf::stats
