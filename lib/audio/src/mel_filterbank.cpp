#include "mel_filterbank.hpp"

#include "hierface/audio/mfcc.hpp"
#include "hierface/core/error.hpp"

#include <cmath>
#include <string>

namespace hf::audio {

double hzToMel(double hz) { return 2595.0 * std::log10(1.0 + hz / 700.0); }
double melToHz(double mel) { return 700.0 * (std::pow(10.0, mel / 2595.0) - 1.0); }

namespace detail {

MelFilterbank::MelFilterbank(int numFilters, int fftSize, int sampleRate, double lowHz,
                             double highHz)
{
    const double lowMel = hzToMel(lowHz), highMel = hzToMel(highHz);
    std::vector<double> edges(static_cast<size_t>(numFilters) + 2);
    for (size_t j = 0; j < edges.size(); ++j)
        edges[j] = melToHz(lowMel + (highMel - lowMel) * double(j) / double(numFilters + 1));

    const int bins = fftSize / 2 + 1;
    const double binHz = double(sampleRate) / double(fftSize);
    offset_.push_back(0);
    for (int m = 0; m < numFilters; ++m) {
        const double lo = edges[size_t(m)], mid = edges[size_t(m) + 1], hi = edges[size_t(m) + 2];
        int first = -1;
        for (int k = 0; k < bins; ++k) {
            const double f = k * binHz;
            if (f <= lo)
                continue;
            if (f >= hi)
                break;
            const double w = f <= mid ? (f - lo) / (mid - lo) : (hi - f) / (hi - mid);
            if (first < 0)
                first = k;
            weights_.push_back(static_cast<float>(w));
        }
        if (first < 0)
            throw InvalidArgument("Mel filter " + std::to_string(m) + " (" + std::to_string(lo) +
                                  "–" + std::to_string(hi) + " Hz) covers no FFT bin; use fewer "
                                  "filters or a longer frame.");
        first_.push_back(first);
        offset_.push_back(static_cast<int>(weights_.size()));
        centres_.push_back(mid);
    }
}

void MelFilterbank::apply(const float* power, float* energies) const
{
    const int n = size();
    for (int m = 0; m < n; ++m) {
        const float* w = weights_.data() + offset_[size_t(m)];
        const float* p = power + first_[size_t(m)];
        const int len = offset_[size_t(m) + 1] - offset_[size_t(m)];
        float acc = 0.0f;
        for (int k = 0; k < len; ++k)
            acc += w[k] * p[k];
        energies[m] = acc;
    }
}

}  // namespace detail
}  // namespace hf::audio
