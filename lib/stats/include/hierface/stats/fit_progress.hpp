// Progress report of the EM fits (fitGmm in gmm.hpp, fitHmm in hmm.hpp).
#pragma once

#include <functional>

namespace hf::stats {

// Called after every E step with the restart (0-based), the iteration
// within it (0 = the initial parameters) and the total log-likelihood of the
// training data under the current parameters. Runs on the fitting thread;
// it must not throw (an exception aborts the fit and propagates).
using FitProgress = std::function<void(int restart, int iteration, double logLikelihood)>;

}  // namespace hf::stats
