// A small, fully specified pseudo-random generator for the synthetic
// speaker. The standard library's distributions are implementation-defined,
// so a corpus generated with one libstdc++ could differ from another; this
// one (xoshiro256**, seeded through splitmix64, Box-Muller normals) gives
// the same stream everywhere.
#pragma once

#include <cstdint>

namespace hf::synthetic {

// Mixes a 64-bit value; used to derive independent seeds (corpus seed ->
// clip seed -> per-purpose seed) without correlation between streams.
std::uint64_t mixSeed(std::uint64_t a, std::uint64_t b = 0);

// Not thread-safe; give each thread its own generator.
class Rng {
public:
    explicit Rng(std::uint64_t seed);

    std::uint64_t next();
    // Uniform in [0, 1).
    double uniform();
    // Uniform in [lo, hi).
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    // Uniform integer in [0, n); requires n > 0.
    int below(int n);
    // Standard normal.
    double normal();
    double normal(double mean, double sd) { return mean + sd * normal(); }
    bool chance(double p) { return uniform() < p; }

private:
    std::uint64_t s_[4];
    double spare_ = 0.0;
    bool hasSpare_ = false;
};

}  // namespace hf::synthetic
