// Ergodic hidden Markov model with one full-covariance Gaussian per state:
// Baum–Welch over many sequences, forward–backward posteriors and Viterbi;
// the λ_A / λ_M models of the HMCM (docs/method.md, HMCM).
//
// Data: a sequence is D × T, one FRAME PER COLUMN (as pca.hpp); a training
// set is a std::vector of sequences (one per sentence) of equal D.
//
// Separability: the chain (log prior, log transitions) and the emissions
// (one Gaussian per state) are kept apart. viterbi() and forwardBackward()
// are free functions of (logPrior, logTransition, logEmission) with the
// emission log-likelihoods supplied as a k × T matrix, so a caller can run
// them with other emission Gaussians on the same chain (the dual-input λ_M
// shares λ_A's transitions and priors: Hmm::withEmissions, or
// logDensityMatrix(speechGaussians, speech) into viterbi()).
//
// Numerics: forward–backward runs in scaled form (Rabiner): per frame the
// emission log-likelihoods are shifted by their maximum and exponentiated,
// each forward column is normalised and the log scale factors summed, so
// the recursions are plain matrix products (fitHmm runs up to 32 sequences
// in lockstep: one k × k by k × 32 product per frame). Emission
// log-likelihoods more than 700 below the frame's best are raised to that
// floor (e^−700: such states carry no posterior mass anyway), which keeps
// every scale factor positive. Viterbi runs in log space.
//
// Baum–Welch, per restart: start from k-means (kmeans.hpp, kmeansIterations
// Lloyd iterations) clusters of all frames (Gaussian = cluster mean and
// covariance; the covariance of all frames for clusters of fewer than two
// frames), uniform prior, transitions selfTransition on the diagonal and the
// rest spread evenly. M step: prior = mean of the first-frame posteriors,
// transitions = expected counts row-normalised (a state never left keeps its
// row), Gaussians = γ-weighted ML estimates plus the ridge regularisation ·
// meanVariance(all frames) · I. A state with less than minOccupancy frames'
// worth of posterior (and always below 1e-6) is re-seeded at the
// worst-explained frame (lowest log p(o_t | o_1..t−1)), with the average
// covariance of the other states. Stops as fitGmm does (gmm.hpp); the
// restart of highest final log-likelihood wins.
//
// Errors: out-of-range options, dimension mismatches, non-finite data or
// malformed chains throw hf::InvalidArgument; fewer frames than states or
// zero-variance data throw hf::DataError.
//
// Thread safety: Hmm is an immutable value type (const methods may be called
// concurrently); the free functions and fitHmm() are reentrant.
#pragma once

#include "hierface/stats/em_report.hpp"
#include "hierface/stats/gaussian.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace hf::stats {

struct HmmOptions {
    int states = 120;         // k, 1 <= k <= total frames
    int maxIterations = 100;  // Baum–Welch (M step) iterations per restart, >= 1
    double tolerance = 1e-5;  // stop when the mean log-likelihood per frame gains less, >= 0
    int restarts = 20;        // independent k-means starts, >= 1 (thesis: 20)
    std::uint64_t seed = 1;   // equal seeds give equal fits
    // Ridge added to every covariance, relative to meanVariance(all frames), >= 0.
    double regularisation = 1e-6;
    int kmeansIterations = 10;    // Lloyd iterations of each start, >= 1
    double selfTransition = 0.9;  // initial P(q_t+1 = j | q_t = j), in (0, 1) (unused when k == 1)
    // Re-seed a state holding fewer frames' worth of posterior, >= 0.
    double minOccupancy = 1.0;
};

// A chain is valid when logPrior has k >= 1 entries and logTransition is
// k × k, with no NaN or +inf (−inf = impossible), and the prior and every
// transition row each sum to 1 in probability within 1e-6.
// Emission matrices are k × T (row j: log p(o_t | state j)), finite, T >= 1.

struct ViterbiPath {
    Eigen::VectorXi states;       // T, the most probable state sequence (0..k−1)
    double logProbability = 0.0;  // log P(o_1..T, states)
};

struct Posteriors {
    Eigen::MatrixXd gamma;       // k × T, γ_t(j) = P(q_t = j | o_1..T); columns sum to 1
    double logLikelihood = 0.0;  // log P(o_1..T)
};

// Requires a valid chain and emission matrix of k rows (else
// hf::InvalidArgument). Ensures a finite logProbability (a valid chain
// always has a path of non-zero probability); ties go to the lower state.
ViterbiPath viterbi(const Eigen::VectorXd& logPrior, const Eigen::MatrixXd& logTransition,
                    const Eigen::MatrixXd& logEmission);

// Requires as viterbi.
Posteriors forwardBackward(const Eigen::VectorXd& logPrior, const Eigen::MatrixXd& logTransition,
                           const Eigen::MatrixXd& logEmission);

class Hmm {
public:
    Hmm() = default;  // empty (k 0); only assignable
    // Requires a valid chain and k emissions of one dimension (else
    // hf::InvalidArgument).
    Hmm(Eigen::VectorXd logPrior, Eigen::MatrixXd logTransition, std::vector<Gaussian> emissions);

    int states() const { return static_cast<int>(logPrior_.size()); }  // k
    int dims() const { return emissions_.empty() ? 0 : emissions_.front().dims(); }  // D
    const Eigen::VectorXd& logPrior() const { return logPrior_; }            // k
    const Eigen::MatrixXd& logTransition() const { return logTransition_; }  // k × k, row = from
    const std::vector<Gaussian>& emissions() const { return emissions_; }

    // The same chain with other emissions (k Gaussians of any one dimension).
    Hmm withEmissions(std::vector<Gaussian> emissions) const;

    // For a sequence D × T (T >= 1, finite, D == dims(), else
    // hf::InvalidArgument):
    Eigen::MatrixXd logEmission(const Eigen::MatrixXd& sequence) const;  // k × T
    double logLikelihood(const Eigen::MatrixXd& sequence) const;         // log P(o_1..T)
    Posteriors posteriors(const Eigen::MatrixXd& sequence) const;
    ViterbiPath viterbi(const Eigen::MatrixXd& sequence) const;

private:
    Eigen::VectorXd logPrior_;
    Eigen::MatrixXd logTransition_;
    std::vector<Gaussian> emissions_;
};

// The report (em_report.hpp: history, log-likelihood, winning restart...;
// log-likelihoods are Σ_s log P(sequence s)), the winning restart's model
// and its posteriors.
struct HmmFit : EmReport {
    Hmm model;
    // k × ΣT_s: γ of every frame under model, sequences side by side in
    // input order (sequence s starts at column Σ_{r<s} T_r).
    Eigen::MatrixXd gamma;
};

// Requires: at least one sequence, every one D × T_s with D >= 1, T_s >= 1,
// one D, finite values, options in range (else hf::InvalidArgument);
// ΣT_s >= states and non-zero variance (else hf::DataError). Ensures:
// deterministic for a given seed; progress (if set) is called after every E
// step of every restart.
HmmFit fitHmm(const std::vector<Eigen::MatrixXd>& sequences, const HmmOptions& options = {},
              const FitProgress& progress = {});

}  // namespace hf::stats
