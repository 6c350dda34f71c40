// Scaled forward–backward shared by forwardBackward() and Baum–Welch.
#pragma once

#include <Eigen/Core>

namespace hf::stats::detail {

// Work space sized once for the longest sequence, so the time loop never
// allocates.
struct ForwardBackwardWork {
    Eigen::MatrixXd emission;  // k × T: exp(log b − frame max), floored at e^−700
    Eigen::MatrixXd alpha;     // k × T: normalised forward variables α̂_t
    Eigen::MatrixXd weighted;  // k × T: column t >= 1 holds b_t ∘ β̂_t / c_t
    Eigen::VectorXd scale;     // T: c_t, the normaliser of α̂_t
    Eigen::VectorXd frameLogLikelihood;  // T: log P(o_t | o_1..t−1) = log c_t + frame max
    Eigen::VectorXd beta, next;          // k

    void reserve(Eigen::Index states, Eigen::Index frames);
};

// Throws hf::InvalidArgument unless (logPrior, logTransition) is a valid
// chain (hmm.hpp) and logEmission has its k rows, T >= 1 columns and finite
// values.
void checkChain(const Eigen::VectorXd& logPrior, const Eigen::MatrixXd& logTransition);
void checkEmission(Eigen::Index states, const Eigen::MatrixXd& logEmission);

// One sequence: prior (k) and transition (k × k) as probabilities,
// logEmission k × T (T <= the reserved frames). Writes γ into gamma (k × T)
// and the per-frame log-likelihoods into work.frameLogLikelihood; when
// transitionSums is non-null adds Σ_t α̂_t (b_t+1 ∘ β̂_t+1 / c_t+1)ᵀ to it
// (the expected transition counts are transition ∘ that sum). Returns
// log P(o_1..T).
double scaledForwardBackward(const Eigen::VectorXd& prior, const Eigen::MatrixXd& transition,
                             const Eigen::Ref<const Eigen::MatrixXd>& logEmission,
                             ForwardBackwardWork& work, Eigen::Ref<Eigen::MatrixXd> gamma,
                             Eigen::MatrixXd* transitionSums);

}  // namespace hf::stats::detail
