#include "hierface/stats/summary.hpp"

#include <algorithm>
#include <cmath>

namespace hf::stats {

Summary summarise(const std::vector<double>& values)
{
    Summary s;
    std::vector<double> finite;
    finite.reserve(values.size());
    for (const double x : values) {
        if (std::isfinite(x))
            finite.push_back(x);
        else
            ++s.skipped;
    }
    s.count = finite.size();
    if (finite.empty()) return s;
    const double n = static_cast<double>(s.count);
    double sum = 0.0;
    for (const double x : finite) sum += x;
    s.mean = sum / n;
    double squares = 0.0;
    for (const double x : finite) squares += (x - s.mean) * (x - s.mean);
    s.sd = s.count > 1 ? std::sqrt(squares / (n - 1.0)) : 0.0;
    std::sort(finite.begin(), finite.end());
    const std::size_t mid = s.count / 2;
    s.upperMedian = finite[mid];
    s.median = s.count % 2 ? finite[mid] : 0.5 * (finite[mid - 1] + finite[mid]);
    s.min = finite.front();
    s.max = finite.back();
    return s;
}

}  // namespace hf::stats
