// What the EM fits (fitGmm in gmm.hpp, fitHmm in hmm.hpp) report beside
// their model, and their progress callback.
#pragma once

#include <functional>
#include <vector>

namespace hf::stats {

// Called after every E step with the restart (0-based), the iteration
// within it (0 = the starting parameters) and the total log-likelihood of
// the training data under the current parameters. Runs on the fitting
// thread; an exception it throws aborts the fit and propagates.
using FitProgress = std::function<void(int restart, int iteration, double logLikelihood)>;

struct EmReport {
    std::vector<double> history;  // winner's total log-likelihood after 0, 1, ... M steps
    double logLikelihood = 0.0;   // total log-likelihood of the returned model (== history.back())
    int restart = 0;              // index of the winning restart
    int iterations = 0;           // winner's M steps (history.size() − 1)
    bool converged = false;       // winner stopped on the tolerance, not the iteration budget
    int reseeds = 0;              // components / states the winner re-seeded
    std::vector<double> restartLogLikelihoods;  // final log-likelihood of every restart
};

}  // namespace hf::stats
