#include "real_fft.hpp"

#include "hierface/core/error.hpp"

#include <cmath>
#include <string>

namespace hf::audio::detail {

RealFft::RealFft(int n) : n_(n), half_(n / 2)
{
    if (n < 4 || (n & (n - 1)) != 0)
        throw InvalidArgument("FFT size " + std::to_string(n) + " is not a power of two >= 4.");

    int bits = 0;
    while ((1 << bits) < half_)
        ++bits;
    for (int i = 0; i < half_; ++i) {
        int r = 0;
        for (int b = 0; b < bits; ++b)
            if (i & (1 << b))
                r |= 1 << (bits - 1 - b);
        if (i < r) {
            swaps_.push_back(static_cast<std::uint32_t>(i));
            swaps_.push_back(static_cast<std::uint32_t>(r));
        }
    }

    // Twiddles in double, rounded once, so the error does not grow with n.
    const double pi = 3.14159265358979323846;
    twiddle_.resize(static_cast<size_t>(half_));  // half/2 complex values
    for (int k = 0; k < half_ / 2; ++k) {
        twiddle_[2 * k] = static_cast<float>(std::cos(2.0 * pi * k / half_));
        twiddle_[2 * k + 1] = static_cast<float>(-std::sin(2.0 * pi * k / half_));
    }
    split_.resize(static_cast<size_t>(2 * (half_ / 2 + 1)));
    for (int k = 0; k <= half_ / 2; ++k) {
        split_[2 * k] = static_cast<float>(std::cos(2.0 * pi * k / n_));
        split_[2 * k + 1] = static_cast<float>(-std::sin(2.0 * pi * k / n_));
    }
}

void RealFft::complexFft(float* data) const
{
    for (size_t s = 0; s < swaps_.size(); s += 2) {
        const size_t i = 2 * size_t(swaps_[s]), j = 2 * size_t(swaps_[s + 1]);
        std::swap(data[i], data[j]);
        std::swap(data[i + 1], data[j + 1]);
    }
    // Iterative decimation in time; `stride` walks the shared twiddle table.
    for (int len = 2, stride = half_ / 2; len <= half_; len <<= 1, stride >>= 1) {
        const int h = len / 2;
        for (int start = 0; start < half_; start += len) {
            float* a = data + 2 * start;
            float* b = a + 2 * h;
            for (int j = 0; j < h; ++j) {
                const float wr = twiddle_[2 * j * stride], wi = twiddle_[2 * j * stride + 1];
                const float br = b[2 * j] * wr - b[2 * j + 1] * wi;
                const float bi = b[2 * j] * wi + b[2 * j + 1] * wr;
                const float ar = a[2 * j], ai = a[2 * j + 1];
                a[2 * j] = ar + br;
                a[2 * j + 1] = ai + bi;
                b[2 * j] = ar - br;
                b[2 * j + 1] = ai - bi;
            }
        }
    }
}

void RealFft::powerSpectrum(const float* in, float* work, float* power) const
{
    if (work != in)
        for (int i = 0; i < n_; ++i)
            work[i] = in[i];
    complexFft(work);  // z_k = x_2k + i x_2k+1, transformed in place

    const float z0r = work[0], z0i = work[1];
    power[0] = (z0r + z0i) * (z0r + z0i);
    power[half_] = (z0r - z0i) * (z0r - z0i);
    // X_k = E_k + W^k O_k with E_k = (Z_k + conj Z_{h-k}) / 2 and
    // O_k = (Z_k - conj Z_{h-k}) / 2i; bins k and h-k come from the same pair.
    for (int k = 1; k <= half_ / 2; ++k) {
        const int m = half_ - k;
        const float ar = work[2 * k], ai = work[2 * k + 1];
        const float br = work[2 * m], bi = work[2 * m + 1];
        const float er = 0.5f * (ar + br), ei = 0.5f * (ai - bi);
        const float orr = 0.5f * (ai + bi), oi = -0.5f * (ar - br);
        const float wr = split_[2 * k], wi = split_[2 * k + 1];
        const float tr = orr * wr - oi * wi, ti = orr * wi + oi * wr;
        const float xr = er + tr, xi = ei + ti;
        power[k] = xr * xr + xi * xi;
        // O_{h-k} = conj O_k and W^{h-k} = -conj W^k, so X_{h-k} = conj(E_k - W^k O_k).
        const float yr = er - tr, yi = ei - ti;
        power[m] = yr * yr + yi * yi;
    }
}

}  // namespace hf::audio::detail
