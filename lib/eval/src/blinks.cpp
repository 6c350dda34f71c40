#include "hierface/eval/blinks.hpp"

#include "hierface/core/error.hpp"
#include "hierface/stats/summary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace hf::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The upper median (v[n/2] of the sorted values: a frame count stays
// one); NaN when empty.
double median(const std::vector<double>& v) { return stats::summarise(v).upperMedian; }

}  // namespace

double blinkThreshold(const std::vector<double>& values, double sdBelow)
{
    if (values.empty()) throw InvalidArgument("A blink threshold needs at least one eye-open value.");
    double mean = 0, var = 0;
    for (double v : values) mean += v;
    mean /= static_cast<double>(values.size());
    for (double v : values) var += (v - mean) * (v - mean);
    return mean - sdBelow * std::sqrt(var / static_cast<double>(values.size()));
}

std::vector<Blink> findBlinks(const std::vector<int>& frames, const std::vector<double>& v, double threshold,
                              const BlinkOptions& options)
{
    if (frames.size() != v.size())
        throw InvalidArgument("findBlinks: " + std::to_string(frames.size()) + " frame numbers but " +
                              std::to_string(v.size()) + " values.");
    const size_t n = frames.size();
    const double open = median(v);
    const auto next = [&](size_t k) { return k + 1 < n && frames[k + 1] == frames[k] + 1; };
    const auto prev = [&](size_t k) { return k > 0 && frames[k - 1] == frames[k] - 1; };
    std::vector<Blink> out;
    for (size_t k = 0; k < n;) {
        if (!(v[k] < threshold)) {
            ++k;
            continue;
        }
        size_t m = k, r = k;
        while (next(r) && v[r + 1] < threshold) {
            ++r;
            if (v[r] < v[m]) m = r;
        }
        const double band = open - options.openBand * (open - v[m]), wiggle = options.wiggle * (open - v[m]);
        size_t s = m, t = m, a = m, z = m;
        while (v[a] < band && prev(a) && v[a - 1] > v[a] - wiggle) {
            --a;
            if (v[a] > v[s]) s = a;
        }
        while (v[z] < band && next(z) && v[z + 1] > v[z] - wiggle) {
            ++z;
            if (v[z] > v[t]) t = z;
        }
        Blink b;
        b.start = frames[s];
        b.minimum = frames[m];
        b.end = frames[t];
        b.depth = open - v[m];
        b.complete = (v[a] >= band || prev(a)) && (v[z] >= band || next(z));
        out.push_back(b);
        k = std::max(r, t) + 1;
    }
    return out;
}

BlinkStats summariseBlinks(const std::vector<Blink>& blinks)
{
    BlinkStats s;
    std::vector<double> on, off;
    for (const auto& b : blinks) {
        ++s.detected;
        if (!b.complete) continue;
        ++s.complete;
        on.push_back(b.minimum - b.start);
        off.push_back(b.end - b.minimum);
    }
    if (!on.empty()) {
        s.onsetMedian = median(on);
        s.offsetMedian = median(off);
        double a = 0, c = 0;
        for (size_t k = 0; k < on.size(); ++k) a += on[k], c += off[k];
        s.onsetMean = a / on.size();
        s.offsetMean = c / off.size();
    }
    return s;
}

}  // namespace hf::eval
