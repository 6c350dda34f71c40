// Summary statistics of a list of values, the one helper behind every
// "mean ± s.d." and median the evaluation tools and benchmarks print.
//
// Non-finite values (NaN: a sentence without a figure; ±inf) are skipped
// and counted in `skipped`, never averaged in. The s.d. is the sample one
// (n − 1), by two passes over the values (mean first, then the squared
// deviations from it): unlike the one-pass (Σx² − n m²)/(n − 1) it does not
// cancel catastrophically when the spread is small against the mean (the
// s.d. of 1e9 + {1, 2, 3} is exactly 1). The mean is Σx / n in input order.
//
// Thread safety: pure function.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace hf::stats {

struct Summary {
    static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    std::size_t count = 0;    // finite values summarised
    std::size_t skipped = 0;  // non-finite values left out
    double mean = kNaN;       // NaN when count == 0
    double sd = kNaN;         // sample s.d.; 0 when count == 1, NaN when count == 0
    double median = kNaN;     // the middle value; the mean of the two middle ones for an even count
    double upperMedian = kNaN;  // the value at index count/2 of the sorted values (always one of them)
    double min = kNaN, max = kNaN;
};

// Ensures: count + skipped == values.size(); every statistic over the
// finite values only, NaN where count == 0 (sd also where noted above).
Summary summarise(const std::vector<double>& values);

}  // namespace hf::stats
