// Triangular mel filterbank over the bins of a power spectrum (internal to
// lib/audio). Each filter is stored as a dense run of weights starting at
// its first non-zero bin, so applying the bank touches each bin at most
// twice.
//
// Thread safety: immutable after construction.
#pragma once

#include <cstddef>
#include <vector>

namespace hf::audio::detail {

class MelFilterbank {
public:
    // Filters with edges equally spaced on the HTK mel scale between lowHz
    // and highHz, peak weight 1, evaluated at bin k ↔ k·sampleRate/fftSize.
    // Throws hf::InvalidArgument when a filter would cover no bin.
    MelFilterbank(int numFilters, int fftSize, int sampleRate, double lowHz, double highHz);

    int size() const { return static_cast<int>(first_.size()); }
    double centreHz(int m) const { return centres_[static_cast<size_t>(m)]; }

    // energies[m] = Σ_k w_mk power[k].
    void apply(const float* power, float* energies) const;

private:
    std::vector<int> first_;    // first bin of each filter
    std::vector<int> offset_;   // start of each filter's weights in weights_ (size()+1 entries)
    std::vector<float> weights_;
    std::vector<double> centres_;
};

}  // namespace hf::audio::detail
