// Tests for the Gaussian HMM of lib/stats: Baum–Welch on sequences sampled
// from a known model, forward–backward against brute-force enumeration,
// Viterbi with built-in and external emissions. Fixed seeds throughout.
#include "hierface/core/error.hpp"
#include "hierface/stats/fixed_lag_viterbi.hpp"
#include "hierface/stats/gaussian.hpp"
#include "hierface/stats/hmm.hpp"

#include <gtest/gtest.h>

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "em_report_checks.hpp"

namespace hf::stats {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Eigen::VectorXi;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Sampled {
    std::vector<MatrixXd> sequences;
    std::vector<VectorXi> states;
};

// Sequences drawn from (prior, transition, emissions), probabilities given
// linearly.
Sampled sample(const VectorXd& prior, const MatrixXd& transition,
               const std::vector<Gaussian>& emissions, int count, int frames, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal;
    auto draw = [&rng](const VectorXd& p) {
        std::discrete_distribution<int> d(p.data(), p.data() + p.size());
        return d(rng);
    };
    Sampled out;
    const int dims = emissions.front().dims();
    for (int s = 0; s < count; ++s) {
        MatrixXd x(dims, frames);
        VectorXi q(frames);
        for (int t = 0; t < frames; ++t) {
            q(t) = t == 0 ? draw(prior) : draw(transition.row(q(t - 1)).transpose());
            VectorXd z(dims);
            for (int i = 0; i < dims; ++i) z(i) = normal(rng);
            const Gaussian& g = emissions[static_cast<std::size_t>(q(t))];
            x.col(t) = g.mean() + g.choleskyFactor() * z;
        }
        out.sequences.push_back(x);
        out.states.push_back(q);
    }
    return out;
}

// The known 3-state model: means 6 apart (at least 6 / √1.5 ≈ 4.9 standard
// deviations), strong self-loops, asymmetric off-diagonal transitions.
struct Known {
    VectorXd prior = (VectorXd(3) << 0.6, 0.3, 0.1).finished();
    MatrixXd transition = (MatrixXd(3, 3) << 0.85, 0.10, 0.05,  //
                           0.05, 0.85, 0.10,                    //
                           0.10, 0.05, 0.85)
                              .finished();
    std::vector<Gaussian> emissions;

    Known()
    {
        const MatrixXd means = (MatrixXd(2, 3) << 0.0, 6.0, 0.0,  //
                                0.0, 0.0, 6.0)
                                   .finished();
        const MatrixXd covs[3] = {(MatrixXd(2, 2) << 1.0, 0.3, 0.3, 0.8).finished(),
                                  (MatrixXd(2, 2) << 1.5, -0.4, -0.4, 0.6).finished(),
                                  (MatrixXd(2, 2) << 0.7, 0.0, 0.0, 1.2).finished()};
        for (int j = 0; j < 3; ++j) emissions.emplace_back(means.col(j), covs[j]);
    }
    Hmm model() const
    {
        return Hmm(prior.array().log().matrix(), transition.array().log().matrix(), emissions);
    }
};

Sampled sampleKnown(int count, int frames, std::uint64_t seed)
{
    const Known known;
    return sample(known.prior, known.transition, known.emissions, count, frames, seed);
}

HmmOptions optionsFor(int states, int restarts, std::uint64_t seed = 1)
{
    HmmOptions o;
    o.states = states;
    o.restarts = restarts;
    o.seed = seed;
    return o;
}

// fitted state matched to each true state by nearest mean (a bijection).
std::vector<int> matchStates(const Hmm& fitted, const std::vector<Gaussian>& truth)
{
    std::vector<int> match;
    for (const Gaussian& g : truth) {
        int best = 0;
        for (int j = 1; j < fitted.states(); ++j)
            if ((fitted.emissions()[j].mean() - g.mean()).norm() <
                (fitted.emissions()[best].mean() - g.mean()).norm())
                best = j;
        match.push_back(best);
    }
    std::vector<int> sorted = match;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_TRUE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());
    return match;
}

double pathAccuracy(const VectorXi& path, const VectorXi& truth, const std::vector<int>& match)
{
    int right = 0;
    for (int t = 0; t < path.size(); ++t)
        right += path(t) == match[static_cast<std::size_t>(truth(t))];
    return static_cast<double>(right) / static_cast<double>(path.size());
}

