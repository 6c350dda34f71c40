#include "hierface/eval/binomial_test.hpp"

#include "hierface/core/error.hpp"

#include <boost/math/distributions/binomial.hpp>

#include <algorithm>
#include <limits>
#include <string>

namespace hf::eval {

BinomialTest binomialTest(int k, int n, double p0)
{
    if (n < 0 || k < 0 || k > n)
        throw InvalidArgument("binomial test: successes must be within 0.." + std::to_string(n) + ", got " + std::to_string(k) + ".");
    if (!(p0 >= 0 && p0 <= 1)) throw InvalidArgument("binomial test: the success probability must be within 0..1.");
    BinomialTest t;
    t.successes = k;
    t.trials = n;
    t.p0 = p0;
    t.rate = n > 0 ? double(k) / n : std::numeric_limits<double>::quiet_NaN();
    if (n == 0) return t;

    const boost::math::binomial_distribution<double> dist(n, p0);
    t.pLess = boost::math::cdf(dist, k);
    t.pGreater = k == 0 ? 1.0 : boost::math::cdf(boost::math::complement(dist, k - 1));
    // Every outcome at most as likely as the observed one, with the relative
    // tolerance R and SciPy use so that mirror outcomes of p0 = 0.5 tie.
    const double observed = boost::math::pdf(dist, k) * (1 + 1e-7);
    double sum = 0;
    for (int i = 0; i <= n; ++i) {
        const double d = boost::math::pdf(dist, i);
        if (d <= observed) sum += d;
    }
    t.pTwoSided = std::min(1.0, sum);
    t.pLess = std::min(1.0, t.pLess);
    t.pGreater = std::min(1.0, t.pGreater);
    return t;
}

}  // namespace hf::eval
