// Baum–Welch cost at the HMCM's scale (docs/method.md, HMCM): k states,
// D dimensions, S sequences of T frames drawn from a random ergodic
// Gaussian HMM. Prints the time of one Baum–Welch iteration (M step + E
// step, from the fit's progress reports) and of its parts: the k × ΣT
// emission matrix, forward–backward over all sequences, the M-step
// Gaussians; plus one Viterbi pass over a sequence (the synthesis call).
//
//   meson setup --buildtype=release build-rel && meson compile -C build-rel bench/bench_hmm
//   taskset -c 0 build-rel/bench/bench_hmm [states dims sequences frames iterations]
#include "hierface/stats/gaussian.hpp"
#include "hierface/stats/hmm.hpp"
#include "hierface/stats/summary.hpp"

// Internal: the Baum–Welch parts, timed one by one.
#include "../lib/stats/src/gaussian_internal.hpp"
#include "../lib/stats/src/hmm_internal.hpp"

#include <Eigen/QR>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include <time.h>

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0)
{
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU time of this thread: on a shared machine it, not the wall clock,
// says what the code costs.
double cpuSeconds()
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Source {
    VectorXd prior;
    MatrixXd transition;
    std::vector<hf::stats::Gaussian> emissions;
};

// States spread over a cube of side 8 with covariance eigenvalues in
// [0.2, 1]: neighbouring states overlap, as trained appearance states do.
Source randomSource(int states, int dims, std::mt19937_64& rng)
{
    std::normal_distribution<double> normal;
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    Source s;
    s.prior = VectorXd::Constant(states, 1.0 / states);
    s.transition = MatrixXd(states, states);
    for (int i = 0; i < states; ++i) {
        for (int j = 0; j < states; ++j) s.transition(i, j) = std::pow(uniform(rng), 8.0);
        s.transition(i, i) = 0.0;
        s.transition.row(i) *= 0.2 / s.transition.row(i).sum();
        s.transition(i, i) = 0.8;
    }
    for (int j = 0; j < states; ++j) {
        MatrixXd g(dims, dims);
        for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = normal(rng);
        Eigen::HouseholderQR<MatrixXd> qr(g);
        const MatrixXd q = qr.householderQ();
        VectorXd lambda(dims);
        for (int i = 0; i < dims; ++i) lambda(i) = 0.2 + 0.8 * uniform(rng);
        VectorXd mean(dims);
        for (int i = 0; i < dims; ++i) mean(i) = 8.0 * uniform(rng);
        s.emissions.emplace_back(mean, q * lambda.asDiagonal() * q.transpose());
    }
    return s;
}

std::vector<MatrixXd> sampleSequences(const Source& s, int count, int frames, std::mt19937_64& rng)
{
    std::normal_distribution<double> normal;
    const int dims = s.emissions.front().dims();
    std::vector<MatrixXd> out;
    for (int n = 0; n < count; ++n) {
        MatrixXd x(dims, frames);
        int q =
            std::discrete_distribution<int>(s.prior.data(), s.prior.data() + s.prior.size())(rng);
        VectorXd z(dims);
        for (int t = 0; t < frames; ++t) {
            if (t > 0) {
                const VectorXd row = s.transition.row(q).transpose();
                q = std::discrete_distribution<int>(row.data(), row.data() + row.size())(rng);
            }
            for (int i = 0; i < dims; ++i) z(i) = normal(rng);
            const hf::stats::Gaussian& g = s.emissions[static_cast<std::size_t>(q)];
            x.col(t) = g.mean() + g.choleskyFactor() * z;
        }
        out.push_back(x);
    }
    return out;
}

// Wall and CPU seconds since construction.
struct Stopwatch {
    Clock::time_point wall = Clock::now();
    double cpu = cpuSeconds();
    double wallSeconds() const { return since(wall); }
    double cpuSecondsSince() const { return cpuSeconds() - cpu; }
};

struct Samples {
    std::vector<double> wall, cpu;
    void add(const Stopwatch& w)
    {
        wall.push_back(w.wallSeconds());
        cpu.push_back(w.cpuSecondsSince());
    }
};

double median(const std::vector<double>& v) { return v.empty() ? 0.0 : hf::stats::summarise(v).upperMedian; }

void print(const char* what, const Samples& s, double unit = 1.0, const char* unitName = "s")
{
    std::printf("  %-34s cpu %8.3f %s   wall %8.3f %s\n", what, unit * median(s.cpu), unitName,
                unit * median(s.wall), unitName);
}

}  // namespace

