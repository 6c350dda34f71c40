// HMM recursions: scaled forward–backward and log-space Viterbi.
#include "hierface/core/error.hpp"
#include "hierface/stats/hmm.hpp"
#include "hmm_internal.hpp"

#include <algorithm>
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
// Lockstep group shape: at most this many sequences, and frames × sequences
// at most kSlotFrames (about 8 MB per k = 120 work matrix).
constexpr Eigen::Index kMaxSlots = 32;
constexpr Eigen::Index kSlotFrames = 8192;

bool isLogDistribution(const Eigen::Ref<const Eigen::VectorXd>& logP)
{
    if (logP.array().isNaN().any() ||
        (logP.array() == std::numeric_limits<double>::infinity()).any())
        return false;
    return std::abs(logP.array().exp().sum() - 1.0) <= kChainTolerance;
}

}  // namespace

void ForwardBackwardWork::reserve(Eigen::Index states,
                                  const std::vector<std::vector<SequenceSpan>>& groups)
{
    Eigen::Index slots = 1, frames = 1, columns = 1;
    for (const std::vector<SequenceSpan>& group : groups) {
        const Eigen::Index count = static_cast<Eigen::Index>(group.size());
        slots = std::max(slots, count);
        frames = std::max(frames, group.front().length);
        columns = std::max(columns, count * group.front().length);
    }
    if (emission.rows() != states || emission.cols() < columns) {
        emission.resize(states, columns);
        alpha.resize(states, columns);
        weighted.resize(states, columns);
        scale.resize(columns);
        top.resize(columns);
    }
    if (beta.rows() != states || beta.cols() < slots) {
        beta.resize(states, slots);
        next.resize(states, slots);
    }
    if (active.size() < static_cast<std::size_t>(frames))
        active.resize(static_cast<std::size_t>(frames));
}

std::vector<std::vector<SequenceSpan>> lockstepGroups(const std::vector<SequenceSpan>& spans)
{
    std::vector<SequenceSpan> sorted = spans;
    std::stable_sort(
        sorted.begin(), sorted.end(),
        [](const SequenceSpan& a, const SequenceSpan& b) { return a.length > b.length; });
    std::vector<std::vector<SequenceSpan>> groups;
    for (std::size_t i = 0; i < sorted.size();) {
        const Eigen::Index slots = std::max<Eigen::Index>(
            1, std::min<Eigen::Index>(kMaxSlots, kSlotFrames / sorted[i].length));
        const std::size_t end = std::min(sorted.size(), i + static_cast<std::size_t>(slots));
        groups.emplace_back(sorted.begin() + static_cast<std::ptrdiff_t>(i),
                            sorted.begin() + static_cast<std::ptrdiff_t>(end));
        i = end;
    }
    return groups;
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

double forwardBackwardGroup(const Eigen::VectorXd& prior, const Eigen::MatrixXd& transition,
                            const Eigen::Ref<const Eigen::MatrixXd>& logEmission,
                            const std::vector<SequenceSpan>& group, ForwardBackwardWork& work,
                            Eigen::Ref<Eigen::MatrixXd> gamma, Eigen::VectorXd* frameLogLikelihood,
                            Eigen::MatrixXd* transitionSums)
{
    const Eigen::Index slots = static_cast<Eigen::Index>(group.size());
    const Eigen::Index frames = group.front().length;  // the longest: sorted
    for (Eigen::Index t = 0, a = slots; t < frames; ++t) {
        while (a > 0 && group[static_cast<std::size_t>(a - 1)].length <= t) --a;
        work.active[static_cast<std::size_t>(t)] = static_cast<int>(a);
    }

    double logLikelihood = 0.0;
    for (Eigen::Index t = 0; t < frames; ++t) {
        const Eigen::Index a = work.active[static_cast<std::size_t>(t)], first = t * slots;
        for (Eigen::Index g = 0; g < a; ++g) {
            const auto logB = logEmission.col(group[static_cast<std::size_t>(g)].start + t);
            const double top = logB.maxCoeff();
            work.top(first + g) = top;
            work.emission.col(first + g) = (logB.array() - top).max(kEmissionFloor).exp().matrix();
        }
        auto alpha = work.alpha.middleCols(first, a);
        if (t == 0) {
            alpha = work.emission.middleCols(first, a).array().colwise() * prior.array();
        } else {
            work.next.leftCols(a).noalias() =
                transition.transpose() * work.alpha.middleCols(first - slots, a);
            alpha = work.next.leftCols(a).cwiseProduct(work.emission.middleCols(first, a));
        }
        // Positive: each predicted column sums to 1 and every emission is
        // at least e^−700 (the prior and transition rows are distributions).
        work.scale.segment(first, a) = alpha.colwise().sum().transpose();
        alpha.array().rowwise() /= work.scale.segment(first, a).transpose().array();
        // Slots of finished sequences take part in the transition-count
        // product below: they must hold zeros, not stale values.
        work.alpha.middleCols(first + a, slots - a).setZero();
        for (Eigen::Index g = 0; g < a; ++g) {
            const double frameLl = std::log(work.scale(first + g)) + work.top(first + g);
            logLikelihood += frameLl;
            if (frameLogLikelihood)
                (*frameLogLikelihood)(group[static_cast<std::size_t>(g)].start + t) = frameLl;
        }
    }

    for (Eigen::Index t = frames - 1; t >= 0; --t) {
        const Eigen::Index a = work.active[static_cast<std::size_t>(t)], first = t * slots;
        // Sequences whose last frame is t start their backward pass here.
        const Eigen::Index running =
            t + 1 < frames ? work.active[static_cast<std::size_t>(t + 1)] : 0;
        work.beta.middleCols(running, a - running).setOnes();
        for (Eigen::Index g = 0; g < a; ++g)
            gamma.col(group[static_cast<std::size_t>(g)].start + t) =
                work.alpha.col(first + g).cwiseProduct(work.beta.col(g));
        if (t == 0) break;
        auto weighted = work.weighted.middleCols(first, a);
        weighted = work.emission.middleCols(first, a).cwiseProduct(work.beta.leftCols(a));
        weighted.array().rowwise() /= work.scale.segment(first, a).transpose().array();
        work.weighted.middleCols(first + a, slots - a).setZero();
        work.beta.leftCols(a).noalias() = transition * weighted;
    }
    if (transitionSums && frames > 1)
        transitionSums->noalias() +=
            work.alpha.leftCols((frames - 1) * slots) *
            work.weighted.middleCols(slots, (frames - 1) * slots).transpose();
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
    const std::vector<detail::SequenceSpan> whole{{0, logEmission.cols()}};
    detail::ForwardBackwardWork work;
    work.reserve(logPrior.size(), {whole});
    Posteriors out;
    out.gamma.resize(logPrior.size(), logEmission.cols());
    out.logLikelihood = detail::forwardBackwardGroup(
        logPrior.array().exp().matrix(), logTransition.array().exp().matrix(), logEmission, whole,
        work, out.gamma, nullptr, nullptr);
    return out;
}

}  // namespace hf::stats
