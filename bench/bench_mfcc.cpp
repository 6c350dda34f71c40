// MFCC throughput in × real time (docs/method.md §7 analysis at 16 kHz), plus
// the FFT alone against OpenCV's cv::dft, which lib/audio could use instead.
//
//   meson setup --buildtype=release build-release && ninja -C build-release bench/bench_mfcc
//   taskset -c 0 build-release/bench/bench_mfcc [seconds-of-audio]
#include "hierface/audio/mfcc.hpp"
#include "hierface/audio/resample.hpp"

#include "../lib/audio/src/real_fft.hpp"  // internal; benchmarked against cv::dft

#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b)
{
    return std::chrono::duration<double>(b - a).count();
}

// Speech-like test signal: a few drifting harmonics over noise, amplitude
// modulated at syllable rate, so no frame is degenerate.
std::vector<float> signal(double duration, int rate)
{
    std::mt19937 rng(1);
    std::normal_distribution<float> g(0.0f, 0.02f);
    const long n = static_cast<long>(duration * rate);
    std::vector<float> x(static_cast<size_t>(n));
    const double pi = 3.14159265358979323846;
    double phase = 0.0;
    for (long i = 0; i < n; ++i) {
        const double t = double(i) / rate;
        const double f0 = 120.0 + 30.0 * std::sin(2 * pi * 0.7 * t);
        phase += 2 * pi * f0 / rate;
        double v = 0.0;
        for (int h = 1; h <= 8; ++h)
            v += std::sin(h * phase) / h;
        const double env = 0.5 + 0.5 * std::sin(2 * pi * 4.0 * t);
        x[size_t(i)] = static_cast<float>(0.2 * env * v) + g(rng);
    }
    return x;
}

template <class F>
double best(int repeats, F&& f)
{
    double b = 1e30;
    for (int r = 0; r < repeats; ++r) {
        const auto t0 = Clock::now();
        f();
        b = std::min(b, seconds(t0, Clock::now()));
    }
    return b;
}

}  // namespace

int main(int argc, char** argv)
{
    cv::setNumThreads(1);
    const double duration = argc > 1 ? std::atof(argv[1]) : 60.0;
    hf::audio::MfccOptions options;  // 16 kHz, 20 ms / 20 ms, 26 filters, 13 ceps
    const std::vector<float> x = signal(duration, options.sampleRate);
    hf::audio::Mfcc mfcc(options);

    volatile float sink = 0.0f;
    const double whole = best(7, [&] {
        const Eigen::MatrixXf c = mfcc.computeAll(x);
        sink = sink + c(0, 1);
    });
    std::printf("computeAll      %6.1f s audio: %8.3f ms  -> %8.0f x real time (%ld frames, %.2f us/frame)\n",
                duration, whole * 1e3, duration / whole, hf::audio::frameCount(long(x.size()), options),
                whole * 1e6 / double(hf::audio::frameCount(long(x.size()), options)));

    const int len = options.frameLength(), hop = options.frameShift();
    std::vector<float> ceps(size_t(options.numCeps));
    const double streaming = best(7, [&] {
        for (size_t s = 0; s + size_t(len) <= x.size(); s += size_t(hop))
            mfcc.compute(x.data() + s, ceps.data());
        sink = sink + ceps[0];
    });
    std::printf("compute/frame   %6.1f s audio: %8.3f ms  -> %8.0f x real time\n", duration,
                streaming * 1e3, duration / streaming);

    // The 512-point real FFT alone: ours vs cv::dft (CCS packed output).
    const int nfft = options.fftSize();
    const int reps = 20000;
    hf::audio::detail::RealFft fft(nfft);
    const size_t n = static_cast<size_t>(nfft);
    std::vector<float> in(n), work(n), power(n / 2 + 1);
    std::copy(x.begin(), x.begin() + nfft, in.begin());
    const double ours = best(5, [&] {
        for (int r = 0; r < reps; ++r)
            fft.powerSpectrum(in.data(), work.data(), power.data());
        sink = sink + power[3];
    });
    cv::Mat src(1, nfft, CV_32F, in.data()), dst(1, nfft, CV_32F);
    const double opencv = best(5, [&] {
        for (int r = 0; r < reps; ++r)
            cv::dft(src, dst, 0, 0);
        sink = sink + dst.at<float>(0, 3);
    });
    std::printf("real FFT %d:    ours %.3f us, cv::dft %.3f us (transform only, no power)\n", nfft,
                ours * 1e6 / reps, opencv * 1e6 / reps);

    const std::vector<float> y = signal(duration, 22050);
    const double rs = best(3, [&] {
        const std::vector<float> z = hf::audio::resample(y, 22050, 16000);
        sink = sink + z[100];
    });
    std::printf("resample 22050->16000 %6.1f s: %8.3f ms -> %6.0f x real time\n", duration, rs * 1e3,
                duration / rs);
    return sink == 12345.0f ? 1 : 0;
}
