// The exact binomial test: k successes in n independent trials against a
// success probability p0 (the Turing block of the McGurk test: k correct
// "real or computer generated?" judgements of n against chance, p0 = 0.5).
//
// pTwoSided sums the probabilities of every outcome no more likely than the
// one observed (the "minimum likelihood" two-sided p of R's binom.test and
// SciPy's binomtest, with the same 1 + 1e-7 relative tolerance for ties);
// pGreater = P(X ≥ k), pLess = P(X ≤ k). Probabilities come from
// boost::math::binomial_distribution.
//
// Thread safety: pure functions.
#pragma once

namespace hf::eval {

struct BinomialTest {
    int successes = 0, trials = 0;
    double p0 = 0.5;
    double rate = 0;  // successes / trials; NaN for 0 trials
    double pTwoSided = 1, pGreater = 1, pLess = 1;
};

// Requires 0 <= k <= n and 0 <= p0 <= 1 (else hf::InvalidArgument). n = 0
// gives every p = 1 (no evidence either way).
BinomialTest binomialTest(int k, int n, double p0 = 0.5);

}  // namespace hf::eval
