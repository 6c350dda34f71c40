#include "hierface/synthetic/drive.hpp"

#include "hierface/core/error.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

namespace hf::synthetic {

namespace {

double clamp01(double v)
{
    return std::min(1.0, std::max(0.0, v));
}

double smoothstep(double t)
{
    t = clamp01(t);
    return t * t * (3.0 - 2.0 * t);
}

void smooth(std::vector<double>& x, double attack, double release)
{
    double y = 0.0;
    for (double& v : x) {
        y += (v > y ? attack : release) * (v - y);
        v = y;
    }
}

}  // namespace

std::vector<AudioFrameFeatures> analyseAudio(const std::vector<float>& mono, int rate, int numFrames, double fps)
{
    if (rate <= 0 || fps <= 0.0 || numFrames < 0)
        throw InvalidArgument("audio analysis needs a positive sample rate and frame rate.");
    std::vector<AudioFrameFeatures> out(static_cast<size_t>(numFrames));
    const double spf = rate / fps;
    const int win = static_cast<int>(std::lround(spf));
    int nfft = 1;
    while (nfft < win) nfft <<= 1;
    cv::Mat buf(1, nfft, CV_32F), spec;
    std::vector<float> hann(static_cast<size_t>(win));
    for (int i = 0; i < win; ++i) hann[i] = static_cast<float>(0.5 - 0.5 * std::cos(2.0 * M_PI * (i + 0.5) / win));
    const double binHz = static_cast<double>(rate) / nfft;
    const int b80 = static_cast<int>(std::ceil(80.0 / binHz));
    const int b1k = static_cast<int>(std::floor(1000.0 / binHz));
    const int b8k = std::min(nfft / 2, static_cast<int>(std::floor(8000.0 / binHz)));

    for (int k = 0; k < numFrames; ++k) {
        const long start = static_cast<long>(std::lround(k * spf));
        double energy = 0.0;
        float* b = buf.ptr<float>(0);
        for (int i = 0; i < nfft; ++i) {
            const long s = start + i;
            const float v = (i < win && s >= 0 && s < static_cast<long>(mono.size())) ? mono[static_cast<size_t>(s)] : 0.0f;
            if (i < win) energy += static_cast<double>(v) * v;
            b[i] = i < win ? v * hann[i] : 0.0f;
        }
        AudioFrameFeatures& f = out[static_cast<size_t>(k)];
        f.loudnessDb = 10.0 * std::log10(energy / win + 1e-12);
        cv::dft(buf, spec, cv::DFT_COMPLEX_OUTPUT);
        const cv::Vec2f* c = spec.ptr<cv::Vec2f>(0);
        double total = 0.0, low = 0.0, moment = 0.0;
        for (int i = b80; i <= b8k; ++i) {
            const double p = static_cast<double>(c[i][0]) * c[i][0] + static_cast<double>(c[i][1]) * c[i][1];
            total += p;
            moment += p * i * binHz;
            if (i <= b1k) low += p;
        }
        if (total > 1e-12) {
            f.centroidHz = moment / total;
            f.lowRatio = low / total;
        }
    }
    return out;
}

MouthTrack mouthFromAudio(const std::vector<AudioFrameFeatures>& audio, const MouthDriveOptions& o)
{
    const size_t n = audio.size();
    MouthTrack t;
    t.open.resize(n);
    t.width.resize(n);
    t.round.resize(n);
    std::vector<bool> speech(n);
    for (size_t k = 0; k < n; ++k) {
        const AudioFrameFeatures& f = audio[k];
        speech[k] = f.loudnessDb > o.gateDb;
        if (!speech[k]) continue;  // targets stay 0: neutral and closed
        const double fric = clamp01((f.centroidHz - 3500.0) / 2500.0);
        t.open[k] = std::pow(clamp01((f.loudnessDb - o.gateDb) / (o.fullDb - o.gateDb)), 0.8) * (1.0 - 0.6 * fric);
        t.round[k] = clamp01((f.lowRatio - 0.55) / 0.35) * (1.0 - fric);
        const double spread = clamp01((f.centroidHz - 1500.0) / 2000.0);
        t.width[k] = std::min(1.0, std::max(-1.0, 0.2 + 0.8 * spread - 1.2 * t.round[k]));
    }
    // Lips move ahead of the sound they make.
    for (size_t k = 0; k + 1 < n; ++k) t.open[k] = std::max(t.open[k], 0.5 * t.open[k + 1]);
    smooth(t.open, o.attackOpen, o.releaseOpen);
    smooth(t.round, o.attackShape, o.releaseShape);
    smooth(t.width, o.attackShape, o.releaseShape);
    for (size_t k = 0; k < n; ++k) {
        const bool silentAhead = !speech[k] && (k + 1 >= n || !speech[k + 1]);
        if (silentAhead && t.open[k] < 0.03) t.open[k] = 0.0;
    }
    return t;
}

std::vector<double> blinkTrack(int numFrames, double fps, Rng& rng)
{
    std::vector<double> c(static_cast<size_t>(std::max(0, numFrames)), 0.0);
    const int onset = 3, offset = 7;
    double t = rng.uniform(0.2, 2.5);
    while (true) {
        const int start = static_cast<int>(std::lround(t * fps));
        if (start >= numFrames) break;
        for (int j = 1; j <= onset + offset; ++j) {
            const int f = start + j;
            if (f < 0 || f >= numFrames) continue;
            const double v = j <= onset ? smoothstep(static_cast<double>(j) / onset)
                                        : smoothstep(1.0 - static_cast<double>(j - onset) / offset);
            c[static_cast<size_t>(f)] = std::max(c[static_cast<size_t>(f)], v);
        }
        t += std::min(6.0, std::max(2.0, std::exp(rng.normal(std::log(3.5), 0.35))));
    }
    return c;
}

std::vector<std::array<double, 2>> browTrack(int numFrames, double fps, const std::vector<int>& onsets, Rng& rng)
{
    (void)fps;  // the envelope is defined in frames (rise 6, hold 3, fall 10)
    std::vector<std::array<double, 2>> b(static_cast<size_t>(std::max(0, numFrames)), {0.0, 0.0});
    if (numFrames <= 0) return b;
    const double u = rng.uniform();
    const int count = u < 0.35 ? 0 : (u < 0.8 ? 1 : 2);
    const int rise = 6, hold = 3, fall = 10;
    for (int e = 0; e < count; ++e) {
        const int start = onsets.empty() ? rng.below(numFrames) : onsets[static_cast<size_t>(rng.below(static_cast<int>(onsets.size())))];
        const double amp = rng.uniform(0.5, 1.0);
        const double weak = rng.uniform(0.7, 1.0);
        const int weakSide = rng.below(2);
        for (int j = 0; j <= rise + hold + fall; ++j) {
            const int f = start + j;
            if (f < 0 || f >= numFrames) continue;
            double v = 1.0;
            if (j < rise) v = smoothstep(static_cast<double>(j) / rise);
            else if (j > rise + hold) v = smoothstep(1.0 - static_cast<double>(j - rise - hold) / fall);
            for (int s = 0; s < 2; ++s) {
                const double a = amp * v * (s == weakSide ? weak : 1.0);
                b[static_cast<size_t>(f)][s] = std::max(b[static_cast<size_t>(f)][s], a);
            }
        }
    }
    return b;
}

std::vector<FacePose> poseWalk(int numFrames, double fps, Rng& rng, const PoseLimits& limits)
{
    std::vector<FacePose> out(static_cast<size_t>(std::max(0, numFrames)));
    const double dt = 1.0 / fps, omega = 2.0 * M_PI * 0.25, zeta = 0.7;
    const double lim[3] = {limits.translation, limits.translation, limits.rotationDeg};
    for (int axis = 0; axis < 3; ++axis) {
        const double L = lim[axis];
        // Stationary s.d. of a noise-driven damped oscillator is
        // sigma / sqrt(4 zeta omega^3); aim for half the limit.
        const double sigma = 0.5 * L * std::sqrt(4.0 * zeta * omega * omega * omega);
        double x = rng.normal(0.0, 0.5 * L), v = rng.normal(0.0, 0.5 * L * omega);
        for (int k = 0; k < numFrames; ++k) {
            v += (-omega * omega * x - 2.0 * zeta * omega * v) * dt + sigma * std::sqrt(dt) * rng.normal();
            x += v * dt;
            const double y = L * std::tanh(x / L);
            FacePose& p = out[static_cast<size_t>(k)];
            (axis == 0 ? p.tx : axis == 1 ? p.ty : p.rotDeg) = y;
        }
    }
    return out;
}

}  // namespace hf::synthetic
