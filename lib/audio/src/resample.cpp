#include "hierface/audio/resample.hpp"
#include "hierface/core/error.hpp"

#include <cmath>
#include <numeric>
#include <string>

namespace hf::audio {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Above this many table entries the taps are computed per output sample.
constexpr long kMaxTable = 1L << 22;

double besselI0(double x)
{
    double sum = 1.0, term = 1.0;
    const double q = x * x / 4.0;
    for (int k = 1; k < 200 && term > 1e-17 * sum; ++k) {
        term *= q / (double(k) * double(k));
        sum += term;
    }
    return sum;
}

}  // namespace

Resampler::Resampler(int inputRate, int outputRate, const ResampleOptions& options)
    : inRate_(inputRate), outRate_(outputRate), options_(options)
{
    if (inputRate < 1000 || inputRate > 384000 || outputRate < 1000 || outputRate > 384000)
        throw InvalidArgument("Resampling " + std::to_string(inputRate) + " Hz to " +
                              std::to_string(outputRate) + " Hz: rates must be 1000..384000 Hz.");
    if (options.zeroCrossings < 2 || options.zeroCrossings > 512 || !(options.rolloff > 0.0) ||
        options.rolloff > 1.0 || !(options.kaiserBeta >= 0.0))
        throw InvalidArgument("Resampler options are out of range (zeroCrossings 2..512, "
                              "rolloff in (0, 1], kaiserBeta >= 0).");
    const long g = std::gcd(long(inputRate), long(outputRate));
    up_ = outputRate / g;
    down_ = inputRate / g;
    cutoff_ = options.rolloff * std::min(1.0, double(up_) / double(down_));
    halfTaps_ = static_cast<int>(std::ceil(options.zeroCrossings / cutoff_));
    const long width = 2L * halfTaps_;
    if (up_ * width <= kMaxTable) {
        table_.resize(size_t(up_ * width));
        for (long p = 0; p < up_; ++p)
            computeTaps(p, table_.data() + p * width);
    }
}

void Resampler::computeTaps(long phase, float* out) const
{
    // Output time = base + phase/L; tap j multiplies x[base - halfTaps + 1 + j],
    // at distance τ = phase/L + halfTaps - 1 - j input samples.
    const double frac = double(phase) / double(up_);
    const double i0Beta = besselI0(options_.kaiserBeta);
    const double reach = double(options_.zeroCrossings) / cutoff_;
    const int width = 2 * halfTaps_;
    double sum = 0.0;
    for (int j = 0; j < width; ++j) {
        const double tau = frac + halfTaps_ - 1 - j;
        const double r = tau / reach;
        double v = 0.0;
        if (std::abs(r) < 1.0) {
            const double x = cutoff_ * tau;
            const double sinc = std::abs(x) < 1e-12 ? 1.0 : std::sin(kPi * x) / (kPi * x);
            v = cutoff_ * sinc * besselI0(options_.kaiserBeta * std::sqrt(1.0 - r * r)) / i0Beta;
        }
        out[j] = static_cast<float>(v);
        sum += v;
    }
    const double norm = 1.0 / sum;
    for (int j = 0; j < width; ++j)
        out[j] = static_cast<float>(out[j] * norm);
}

const float* Resampler::taps(long phase, std::vector<float>& scratch) const
{
    const long width = 2L * halfTaps_;
    if (!table_.empty())
        return table_.data() + phase * width;
    scratch.resize(size_t(width));
    computeTaps(phase, scratch.data());
    return scratch.data();
}

long Resampler::outputLength(long inputSamples) const
{
    if (inputSamples <= 0)
        return 0;
    return (inputSamples * up_ + down_ - 1) / down_;
}

std::vector<float> Resampler::process(const std::vector<float>& input) const
{
    if (up_ == down_)
        return input;
    const long n = static_cast<long>(input.size());
    const long outN = outputLength(n);
    const int width = 2 * halfTaps_;
    std::vector<float> out(static_cast<size_t>(outN));
    std::vector<float> scratch;
    for (long k = 0; k < outN; ++k) {
        const long num = k * down_;  // output time in units of 1/L input samples
        const long base = num / up_;
        const float* h = taps(num % up_, scratch);
        const long first = base - halfTaps_ + 1;
        const long lo = std::max(0L, -first), hi = std::min<long>(width, n - first);
        double acc = 0.0;
        for (long j = lo; j < hi; ++j)
            acc += double(h[j]) * double(input[size_t(first + j)]);
        out[size_t(k)] = static_cast<float>(acc);
    }
    return out;
}

std::vector<float> resample(const std::vector<float>& input, int inputRate, int outputRate)
{
    return Resampler(inputRate, outputRate).process(input);
}

}  // namespace hf::audio
