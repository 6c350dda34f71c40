// Band-limited sample-rate conversion of a whole signal by a polyphase
// Kaiser-windowed sinc filter (used to bring any input to the 16 kHz of
// the speech analysis, docs/method.md §7).
//
// The rate ratio is reduced to L/M (output/input); output sample n sits at
// input time n·M/L and is Σ_i x_i g(n·M/L - i), with g a sinc of cutoff
// `rolloff` × the lower Nyquist frequency, windowed to ±zeroCrossings
// zero crossings. Each of the L phases is normalised to unit DC gain.
// Samples outside the signal count as zero.
//
// Thread safety: a Resampler is immutable after construction.
#pragma once

#include <vector>

namespace hf::audio {

struct ResampleOptions {
    int zeroCrossings = 48;   // filter half-length in zero crossings
    double rolloff = 0.95;    // cutoff as a fraction of the lower Nyquist rate
    double kaiserBeta = 8.6;  // ≈ 85 dB stop band
};

class Resampler {
public:
    // Requires rates in 1000..384000 Hz and sane options (hf::InvalidArgument).
    Resampler(int inputRate, int outputRate, const ResampleOptions& options = {});

    int inputRate() const { return inRate_; }
    int outputRate() const { return outRate_; }
    // ⌈n · outputRate / inputRate⌉.
    long outputLength(long inputSamples) const;
    // Whole-signal conversion; a copy when the rates are equal.
    std::vector<float> process(const std::vector<float>& input) const;

private:
    // Taps for phase p (input time frac p/L), first tap applied to input
    // index floor(t) - halfTaps_ + 1. Writes into `scratch` if the phase
    // table was too large to precompute.
    const float* taps(long phase, std::vector<float>& scratch) const;
    void computeTaps(long phase, float* out) const;

    int inRate_, outRate_;
    long up_ = 1, down_ = 1;  // L, M
    ResampleOptions options_;
    double cutoff_ = 1.0;     // in cycles per input sample × 2 (1 = input Nyquist)
    int halfTaps_ = 0;
    std::vector<float> table_;  // up_ × 2·halfTaps_, empty when computed on the fly
};

// Convenience: Resampler(inputRate, outputRate).process(input).
std::vector<float> resample(const std::vector<float>& input, int inputRate, int outputRate);

}  // namespace hf::audio