std::vector<int> identity3()
{
    return {0, 1, 2};
}

TEST(Hmm, BaumWelchRecoversAKnownModel)
{
    const Known known;
    const Sampled data = sampleKnown(60, 80, 1);
    HmmOptions o = optionsFor(3, 2, 4);
    std::vector<double> seen;
    const HmmFit fit = fitHmm(data.sequences, o, [&](int restart, int, double ll) {
        if (restart == 1) seen.push_back(ll);
    });
    ASSERT_EQ(fit.model.states(), 3);
    ASSERT_EQ(fit.model.dims(), 2);
    EXPECT_TRUE(fit.converged);
    EXPECT_EQ(fit.reseeds, 0);

    // Log-likelihood never decreases and belongs to the returned model.
    ASSERT_GE(fit.history.size(), 3u);
    for (std::size_t i = 1; i < fit.history.size(); ++i)
        EXPECT_GE(fit.history[i], fit.history[i - 1] - 1e-9 * std::abs(fit.history[i - 1]));
    EXPECT_EQ(fit.history.back(), fit.logLikelihood);
    if (fit.restart == 1) {
        EXPECT_EQ(seen, fit.history);
    }
    double total = 0.0;
    for (const MatrixXd& s : data.sequences) total += fit.model.logLikelihood(s);
    EXPECT_NEAR(total, fit.logLikelihood, 1e-9 * std::abs(total));

    // About 1600 transitions leave each state: a transition probability is
    // estimated to √(0.85·0.15/1600) ≈ 0.009 (1 s.d.), a mean coordinate to
    // √(1.5/1600) ≈ 0.03; the bounds are 4-5 s.d.
    const std::vector<int> match = matchStates(fit.model, known.emissions);
    const MatrixXd a = fit.model.logTransition().array().exp();
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(a.row(i).sum(), 1.0, 1e-12);
        for (int j = 0; j < 3; ++j)
            EXPECT_NEAR(a(match[i], match[j]), known.transition(i, j), 0.04) << i << "→" << j;
        EXPECT_LE((fit.model.emissions()[match[i]].mean() - known.emissions[i].mean()).norm(),
                  0.15);
        EXPECT_LE((fit.model.emissions()[match[i]].covariance() - known.emissions[i].covariance())
                      .cwiseAbs()
                      .maxCoeff(),
                  0.2);
    }

    // Viterbi with the fitted model finds the true states (≥ 95 %).
    int right = 0, frames = 0;
    for (std::size_t s = 0; s < data.sequences.size(); ++s) {
        const ViterbiPath p = fit.model.viterbi(data.sequences[s]);
        right += static_cast<int>(
            std::lround(pathAccuracy(p.states, data.states[s], match) * p.states.size()));
        frames += static_cast<int>(p.states.size());
    }
    EXPECT_GE(static_cast<double>(right) / frames, 0.95);

    // The returned γ is the posterior of every frame under the returned
    // model, sequences side by side.
    ASSERT_EQ(fit.gamma.rows(), 3);
    ASSERT_EQ(fit.gamma.cols(), 60 * 80);
    for (int s : {0, 17, 59}) {
        const Posteriors post = fit.model.posteriors(data.sequences[static_cast<std::size_t>(s)]);
        EXPECT_LE((post.gamma - fit.gamma.middleCols(s * 80, 80)).cwiseAbs().maxCoeff(), 1e-9);
    }
    EXPECT_LE((fit.gamma.colwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
}

// log Σ exp(v), for the reference recursions below.
double logSumExp(const VectorXd& v)
{
    const double top = v.maxCoeff();
    return top + std::log((v.array() - top).exp().sum());
}

// One Baum–Welch M step from `model`, written out in log space with plain
// loops (independent of the library's scaled lockstep recursions): prior,
// transitions and the γ-weighted Gaussians (ridge included).
Hmm referenceBaumWelchStep(const Hmm& model, const std::vector<MatrixXd>& sequences, double ridge)
{
    const int k = model.states();
    const MatrixXd& logA = model.logTransition();
    VectorXd prior = VectorXd::Zero(k);
    MatrixXd counts = MatrixXd::Zero(k, k);
    MatrixXd all(model.dims(), 0), gammaAll(k, 0);
    for (const MatrixXd& x : sequences) {
        const MatrixXd logB = model.logEmission(x);
        const int frames = static_cast<int>(x.cols());
        MatrixXd la(k, frames), lb(k, frames);
        for (int j = 0; j < k; ++j) la(j, 0) = model.logPrior()(j) + logB(j, 0);
        for (int t = 1; t < frames; ++t)
            for (int j = 0; j < k; ++j)
                la(j, t) = logSumExp(la.col(t - 1) + logA.col(j)) + logB(j, t);
        lb.col(frames - 1).setZero();
        for (int t = frames - 2; t >= 0; --t)
            for (int i = 0; i < k; ++i)
                lb(i, t) = logSumExp(logA.row(i).transpose() + logB.col(t + 1) + lb.col(t + 1));
        const double logP = logSumExp(la.col(frames - 1));
        const MatrixXd gamma = (la + lb).array() - logP;
        prior += gamma.col(0).array().exp().matrix();
        for (int t = 0; t + 1 < frames; ++t)
            for (int i = 0; i < k; ++i)
                for (int j = 0; j < k; ++j)
                    counts(i, j) +=
                        std::exp(la(i, t) + logA(i, j) + logB(j, t + 1) + lb(j, t + 1) - logP);
        all.conservativeResize(Eigen::NoChange, all.cols() + frames);
        all.rightCols(frames) = x;
        gammaAll.conservativeResize(Eigen::NoChange, gammaAll.cols() + frames);
        gammaAll.rightCols(frames) = gamma.array().exp().matrix();
    }
    prior /= static_cast<double>(sequences.size());
    for (int i = 0; i < k; ++i) counts.row(i) /= counts.row(i).sum();
    std::vector<Gaussian> emissions;
    for (int j = 0; j < k; ++j)
        emissions.push_back(weightedGaussian(all, gammaAll.row(j).transpose(), ridge));
    return Hmm(prior.array().log().matrix(), counts.array().log().matrix(), emissions);
}

TEST(Hmm, SequencesOfMixedLengthsMatchTheReferenceRecursions)
{
    // 45 sequences of lengths 1 to 150 in no order and one of 9000 frames:
    // several lockstep groups (at most 32 sequences and 8192 slot-frames
    // each, the long one alone), sequences ending at different frames,
    // groups of different shapes sharing one work space.
    std::vector<MatrixXd> sequences;
    for (int s = 0; s < 45; ++s) {
        const int length = s % 7 == 3 ? 1 : 1 + (s * 37) % 150;
        sequences.push_back(
            sampleKnown(1, length, static_cast<std::uint64_t>(20 + s)).sequences[0]);
        if (s == 20) sequences.push_back(sampleKnown(1, 9000, 19).sequences[0]);
    }
    HmmOptions o = optionsFor(3, 1, 2);
    o.tolerance = 0.0;
    o.maxIterations = 2;
    const HmmFit two = fitHmm(sequences, o);
    o.maxIterations = 3;
    const HmmFit three = fitHmm(sequences, o);
    ASSERT_EQ(three.reseeds, 0);
    ASSERT_EQ(three.iterations, 3);

    // The returned γ and log-likelihood are those of one-sequence calls.
    double total = 0.0;
    for (std::size_t s = 0, first = 0; s < sequences.size(); first += sequences[s].cols(), ++s) {
        const Posteriors post = three.model.posteriors(sequences[s]);
        total += post.logLikelihood;
        EXPECT_LE(
            (post.gamma - three.gamma.middleCols(first, sequences[s].cols())).cwiseAbs().maxCoeff(),
            1e-10)
            << "sequence " << s;
    }
    EXPECT_NEAR(total, three.logLikelihood, 1e-9 * std::abs(total));

    // The third M step is the textbook update of the second's model. The
    // log-space reference adds and subtracts log-probabilities of about
    // −4·10⁴ for the long sequence, so agreement is to ~10⁻¹⁰, not ε.
    MatrixXd all(2, 0);
    for (const MatrixXd& x : sequences) {
        all.conservativeResize(Eigen::NoChange, all.cols() + x.cols());
        all.rightCols(x.cols()) = x;
    }
    const Hmm ref =
        referenceBaumWelchStep(two.model, sequences, o.regularisation * meanVariance(all));
    EXPECT_LE(
        (ref.logPrior().array().exp() - three.model.logPrior().array().exp()).abs().maxCoeff(),
        1e-9);
    EXPECT_LE((ref.logTransition().array().exp() - three.model.logTransition().array().exp())
                  .abs()
                  .maxCoeff(),
              1e-9);
    for (int j = 0; j < 3; ++j) {
        EXPECT_LE((ref.emissions()[j].mean() - three.model.emissions()[j].mean()).norm(), 1e-9);
        EXPECT_LE(
            (ref.emissions()[j].covariance() - three.model.emissions()[j].covariance()).norm(),
            1e-9);
    }
}

TEST(Hmm, ViterbiOfTheTrueModelOnWellSeparatedEmissions)
{
    const Known known;
    const Hmm truth = known.model();
    const Sampled data = sampleKnown(10, 200, 2);
    for (std::size_t s = 0; s < data.sequences.size(); ++s) {
        const ViterbiPath p = truth.viterbi(data.sequences[s]);
        EXPECT_GE(pathAccuracy(p.states, data.states[s], identity3()), 0.95);
        // Its log-probability is that of the path it reports.
        const MatrixXd logE = truth.logEmission(data.sequences[s]);
        double lp = truth.logPrior()(p.states(0)) + logE(p.states(0), 0);
        for (int t = 1; t < p.states.size(); ++t)
            lp += truth.logTransition()(p.states(t - 1), p.states(t)) + logE(p.states(t), t);
        EXPECT_NEAR(p.logProbability, lp, 1e-9 * std::abs(lp));
        // ...and no more than the total probability of the sequence.
        EXPECT_LE(p.logProbability, truth.logLikelihood(data.sequences[s]));
    }
}

// A tiny model where every path can be enumerated: k = 2, T = 4.
struct Tiny {
    VectorXd logPrior = (VectorXd(2) << std::log(0.3), std::log(0.7)).finished();
    MatrixXd logTransition = (MatrixXd(2, 2) << std::log(0.6), std::log(0.4),  //
                              std::log(0.25), std::log(0.75))
                                 .finished();
    MatrixXd logEmission = (MatrixXd(2, 4) << -1.0, -3.5, -0.2, -2.0,  //
                            -2.2, -0.4, -1.9, -1.1)
                               .finished();
};

TEST(Hmm, ForwardBackwardAgreesWithBruteForce)
{
    const Tiny m;
    MatrixXd gamma = MatrixXd::Zero(2, 4);
    double total = 0.0, bestLog = -kInf;
    VectorXi bestPath(4);
    for (int code = 0; code < 16; ++code) {
        VectorXi q(4);
        for (int t = 0; t < 4; ++t) q(t) = (code >> t) & 1;
        double lp = m.logPrior(q(0)) + m.logEmission(q(0), 0);
        for (int t = 1; t < 4; ++t) lp += m.logTransition(q(t - 1), q(t)) + m.logEmission(q(t), t);
        total += std::exp(lp);
        for (int t = 0; t < 4; ++t) gamma(q(t), t) += std::exp(lp);
        if (lp > bestLog) {
            bestLog = lp;
            bestPath = q;
        }
    }
    gamma /= total;

    const Posteriors post = forwardBackward(m.logPrior, m.logTransition, m.logEmission);
    EXPECT_NEAR(post.logLikelihood, std::log(total), 1e-12);
    EXPECT_LE((post.gamma - gamma).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((post.gamma.colwise().sum().array() - 1.0).abs().maxCoeff(), 1e-14);

    const ViterbiPath path = viterbi(m.logPrior, m.logTransition, m.logEmission);
    EXPECT_EQ(path.states, bestPath);
    EXPECT_NEAR(path.logProbability, bestLog, 1e-12);
}

TEST(Hmm, ForwardBackwardIsShiftInvariantAndSurvivesAnOutlier)
{
    const Tiny m;
    // Adding c_t to every emission of frame t scales the likelihood by
    // e^Σc and leaves γ alone; −800 is far below the double range of e^x.
    VectorXd shift(4);
    shift << -800.0, 300.0, -5.0, -1200.0;
    const MatrixXd shifted = m.logEmission.rowwise() + shift.transpose();
    const Posteriors a = forwardBackward(m.logPrior, m.logTransition, m.logEmission);
    const Posteriors b = forwardBackward(m.logPrior, m.logTransition, shifted);
    EXPECT_NEAR(b.logLikelihood, a.logLikelihood + shift.sum(), 1e-9);
    EXPECT_LE((a.gamma - b.gamma).cwiseAbs().maxCoeff(), 1e-12);

    // A frame far from every state keeps the posteriors finite and
    // normalised.
    const Known known;
    const Hmm truth = known.model();
    MatrixXd x = sampleKnown(1, 30, 3).sequences[0];
    x.col(12) << 1e3, -1e3;
    const Posteriors p = truth.posteriors(x);
    EXPECT_TRUE(std::isfinite(p.logLikelihood));
    EXPECT_TRUE(p.gamma.allFinite());
    EXPECT_LE((p.gamma.colwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
}

TEST(Hmm, ViterbiRespectsForbiddenTransitions)
{
    // Left-to-right chain 0 → 1 → 2 with emissions preferring the order
    // 2, 1, 0: the path must still be non-decreasing.
    VectorXd logPrior = (VectorXd(3) << 0.0, -kInf, -kInf).finished();
    MatrixXd logA(3, 3);
    logA << std::log(0.5), std::log(0.5), -kInf,  //
        -kInf, std::log(0.5), std::log(0.5),      //
        -kInf, -kInf, 0.0;
    MatrixXd logE(3, 6);
    logE << -9, -9, -5, -5, -1, -1,  //
        -5, -5, -1, -1, -5, -5,      //
        -1, -1, -5, -5, -9, -9;
    const ViterbiPath p = viterbi(logPrior, logA, logE);
    EXPECT_TRUE(std::isfinite(p.logProbability));
    EXPECT_EQ(p.states(0), 0);
    for (int t = 1; t < 6; ++t) EXPECT_GE(p.states(t), p.states(t - 1));
    const Posteriors post = forwardBackward(logPrior, logA, logE);
    EXPECT_EQ(post.gamma(1, 0), 0.0);
    EXPECT_TRUE(post.gamma.allFinite());
    EXPECT_LE((post.gamma.colwise().sum().array() - 1.0).abs().maxCoeff(), 1e-12);
}

TEST(Hmm, ExternalEmissionsDriveTheSharedChain)
{
    // The dual-input use: the chain of a model trained on x, Gaussians of a
    // second stream y = M x + noise estimated from the γ of x (the HMCM's
    // speech Gaussians), Viterbi on y alone.
    const Known known;
    const Sampled data = sampleKnown(40, 60, 5);
    HmmOptions o = optionsFor(3, 1);
    const HmmFit fit = fitHmm(data.sequences, o);

    const MatrixXd mix = (MatrixXd(3, 2) << 1.0, 0.5, -0.5, 1.0, 0.2, 0.2).finished();
    std::vector<MatrixXd> second;
    MatrixXd allSecond(3, 0);
    std::mt19937_64 rng(6);
    std::normal_distribution<double> normal(0.0, 0.2);
    for (const MatrixXd& x : data.sequences) {
        MatrixXd y = mix * x;
        for (Eigen::Index i = 0; i < y.size(); ++i) y.data()[i] += normal(rng);
        second.push_back(y);
        allSecond.conservativeResize(Eigen::NoChange, allSecond.cols() + y.cols());
        allSecond.rightCols(y.cols()) = y;
    }
    std::vector<Gaussian> speech;
    for (int j = 0; j < 3; ++j)
        speech.push_back(weightedGaussian(allSecond, fit.gamma.row(j).transpose(), 1e-6));
    const Hmm dual = fit.model.withEmissions(speech);
    EXPECT_EQ(dual.logTransition(), fit.model.logTransition());
    EXPECT_EQ(dual.logPrior(), fit.model.logPrior());
    EXPECT_EQ(dual.dims(), 3);

    const std::vector<int> match = matchStates(fit.model, known.emissions);
    for (std::size_t s = 0; s < 5; ++s) {
        const ViterbiPath builtIn = dual.viterbi(second[s]);
        const ViterbiPath external = viterbi(fit.model.logPrior(), fit.model.logTransition(),
                                             logDensityMatrix(speech, second[s]));
        EXPECT_EQ(builtIn.states, external.states);
        EXPECT_EQ(builtIn.logProbability, external.logProbability);
        EXPECT_GE(pathAccuracy(external.states, data.states[s], match), 0.9);
    }
}

TEST(Hmm, RestartsAreDeterministicAndPickTheBest)
{
    const Sampled data = sampleKnown(20, 50, 7);
    HmmOptions o = optionsFor(5, 4, 9);  // more states than the source: distinct optima
    o.maxIterations = 30;
    const HmmFit fit = fitHmm(data.sequences, o);
    test::expectTheBestRestartWon(fit, 4);
    const HmmFit again = fitHmm(data.sequences, o);
    EXPECT_EQ(again.history, fit.history);
    EXPECT_EQ(again.model.logTransition(), fit.model.logTransition());
}

TEST(Hmm, SingleStateIsTheGaussianOfAllFrames)
{
    const Sampled data = sampleKnown(4, 25, 8);
    HmmOptions o = optionsFor(1, 1);
    const HmmFit fit = fitHmm(data.sequences, o);
    MatrixXd all(2, 100);
    for (int s = 0; s < 4; ++s)
        all.middleCols(s * 25, 25) = data.sequences[static_cast<std::size_t>(s)];
    const Gaussian g =
        weightedGaussian(all, VectorXd::Ones(100), o.regularisation * meanVariance(all));
    EXPECT_LE((fit.model.emissions()[0].mean() - g.mean()).norm(), 1e-12);
    EXPECT_LE((fit.model.emissions()[0].covariance() - g.covariance()).norm(), 1e-12);
    EXPECT_NEAR(fit.logLikelihood, g.logDensities(all).sum(), 1e-9);
}

#if defined(HF_CAN_COUNT_ALLOCS)
// |N(0, 1)| draws, rows × cols: emission log-likelihoods for the
// allocation test.
MatrixXd normalsAbs(Eigen::Index rows, Eigen::Index cols)
{
    std::mt19937_64 rng(77);
    std::normal_distribution<double> normal;
    MatrixXd m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = std::abs(normal(rng));
    return m;
}

TEST(Hmm, RecursionsDoNotAllocatePerFrame)
{
    // The same number of allocations for 10 and 1000 frames: the work space
    // is sized up front and the frame loops allocate nothing.
    const int k = 8;
    MatrixXd logA = MatrixXd::Constant(k, k, std::log(0.3 / (k - 1)));
    logA.diagonal().setConstant(std::log(0.7));
    const VectorXd logPrior = VectorXd::Constant(k, -std::log(static_cast<double>(k)));
    auto allocations = [&](int frames, bool forwardBackwardPass) {
        const MatrixXd logE = -normalsAbs(k, frames);
        gAllocs = 0;
        gCountAllocs = true;
        if (forwardBackwardPass)
            forwardBackward(logPrior, logA, logE);
        else
            viterbi(logPrior, logA, logE);
        gCountAllocs = false;
        return gAllocs.load();
    };
    EXPECT_EQ(allocations(10, true), allocations(1000, true));
    EXPECT_EQ(allocations(10, false), allocations(1000, false));
    EXPECT_GE(allocations(10, true), 1);  // the counter sees the work space
}
#endif

TEST(Hmm, InvalidInputsThrow)
{
    const Known known;
    const Sampled data = sampleKnown(3, 10, 9);
    HmmOptions o = optionsFor(3, 1);
    EXPECT_THROW(fitHmm({}, o), InvalidArgument);
    std::vector<MatrixXd> seqs = data.sequences;
    seqs.push_back(MatrixXd(2, 0));
    EXPECT_THROW(fitHmm(seqs, o), InvalidArgument);
    seqs = data.sequences;
    seqs.push_back(MatrixXd::Zero(3, 5));
    EXPECT_THROW(fitHmm(seqs, o), InvalidArgument);
    seqs = data.sequences;
    seqs[1](0, 4) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(fitHmm(seqs, o), InvalidArgument);
    HmmOptions many = o;
    many.states = 31;
    EXPECT_THROW(fitHmm(data.sequences, many), DataError);
    HmmOptions loop = o;
    loop.selfTransition = 1.0;
    EXPECT_THROW(fitHmm(data.sequences, loop), InvalidArgument);
    loop.selfTransition = 0.0;
    EXPECT_THROW(fitHmm(data.sequences, loop), InvalidArgument);
    HmmOptions restarts = o;
    restarts.restarts = 0;
    EXPECT_THROW(fitHmm(data.sequences, restarts), InvalidArgument);

    const Tiny m;
    MatrixXd badRows = m.logTransition;
    badRows(1, 1) = std::log(0.5);  // row 1 sums to 0.75
    EXPECT_THROW(viterbi(m.logPrior, badRows, m.logEmission), InvalidArgument);
    EXPECT_THROW(forwardBackward(m.logPrior, badRows, m.logEmission), InvalidArgument);
    EXPECT_THROW(viterbi(VectorXd::Constant(2, std::log(0.4)), m.logTransition, m.logEmission),
                 InvalidArgument);
    EXPECT_THROW(viterbi(m.logPrior, m.logTransition, MatrixXd::Zero(3, 4)), InvalidArgument);
    EXPECT_THROW(viterbi(m.logPrior, m.logTransition, MatrixXd(2, 0)), InvalidArgument);
    MatrixXd infEmission = m.logEmission;
    infEmission(0, 2) = -kInf;
    EXPECT_THROW(forwardBackward(m.logPrior, m.logTransition, infEmission), InvalidArgument);
    EXPECT_THROW(Hmm(m.logPrior, m.logTransition, known.emissions), InvalidArgument);  // 3 ≠ 2
    EXPECT_THROW(known.model().viterbi(MatrixXd::Zero(3, 4)), InvalidArgument);
    EXPECT_THROW(known.model().withEmissions({known.emissions[0]}), InvalidArgument);
}

// Fixed-lag Viterbi (live decoding): without early commits the states
// are viterbi()'s exactly, pushed in any batches; with a lag of 5 frames
// on well-separated emissions they stay within a few frames of the
// offline path, every committed path is a possible one, and frames where
// all survivors agree do not change when committed.
TEST(Hmm, FixedLagViterbiMatchesViterbiAndCommitsConsistently)
{
    const Known known;
    const Hmm truth = known.model();
    const Sampled data = sampleKnown(2, 300, 5);
    const MatrixXd logE = truth.logEmission(data.sequences[0]);
    const VectorXi offline = truth.viterbi(data.sequences[0]).states;
    FixedLagViterbi whole(truth.logPrior(), truth.logTransition());
    whole.push(logE.leftCols(7));
    whole.push(logE.middleCols(7, 100));
    whole.push(logE.rightCols(logE.cols() - 107));
    const std::vector<int> all = whole.commit(whole.pushed());
    ASSERT_EQ(all.size(), size_t(offline.size()));
    for (size_t t = 0; t < all.size(); ++t) EXPECT_EQ(all[t], offline(Eigen::Index(t))) << t;

    FixedLagViterbi lagged(truth.logPrior(), truth.logTransition());
    std::vector<int> got;
    for (Eigen::Index t = 0; t < logE.cols(); ++t) {
        lagged.push(logE.col(t));
        const long converged = lagged.converged();
        EXPECT_GE(converged, lagged.committed());
        const long upTo = std::max(converged, lagged.pushed() - 5);
        for (int q : lagged.commit(std::max(upTo, lagged.committed()))) got.push_back(q);
        EXPECT_LE(lagged.held(), 5);
    }
    for (int q : lagged.commit(lagged.pushed())) got.push_back(q);
    ASSERT_EQ(got.size(), all.size());
    int same = 0;
    for (size_t t = 0; t < got.size(); ++t) {
        same += got[t] == all[t];
        if (t > 0) EXPECT_GT(truth.logTransition()(got[t - 1], got[t]), -kInf) << "an impossible step at " << t;
    }
    EXPECT_GE(same, int(got.size()) - 6);
    EXPECT_THROW(lagged.commit(lagged.pushed() + 1), InvalidArgument);
}

}  // namespace
}  // namespace hf::stats
