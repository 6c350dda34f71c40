// Scaled forward–backward shared by forwardBackward() and Baum–Welch. It
// runs a GROUP of sequences in lockstep: at frame t the forward variables of
// every sequence still running form one k × G block, so the recursions are
// k × k by k × G matrix products (the transition matrix is read once per
// frame for the whole group instead of once per sequence and frame).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace hf::stats::detail {

// Columns [start, start + length) of the concatenated frames.
struct SequenceSpan {
    Eigen::Index start = 0;
    Eigen::Index length = 0;
};

// Work space sized once for the largest group, so the frame loop never
// allocates. Slot g of frame t of a group of G sequences is column t·G + g.
struct ForwardBackwardWork {
    Eigen::MatrixXd emission;  // k × (frames·G): exp(log b − frame max), floored at e^−700
    Eigen::MatrixXd alpha;     // k × (frames·G): normalised forward variables α̂_t
    Eigen::MatrixXd weighted;  // k × (frames·G): b_t ∘ β̂_t / c_t (t >= 1)
    Eigen::VectorXd scale;     // frames·G: c_t, the normaliser of α̂_t
    Eigen::VectorXd top;       // frames·G: the frame's largest emission log-likelihood
    Eigen::MatrixXd beta, next;  // k × G
    std::vector<int> active;     // frames: sequences of the group still running at t

    // Room for every group of groups (each sorted by decreasing length).
    void reserve(Eigen::Index states, const std::vector<std::vector<SequenceSpan>>& groups);
};

// Throws hf::InvalidArgument unless (logPrior, logTransition) is a valid
// chain (hmm.hpp) and logEmission has its k rows, T >= 1 columns and finite
// values.
void checkChain(const Eigen::VectorXd& logPrior, const Eigen::MatrixXd& logTransition);
void checkEmission(Eigen::Index states, const Eigen::MatrixXd& logEmission);

// The sequences of spans cut into lockstep groups: sorted by decreasing
// length, at most 32 per group and frames × sequences <= 8192 per group
// unless a single sequence is longer (so one long sequence does not blow
// the work space up).
std::vector<std::vector<SequenceSpan>> lockstepGroups(const std::vector<SequenceSpan>& spans);

// One group (sorted by decreasing length, within the reserved room): prior
// (k) and transition (k × k) as probabilities, logEmission k × N over the
// concatenated frames. Writes the γ of the group's frames into the same
// columns of gamma (k × N), and when non-null their log P(o_t | o_1..t−1)
// into frameLogLikelihood (N) and Σ_t α̂_t (b_t+1 ∘ β̂_t+1 / c_t+1)ᵀ added
// into transitionSums (the expected transition counts are transition ∘
// that sum). Returns the sum of the group's log P(o_1..T).
double forwardBackwardGroup(const Eigen::VectorXd& prior, const Eigen::MatrixXd& transition,
                            const Eigen::Ref<const Eigen::MatrixXd>& logEmission,
                            const std::vector<SequenceSpan>& group, ForwardBackwardWork& work,
                            Eigen::Ref<Eigen::MatrixXd> gamma,
                            Eigen::VectorXd* frameLogLikelihood, Eigen::MatrixXd* transitionSums);

}  // namespace hf::stats::detail
