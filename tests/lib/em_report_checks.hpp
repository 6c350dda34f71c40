// Checks shared by test_gmm.cpp and test_hmm.cpp on the EmReport of a fit.
#pragma once

#include "hierface/stats/em_report.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace hf::stats::test {

// The fit kept its best restart, and the restarts reached different optima
// (else the check proves nothing).
inline void expectTheBestRestartWon(const EmReport& fit, std::size_t restarts)
{
    const std::vector<double>& ll = fit.restartLogLikelihoods;
    ASSERT_EQ(ll.size(), restarts);
    const auto top = std::max_element(ll.begin(), ll.end());
    EXPECT_EQ(fit.logLikelihood, *top);
    EXPECT_EQ(fit.restart, static_cast<int>(top - ll.begin()));
    EXPECT_GT(*top - *std::min_element(ll.begin(), ll.end()), 1e-3)
        << "the restarts should reach different optima";
}

}  // namespace hf::stats::test
