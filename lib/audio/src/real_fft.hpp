// Power spectrum of a real frame by a radix-2 FFT (internal to lib/audio).
//
// An n-point real transform is computed as an n/2-point complex FFT of the
// even/odd samples packed as re/im, followed by the usual split step, so it
// costs about half a complex n-point FFT. Twiddles and the bit-reversal
// permutation are precomputed; transforms allocate nothing.
//
// Thread safety: immutable after construction; the caller supplies the
// scratch buffer, so one RealFft may be shared by several threads.
#pragma once

#include <cstdint>
#include <vector>

namespace hf::audio::detail {

class RealFft {
public:
    // Requires n a power of two, n >= 4 (hf::InvalidArgument otherwise).
    explicit RealFft(int n);

    int size() const { return n_; }
    int bins() const { return n_ / 2 + 1; }

    // in: n real samples; work: n floats of scratch (may alias `in`);
    // power: bins() values |X_k|², k = 0..n/2.
    void powerSpectrum(const float* in, float* work, float* power) const;

private:
    void complexFft(float* data) const;  // in place, n/2 interleaved complex values

    int n_;
    int half_;
    std::vector<std::uint32_t> swaps_;   // pairs (i, j), i < j, of the bit-reversal permutation
    std::vector<float> twiddle_;         // exp(-2πi k / half), k < half/2, interleaved re/im
    std::vector<float> split_;           // exp(-2πi k / n), k <= half/2, interleaved re/im
};

}  // namespace hf::audio::detail
