// Gaussian HMM: the model value type and Baum–Welch over many sequences.
#include "hierface/stats/hmm.hpp"

#include "hierface/core/error.hpp"
#include "hmm_internal.hpp"
#include "mixture_em.hpp"

#include <cmath>
#include <string>
#include <utility>

namespace hf::stats {

namespace {

void checkEmissionSet(Eigen::Index states, const std::vector<Gaussian>& emissions)
{
    if (static_cast<Eigen::Index>(emissions.size()) != states)
        throw InvalidArgument("An HMM of " + std::to_string(states) + " states cannot take " +
                              std::to_string(emissions.size()) + " emission Gaussians.");
    for (const Gaussian& g : emissions)
        if (g.dims() < 1 || g.dims() != emissions.front().dims())
            throw InvalidArgument("The emission Gaussians of an HMM must share one dimension.");
}

// The frames of every sequence side by side (D × ΣT) and where each is.
struct Frames {
    Eigen::MatrixXd all;
    std::vector<detail::SequenceSpan> spans;
};

Frames concatenate(const std::vector<Eigen::MatrixXd>& sequences)
{
    if (sequences.empty()) throw InvalidArgument("HMM training needs at least one sequence.");
    const Eigen::Index dims = sequences.front().rows();
    Frames f;
    Eigen::Index total = 0;
    for (std::size_t s = 0; s < sequences.size(); ++s) {
        if (sequences[s].rows() != dims)
            throw InvalidArgument("HMM training sequence " + std::to_string(s) + " has " +
                                  std::to_string(sequences[s].rows()) + " dimensions, not " +
                                  std::to_string(dims) + ".");
        if (sequences[s].cols() < 1)
            throw InvalidArgument("HMM training sequence " + std::to_string(s) + " has no frames.");
        f.spans.push_back({total, sequences[s].cols()});
        total += sequences[s].cols();
    }
    f.all.resize(dims, total);
    for (std::size_t s = 0; s < sequences.size(); ++s)
        f.all.middleCols(f.spans[s].start, f.spans[s].length) = sequences[s];
    return f;
}

Eigen::MatrixXd initialTransitions(int states, double selfTransition)
{
    if (states == 1) return Eigen::MatrixXd::Ones(1, 1);
    Eigen::MatrixXd a =
        Eigen::MatrixXd::Constant(states, states, (1.0 - selfTransition) / (states - 1));
    a.diagonal().setConstant(selfTransition);
    return a;
}

}  // namespace

Hmm::Hmm(Eigen::VectorXd logPrior, Eigen::MatrixXd logTransition, std::vector<Gaussian> emissions)
    : logPrior_(std::move(logPrior)),
      logTransition_(std::move(logTransition)),
      emissions_(std::move(emissions))
{
    detail::checkChain(logPrior_, logTransition_);
    checkEmissionSet(logPrior_.size(), emissions_);
}

Hmm Hmm::withEmissions(std::vector<Gaussian> emissions) const
{
    return Hmm(logPrior_, logTransition_, std::move(emissions));
}

Eigen::MatrixXd Hmm::logEmission(const Eigen::MatrixXd& sequence) const
{
    if (sequence.cols() < 1) throw InvalidArgument("An HMM cannot score a sequence of no frames.");
    return logDensityMatrix(emissions_, sequence);
}

double Hmm::logLikelihood(const Eigen::MatrixXd& sequence) const
{
    return posteriors(sequence).logLikelihood;
}

Posteriors Hmm::posteriors(const Eigen::MatrixXd& sequence) const
{
    return forwardBackward(logPrior_, logTransition_, logEmission(sequence));
}

ViterbiPath Hmm::viterbi(const Eigen::MatrixXd& sequence) const
{
    return hf::stats::viterbi(logPrior_, logTransition_, logEmission(sequence));
}

HmmFit fitHmm(const std::vector<Eigen::MatrixXd>& sequences, const HmmOptions& options,
              const FitProgress& progress)
{
    const detail::EmSettings settings = detail::emSettings("HMM", options.states, options);
    detail::checkEmSettings(settings);
    if (options.states > 1 && !(options.selfTransition > 0.0 && options.selfTransition < 1.0))
        throw InvalidArgument("HMM selfTransition " + std::to_string(options.selfTransition) +
                              " must lie strictly between 0 and 1.");
    const Frames frames = concatenate(sequences);
    const double ridge = detail::checkEmData(settings, frames.all);

    const int k = options.states;
    const Eigen::Index total = frames.all.cols();
    const std::size_t count = sequences.size();
    const std::vector<std::vector<detail::SequenceSpan>> groups =
        detail::lockstepGroups(frames.spans);
    detail::ForwardBackwardWork work;
    work.reserve(k, groups);
    Eigen::MatrixXd gamma(k, total), sums(k, k);
    Eigen::VectorXd frameQuality(total), occupancy;

    HmmFit best;
    static_cast<EmReport&>(best) = detail::emptyReport();
    for (int restart = 0; restart < options.restarts; ++restart) {
        std::vector<Gaussian> emissions =
            detail::kmeansStart(frames.all, k, options.kmeansIterations,
                                detail::restartSeed(options.seed, restart), ridge)
                .components;
        Eigen::VectorXd prior = Eigen::VectorXd::Constant(k, 1.0 / k);
        Eigen::MatrixXd transition = initialTransitions(k, options.selfTransition);
        detail::RestartTrace trace(settings, total, restart, progress);
        for (;;) {
            const Eigen::MatrixXd logEmission = logDensityMatrix(emissions, frames.all);
            sums.setZero();
            double ll = 0.0;
            for (const std::vector<detail::SequenceSpan>& group : groups)
                ll += detail::forwardBackwardGroup(prior, transition, logEmission, group, work,
                                                   gamma, &frameQuality, &sums);
            if (trace.afterEStep(ll)) break;

            prior.setZero();
            for (const detail::SequenceSpan& span : frames.spans) prior += gamma.col(span.start);
            prior /= static_cast<double>(count);
            const Eigen::MatrixXd expected = transition.cwiseProduct(sums);
            for (int i = 0; i < k; ++i) {
                const double out = expected.row(i).sum();
                if (out > 0.0) transition.row(i) = expected.row(i) / out;
            }
            trace.afterMStep(detail::reestimateComponents(frames.all, gamma, ridge,
                                                          options.minOccupancy, frameQuality,
                                                          emissions, occupancy));
        }
        if (trace.fileInto(best)) {
            best.model = Hmm(prior.array().log().matrix(), transition.array().log().matrix(),
                             std::move(emissions));
            best.gamma = gamma;
        }
    }
    if (best.model.states() == 0)
        throw DataError("HMM log-likelihood is not a number on every restart.");
    return best;
}

}  // namespace hf::stats
