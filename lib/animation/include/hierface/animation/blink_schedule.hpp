// Automatic blinking: a seeded, deterministic sequence of blink start times
// with natural intervals, and the eye closure it produces at any time.
//
// Intervals (start to start) are a shifted log-normal:
//   I = minInterval + X,  X ~ LogNormal with mean (meanInterval − minInterval)
//   and standard deviation sdInterval.
// Spontaneous blinking is right-skewed and about 15–20 per minute at rest
// (Bentivoglio et al. 1997, "Analysis of blink rate patterns in normal
// subjects", Movement Disorders 12(6): ≈17 blinks/min at rest, ≈26 in
// conversation): the default mean 4.0 s (15/min), s.d. 2.0 s and minimum
// 1.0 s are ours within that range. The first blink starts at
// start + I_0. Each blink has the blink preset's shape: closure 0 → amount
// over onset, back to 0 over offset (thesis §10.1: 3 and 7 frames at 25 fps).
//
// Random numbers come from std::mt19937_64 (fully specified by the C++
// standard) through our own uniform→normal transform, so a seed gives the
// same schedule on every platform and library.
//
// Thread safety: not reentrant (closure extends a cache); one per thread.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace hf::animation {

struct AutoBlinkOptions {
    bool enabled = false;
    std::uint64_t seed = 0;
    double meanInterval = 4.0;  // s, mean start-to-start interval
    double sdInterval = 2.0;    // s, its standard deviation (> 0)
    double minInterval = 1.0;   // s, no two blinks start closer (>= onset + offset)
    double start = 0.0;         // s, schedule origin (>= 0)
    double amount = 3.0;        // s.d. of closure at the peak (> 0)
    double onset = 0.12;        // s (3 frames at 25 fps)
    double offset = 0.28;       // s (7 frames at 25 fps)
};

// Throws hf::InvalidArgument naming the field when an option is out of
// range: sdInterval <= 0, minInterval < onset + offset, meanInterval <=
// minInterval, start < 0, amount/onset/offset <= 0 or any non-finite value.
void validate(const AutoBlinkOptions& o);

class BlinkSchedule {
public:
    BlinkSchedule() : BlinkSchedule(AutoBlinkOptions{}) {}
    // Requires validate(options) to pass (else hf::InvalidArgument).
    explicit BlinkSchedule(const AutoBlinkOptions& options);

    const AutoBlinkOptions& options() const { return opt_; }
    // Start time of blink k (k >= 0); generates up to k on demand.
    double start(int k);
    // Blink starts in [from, to), ascending.
    std::vector<double> startsBetween(double from, double to);
    // Closure (s.d., in the closing direction, 0..amount) at time t.
    double closure(double t);

private:
    double drawInterval();
    void extendPast(double t);

    AutoBlinkOptions opt_;
    std::mt19937_64 rng_;
    double mu_ = 0, sigma_ = 0;   // of log X
    std::vector<double> starts_;
};

}  // namespace hf::animation
