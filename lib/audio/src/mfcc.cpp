#include "hierface/audio/mfcc.hpp"

#include "mel_filterbank.hpp"
#include "real_fft.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hf::audio {

struct Mfcc::Tables {
    explicit Tables(const MfccOptions& o)
        : fft(o.fftSize()),
          bank(o.numFilters, o.fftSize(), o.sampleRate, o.lowFreq,
               o.highFreq > 0.0 ? o.highFreq : o.sampleRate / 2.0)
    {
        const int len = o.frameLength();
        const double pi = 3.14159265358979323846;
        window.resize(size_t(len));
        for (int i = 0; i < len; ++i)
            window[size_t(i)] = static_cast<float>(0.54 - 0.46 * std::cos(2.0 * pi * i / (len - 1)));

        const int m = o.numFilters;
        dct.resize(o.numCeps, m);
        for (int c = 0; c < o.numCeps; ++c) {
            const double scale = std::sqrt((c == 0 ? 1.0 : 2.0) / m);
            for (int j = 0; j < m; ++j)
                dct(c, j) = static_cast<float>(scale * std::cos(pi * c * (j + 0.5) / m));
        }
    }

    std::vector<float> window;
    detail::RealFft fft;
    detail::MelFilterbank bank;
    Eigen::MatrixXf dct;  // numCeps × numFilters
};

Mfcc::Mfcc(const MfccOptions& options) : options_(options)
{
    options_.validate();
    tables_ = std::make_shared<const Tables>(options_);
    // FFT buffer, power spectrum, filter energies.
    scratch_.assign(size_t(options_.fftSize()) + size_t(tables_->fft.bins()) +
                        size_t(options_.numFilters),
                    0.0f);
}

std::vector<double> Mfcc::filterCentresHz() const
{
    std::vector<double> c;
    for (int m = 0; m < tables_->bank.size(); ++m)
        c.push_back(tables_->bank.centreHz(m));
    return c;
}

bool Mfcc::computeLogMel(const float* frame, float* logMel)
{
    const int len = options_.frameLength();
    const int nfft = options_.fftSize();
    const int nf = options_.numFilters;
    for (int i = 0; i < len; ++i) {
        if (!std::isfinite(frame[i])) {
            std::fill(logMel, logMel + nf, std::numeric_limits<float>::quiet_NaN());
            previousSample_ = 0.0f;
            return false;
        }
    }

    float* buf = scratch_.data();
    float* power = buf + nfft;
    const float* w = tables_->window.data();
    const float k = static_cast<float>(options_.preEmphasis);
    if (k != 0.0f) {
        buf[0] = w[0] * (frame[0] - k * previousSample_);
        for (int i = 1; i < len; ++i)
            buf[i] = w[i] * (frame[i] - k * frame[i - 1]);
        previousSample_ = frame[std::min(options_.frameShift(), len) - 1];
    } else {
        for (int i = 0; i < len; ++i)
            buf[i] = w[i] * frame[i];
    }
    std::fill(buf + len, buf + nfft, 0.0f);

    tables_->fft.powerSpectrum(buf, buf, power);
    tables_->bank.apply(power, logMel);
    const float floor = static_cast<float>(options_.energyFloor);
    for (int m = 0; m < nf; ++m)
        logMel[m] = std::log(std::max(logMel[m], floor));
    return true;
}

bool Mfcc::compute(const float* frame, float* ceps)
{
    float* logMel = scratch_.data() + options_.fftSize() + tables_->fft.bins();
    if (!computeLogMel(frame, logMel)) {
        std::fill(ceps, ceps + options_.numCeps, std::numeric_limits<float>::quiet_NaN());
        return false;
    }
    Eigen::Map<Eigen::VectorXf>(ceps, options_.numCeps).noalias() =
        tables_->dct * Eigen::Map<const Eigen::VectorXf>(logMel, options_.numFilters);
    return true;
}

Eigen::MatrixXf Mfcc::computeAll(const std::vector<float>& samples)
{
    const long n = static_cast<long>(samples.size());
    const long frames = frameCount(n, options_);
    const int len = options_.frameLength();
    const long shift = options_.frameShift();
    const int nc = options_.numCeps;

    Eigen::MatrixXf out(frames, nc);
    std::vector<float> window(size_t(len), 0.0f);
    Eigen::VectorXf ceps(nc);
    reset();
    for (long t = 0; t < frames; ++t) {
        const long start = t * shift;
        const long avail = std::min<long>(len, n - start);
        std::copy(samples.begin() + start, samples.begin() + start + avail, window.begin());
        std::fill(window.begin() + avail, window.end(), 0.0f);
        compute(window.data(), ceps.data());
        out.row(t) = ceps.transpose();
    }
    reset();
    if (options_.deltas)
        return appendDeltas(out, options_.deltaDeltas);
    return out;
}

}  // namespace hf::audio