int main(int argc, char** argv)
{
    const int states = argc > 1 ? std::atoi(argv[1]) : 120;
    const int dims = argc > 2 ? std::atoi(argv[2]) : 12;
    const int count = argc > 3 ? std::atoi(argv[3]) : 225;
    const int frames = argc > 4 ? std::atoi(argv[4]) : 150;
    const int iterations = argc > 5 ? std::atoi(argv[5]) : 6;
    if (states < 1 || dims < 1 || count < 1 || frames < 1 || iterations < 2) {
        std::fprintf(stderr, "usage: bench_hmm [states dims sequences frames iterations>=2]\n");
        return 2;
    }
    std::mt19937_64 rng(20240611);
    const Source source = randomSource(states, dims, rng);
    const std::vector<MatrixXd> sequences = sampleSequences(source, count, frames, rng);
    MatrixXd all(dims, static_cast<Eigen::Index>(count) * frames);
    for (int n = 0; n < count; ++n)
        all.middleCols(static_cast<Eigen::Index>(n) * frames, frames) = sequences[n];
    std::printf("Baum-Welch: k = %d states, D = %d, %d sequences x %d frames (%lld frames)\n",
                states, dims, count, frames, static_cast<long long>(all.cols()));

    // The fit, one restart: the gaps between progress reports are
    // iterations (M step + E step); the first report also holds the
    // k-means start.
    hf::stats::HmmOptions o;
    o.states = states;
    o.restarts = 1;
    o.maxIterations = iterations;
    o.tolerance = 0.0;
    std::vector<double> wallStamps, cpuStamps;
    const Stopwatch fitClock;
    const hf::stats::HmmFit fit = hf::stats::fitHmm(sequences, o, [&](int, int, double) {
        wallStamps.push_back(fitClock.wallSeconds());
        cpuStamps.push_back(fitClock.cpuSecondsSince());
    });
    Samples start, iteration;
    start.wall.push_back(wallStamps.front());
    start.cpu.push_back(cpuStamps.front());
    for (std::size_t i = 1; i < wallStamps.size(); ++i) {
        iteration.wall.push_back(wallStamps[i] - wallStamps[i - 1]);
        iteration.cpu.push_back(cpuStamps[i] - cpuStamps[i - 1]);
    }
    print("k-means start + first E step", start);
    print("one Baum-Welch iteration (median)", iteration);
    std::printf("  log-likelihood per frame %.4f -> %.4f over %d iterations\n",
                fit.history.front() / all.cols(), fit.history.back() / all.cols(), fit.iterations);

    // Its parts, on the fitted model, as fitHmm runs them.
    const hf::stats::Hmm& model = fit.model;
    std::vector<hf::stats::detail::SequenceSpan> spans;
    for (int n = 0; n < count; ++n)
        spans.push_back({static_cast<Eigen::Index>(n) * frames, frames});
    const auto groups = hf::stats::detail::lockstepGroups(spans);
    hf::stats::detail::ForwardBackwardWork work;
    work.reserve(states, groups);
    const VectorXd prior = model.logPrior().array().exp();
    const MatrixXd transition = model.logTransition().array().exp();
    MatrixXd gamma(states, all.cols()), sums(states, states);
    VectorXd frameLl(all.cols());
    std::vector<bool> wanted(static_cast<std::size_t>(states), true);
    std::vector<hf::stats::Gaussian> reestimated(static_cast<std::size_t>(states));
    Samples emission, forwardBackward, mStep, vit;
    for (int rep = 0; rep < 5; ++rep) {
        Stopwatch w;
        const MatrixXd logE = hf::stats::logDensityMatrix(model.emissions(), all);
        emission.add(w);
        w = Stopwatch();
        sums.setZero();
        for (const auto& group : groups)
            hf::stats::detail::forwardBackwardGroup(prior, transition, logE, group, work, gamma,
                                                    &frameLl, &sums);
        forwardBackward.add(w);
        w = Stopwatch();
        hf::stats::detail::weightedGaussians(all, gamma, 1e-6, wanted, reestimated);
        mStep.add(w);
    }
    print("emission matrix", emission);
    std::printf("  forward-backward: %zu lockstep groups of up to %zu sequences\n", groups.size(),
                groups.front().size());
    print("forward-backward, all sequences", forwardBackward);
    print("M-step Gaussians", mStep);
    for (int rep = 0; rep < 20; ++rep) {
        const Stopwatch w;
        const hf::stats::ViterbiPath p =
            model.viterbi(sequences[static_cast<std::size_t>(rep % count)]);
        vit.add(w);
        if (p.states.size() != frames) return 1;
    }
    print("Viterbi, one sequence", vit, 1e3, "ms");
    return 0;
}
