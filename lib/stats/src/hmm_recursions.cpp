// HMM recursions: scaled forward–backward and log-space Viterbi.
#include "hierface/core/error.hpp"
#include "hierface/stats/hmm.hpp"
#include "hmm_internal.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace hf::stats {

namespace detail {

namespace {

// Emission log-likelihoods below the frame's best by more than this are
// raised to it (see hmm.hpp, Numerics).
constexpr double kEmissionFloor = -700.0;
constexpr double kChainTolerance = 1e-6;

bool isLogDistribution(const Eigen::Ref<const Eigen::VectorXd>& logP)
{
    if (logP.array().isNaN().any() || (logP.array() == std::numeric_limits<double>::infinity()).any())
        return false;
    return std::abs(logP.array().exp().sum() - 1.0) <= kChainTolerance;
}

}  // namespace

void ForwardBackwardWork::reserve(Eigen::Index states, Eigen::Index frames)
{
    if (emission.rows() == states && emission.cols() >= frames) return;
    emission.resize(states, frames);
    alpha.resize(states, frames);
    weighted.resize(states, frames);
    scale.resize(frames);
    frameLogLikelihood.resize(frames);
    beta.resize(states);
    next.resize(states);
}

void checkChain(const Eigen::VectorXd& logPrior, const Eigen::MatrixXd& logTransition)
{
    const Eigen::Index k = logPrior.size();
    if (k < 1) throw InvalidArgument("An HMM needs at least one state.");
    if (logTransition.rows() != k || logTransition.cols() != k)
        throw InvalidArgument("An HMM of " + std::to_string(k) + " states cannot take a " +
                              std::to_string(logTransition.rows()) + " × " +
                              std::to_string(logTransition.cols()) + " transition matrix.");
    if (!isLogDistribution(logPrior))
        throw InvalidArgument("The HMM log prior is not a probability distribution.");
    for (Eigen::Index i = 0; i < k; ++i)
        if (!isLogDistribution(logTransition.row(i).transpose()))
            throw InvalidArgument("Row " + std::to_string(i) +
                                  " of the HMM log transitions is not a probability distribution.");
}

void checkEmission(Eigen::Index states, const Eigen::MatrixXd& logEmission)
{
    if (logEmission.rows() != states)
        throw InvalidArgument("An HMM of " + std::to_string(states) +
                              " states cannot take an emission matrix of " +
                              std::to_string(logEmission.rows()) + " rows.");
    if (logEmission.cols() < 1) throw InvalidArgument("The HMM emission matrix has no frames.");
    if (!logEmission.allFinite())
        throw InvalidArgument("The HMM emission matrix has a non-finite value.");
}

double scaledForwardBackward(const Eigen::VectorXd& prior, const Eigen::MatrixXd& transition,
                             const Eigen::Ref<const Eigen::MatrixXd>& logEmission,
                             ForwardBackwardWork& work, Eigen::Ref<Eigen::MatrixXd> gamma,
                             Eigen::MatrixXd* transitionSums)
{
    const Eigen::Index frames = logEmission.cols();
    double logLikelihood = 0.0;
    for (Eigen::Index t = 0; t < frames; ++t) {
        const double top = logEmission.col(t).maxCoeff();
        work.emission.col(t) =
            (logEmission.col(t).array() - top).max(kEmissionFloor).exp().matrix();
        if (t == 0) {
            work.alpha.col(0) = prior.cwiseProduct(work.emission.col(0));
        } else {
            work.next.noalias() = transition.transpose() * work.alpha.col(t - 1);
            work.alpha.col(t) = work.next.cwiseProduct(work.emission.col(t));
        }
        // Positive: the predicted column sums to 1 and every emission is at
        // least e^−700 (the prior and transition rows are distributions).
        const double c = work.alpha.col(t).sum();
        work.alpha.col(t) /= c;
        work.scale(t) = c;
        work.frameLogLikelihood(t) = std::log(c) + top;
        logLikelihood += work.frameLogLikelihood(t);
    }

    work.beta.setOnes();
    for (Eigen::Index t = frames - 1; t >= 0; --t) {
        gamma.col(t) = work.alpha.col(t).cwiseProduct(work.beta);
        if (t == 0) break;
        work.weighted.col(t) = work.emission.col(t).cwiseProduct(work.beta) / work.scale(t);
        work.beta.noalias() = transition * work.weighted.col(t);
    }
    if (transitionSums && frames > 1)
        transitionSums->noalias() += work.alpha.leftCols(frames - 1) *
                                     work.weighted.middleCols(1, frames - 1).transpose();
    return logLikelihood;
}

}  // namespace detail

ViterbiPath viterbi(const Eigen::VectorXd& logPrior, const Eigen::MatrixXd& logTransition,
                    const Eigen::MatrixXd& logEmission)
{
    detail::checkChain(logPrior, logTransition);
    detail::checkEmission(logPrior.size(), logEmission);
    const Eigen::Index k = logPrior.size();
    const Eigen::Index frames = logEmission.cols();

    Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic> from(k, frames);
    Eigen::VectorXd delta = logPrior + logEmission.col(0);
    Eigen::VectorXd next(k);
    for (Eigen::Index t = 1; t < frames; ++t) {
        for (Eigen::Index j = 0; j < k; ++j) {
            Eigen::Index best = 0;
            next(j) = (delta + logTransition.col(j)).maxCoeff(&best) + logEmission(j, t);
            from(j, t) = static_cast<int>(best);
        }
        delta.swap(next);
    }
    ViterbiPath path;
    Eigen::Index last = 0;
    path.logProbability = delta.maxCoeff(&last);
    path.states.resize(frames);
    path.states(frames - 1) = static_cast<int>(last);
    for (Eigen::Index t = frames - 1; t > 0; --t) path.states(t - 1) = from(path.states(t), t);
    return path;
}

Posteriors forwardBackward(const Eigen::VectorXd& logPrior, const Eigen::MatrixXd& logTransition,
                           const Eigen::MatrixXd& logEmission)
{
    detail::checkChain(logPrior, logTransition);
    detail::checkEmission(logPrior.size(), logEmission);
    detail::ForwardBackwardWork work;
    work.reserve(logPrior.size(), logEmission.cols());
    Posteriors out;
    out.gamma.resize(logPrior.size(), logEmission.cols());
    out.logLikelihood =
        detail::scaledForwardBackward(logPrior.array().exp().matrix(),
                                      logTransition.array().exp().matrix(), logEmission, work,
                                      out.gamma, nullptr);
    return out;
}

}  // namespace hf::stats
