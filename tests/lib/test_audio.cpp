// lib/audio: MFCC, CMN, deltas, resampling, audio files and the speech PCA.
// The golden test compares with sphinx_fe output (tests/data/mfcc/README.md).

#include "hierface/audio/audio_file.hpp"
#include "hierface/audio/mfcc.hpp"
#include "hierface/audio/resample.hpp"
#include "hierface/audio/speech_pca.hpp"
#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace hf::audio;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<float> sine(double hz, double amplitude, int rate, long n, double phase = 0.0)
{
    std::vector<float> x(static_cast<size_t>(n));
    for (long i = 0; i < n; ++i)
        x[size_t(i)] = static_cast<float>(amplitude * std::sin(2.0 * kPi * hz * i / rate + phase));
    return x;
}

std::vector<float> noise(long n, unsigned seed, double amplitude = 0.1)
{
    std::mt19937 rng(seed);
    std::normal_distribution<float> g(0.0f, float(amplitude));
    std::vector<float> x(static_cast<size_t>(n));
    for (auto& v : x)
        v = g(rng);
    return x;
}

Eigen::MatrixXd loadText(const std::string& path)
{
    std::ifstream in(path);
    EXPECT_TRUE(in.good()) << path;
    std::vector<std::vector<double>> rows;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream s(line);
        std::vector<double> row;
        double v;
        while (s >> v)
            row.push_back(v);
        if (!row.empty())
            rows.push_back(row);
    }
    if (rows.empty())
        return {};
    Eigen::MatrixXd m(Eigen::Index(rows.size()), Eigen::Index(rows[0].size()));
    for (size_t r = 0; r < rows.size(); ++r)
        for (size_t c = 0; c < rows[r].size(); ++c)
            m(Eigen::Index(r), Eigen::Index(c)) = rows[r][c];
    return m;
}

double correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b)
{
    const Eigen::ArrayXd x = a.array() - a.mean(), y = b.array() - b.mean();
    return (x * y).sum() / std::sqrt(x.square().sum() * y.square().sum());
}

// Minimal 16-bit PCM WAV writer, so the reader is tested against bytes we control.
void writeWav16(const std::string& path, const std::vector<float>& interleaved, int rate,
                int channels)
{
    std::ofstream f(path, std::ios::binary);
    auto u32 = [&](std::uint32_t v) { f.write(reinterpret_cast<const char*>(&v), 4); };
    auto u16 = [&](std::uint16_t v) { f.write(reinterpret_cast<const char*>(&v), 2); };
    const std::uint32_t bytes = std::uint32_t(interleaved.size() * 2);
    f.write("RIFF", 4);
    u32(36 + bytes);
    f.write("WAVEfmt ", 8);
    u32(16);
    u16(1);
    u16(std::uint16_t(channels));
    u32(std::uint32_t(rate));
    u32(std::uint32_t(rate * channels * 2));
    u16(std::uint16_t(channels * 2));
    u16(16);
    f.write("data", 4);
    u32(bytes);
    for (float v : interleaved)
        u16(static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(v * 32767.0f))));
}

}  // namespace

// ---------------------------------------------------------------- options

TEST(MfccOptions, DefaultsGiveTheMethodAnalysis)
{
    MfccOptions o;
    EXPECT_NO_THROW(o.validate());
    EXPECT_EQ(o.frameLength(), 320);
    EXPECT_EQ(o.frameShift(), 320);
    EXPECT_EQ(o.fftSize(), 512);
    EXPECT_EQ(o.outputDims(), 13);
    o.deltas = true;
    EXPECT_EQ(o.outputDims(), 26);
    o.deltaDeltas = true;
    EXPECT_EQ(o.outputDims(), 39);
}

TEST(MfccOptions, RejectsBadFields)
{
    auto bad = [](auto edit) {
        MfccOptions o;
        edit(o);
        EXPECT_THROW(o.validate(), hf::InvalidArgument);
        EXPECT_THROW(Mfcc{o}, hf::InvalidArgument);
    };
    bad([](MfccOptions& o) { o.sampleRate = 4000; });
    bad([](MfccOptions& o) { o.frameLengthMs = 0.0; });
    bad([](MfccOptions& o) { o.frameShiftMs = -1.0; });
    bad([](MfccOptions& o) { o.numCeps = 27; });
    bad([](MfccOptions& o) { o.numFilters = 0; });
    bad([](MfccOptions& o) { o.highFreq = 9000.0; });
    bad([](MfccOptions& o) { o.lowFreq = 3000.0; o.highFreq = 2000.0; });
    bad([](MfccOptions& o) { o.preEmphasis = 1.0; });
    bad([](MfccOptions& o) { o.deltaDeltas = true; });
    bad([](MfccOptions& o) { o.energyFloor = 0.0; });
    // 200 filters on 257 bins: the lowest ones fall between bins, which only
    // building the filterbank can tell.
    MfccOptions dense;
    dense.numFilters = 200;
    EXPECT_THROW(Mfcc{dense}, hf::InvalidArgument);
}

TEST(MfccOptions, MelScaleIsHtk)
{
    EXPECT_NEAR(hzToMel(1000.0), 2595.0 * std::log10(1.0 + 1000.0 / 700.0), 1e-9);
    EXPECT_NEAR(hzToMel(700.0), 2595.0 * std::log10(2.0), 1e-9);
    EXPECT_NEAR(melToHz(hzToMel(4321.0)), 4321.0, 1e-9);
}

// ---------------------------------------------------------------- framing

TEST(Mfcc, FrameCountIsCeilOfSamplesOverHop)
{
    MfccOptions o;
    Mfcc mfcc(o);
    const std::vector<std::pair<long, long>> cases = {{0, 0},   {1, 1},   {319, 1},
                                                      {320, 1}, {321, 2}, {48000, 150}};
    for (auto [n, frames] : cases) {
        EXPECT_EQ(frameCount(n, o), frames) << n;
        const Eigen::MatrixXf c = mfcc.computeAll(noise(n, 1));
        EXPECT_EQ(c.rows(), frames) << n;
        EXPECT_EQ(c.cols(), 13);
        EXPECT_TRUE(c.allFinite()) << n;
    }
}

TEST(Mfcc, LastPartialWindowIsZeroPadded)
{
    Mfcc mfcc(MfccOptions{});
    std::vector<float> x = noise(400, 7);
    const Eigen::MatrixXf all = mfcc.computeAll(x);
    std::vector<float> padded(320, 0.0f);
    std::copy(x.begin() + 320, x.end(), padded.begin());
    std::vector<float> ceps(13);
    ASSERT_TRUE(mfcc.compute(padded.data(), ceps.data()));
    for (int j = 0; j < 13; ++j)
        EXPECT_FLOAT_EQ(all(1, j), ceps[size_t(j)]);
}

// Feeding windows one hop apart (as the element does) must equal the whole-
// signal path, including the pre-emphasis history across windows.
TEST(Mfcc, StreamingEqualsComputeAll)
{
    for (bool overlap : {false, true}) {
        MfccOptions o;
        o.preEmphasis = 0.97;
        if (overlap) {
            o.frameLengthMs = 25.0;
            o.frameShiftMs = 10.0;
        }
        Mfcc whole(o), stream(o);
        const std::vector<float> x = noise(16000, 3);
        const Eigen::MatrixXf ref = whole.computeAll(x);
        const int len = o.frameLength(), hop = o.frameShift();
        std::vector<float> window(static_cast<size_t>(len)), ceps(13);
        stream.reset();
        for (Eigen::Index t = 0; t < ref.rows(); ++t) {
            for (int i = 0; i < len; ++i) {
                const size_t s = size_t(t * hop + i);
                window[size_t(i)] = s < x.size() ? x[s] : 0.0f;
            }
            ASSERT_TRUE(stream.compute(window.data(), ceps.data()));
            for (int j = 0; j < 13; ++j)
                ASSERT_FLOAT_EQ(ref(t, j), ceps[size_t(j)]) << "frame " << t << " c" << j;
        }
    }
}

TEST(Mfcc, PreEmphasisChangesTheSpectralTilt)
{
    MfccOptions plain, emph;
    emph.preEmphasis = 0.97;
    const std::vector<float> x = noise(3200, 11);
    const Eigen::MatrixXf a = Mfcc(plain).computeAll(x), b = Mfcc(emph).computeAll(x);
    // A first-difference filter removes low-frequency energy: c1 (the
    // low-minus-high balance) must drop.
    EXPECT_LT(b.col(1).mean(), a.col(1).mean() - 1.0f);
}

// ---------------------------------------------------------------- spectrum

TEST(Mfcc, SinePeaksInTheNearestFilter)
{
    Mfcc mfcc(MfccOptions{});
    const std::vector<double> centres = mfcc.filterCentresHz();
    ASSERT_EQ(centres.size(), 26u);
    for (size_t m = 1; m < centres.size(); ++m)
        EXPECT_GT(centres[m], centres[m - 1]);
    std::vector<float> logMel(26);
    for (int m : {2, 7, 12, 18, 24}) {
        // A tone at a filter centre: its own filter must win, clearly.
        const std::vector<float> x = sine(centres[size_t(m)], 0.5, 16000, 320, 0.3);
        ASSERT_TRUE(mfcc.computeLogMel(x.data(), logMel.data()));
        const auto best = std::max_element(logMel.begin(), logMel.end()) - logMel.begin();
        EXPECT_EQ(best, m) << "tone at " << centres[size_t(m)] << " Hz";
        // Filters not adjacent to it only see the window's side lobes.
        for (int k = 0; k < 26; ++k) {
            if (std::abs(k - m) >= 2) {
                EXPECT_GT(logMel[size_t(m)], logMel[size_t(k)] + 3.0f) << m << " vs " << k;
            }
        }
    }
}

TEST(Mfcc, C0TracksLogEnergy)
{
    Mfcc mfcc(MfccOptions{});
    std::vector<float> x = noise(320, 5, 0.05), y(320);
    for (size_t i = 0; i < x.size(); ++i)
        y[i] = 4.0f * x[i];
    std::vector<float> cx(13), cy(13);
    ASSERT_TRUE(mfcc.compute(x.data(), cx.data()));
    ASSERT_TRUE(mfcc.compute(y.data(), cy.data()));
    // ×4 amplitude = ×16 power in every filter; orthonormal DCT-II maps a
    // constant log offset δ to c0 += sqrt(M) δ and leaves c1.. unchanged.
    EXPECT_NEAR(cy[0] - cx[0], std::sqrt(26.0) * std::log(16.0), 1e-3);
    for (int j = 1; j < 13; ++j)
        EXPECT_NEAR(cy[size_t(j)], cx[size_t(j)], 1e-4) << j;
}

TEST(Mfcc, DigitalSilenceHitsTheFloor)
{
    Mfcc mfcc(MfccOptions{});
    std::vector<float> zeros(320, 0.0f), ceps(13);
    ASSERT_TRUE(mfcc.compute(zeros.data(), ceps.data()));
    EXPECT_NEAR(ceps[0], std::sqrt(26.0) * std::log(1e-10), 1e-3);
    for (int j = 1; j < 13; ++j)
        EXPECT_NEAR(ceps[size_t(j)], 0.0f, 1e-4);
}

TEST(Mfcc, NonFiniteSamplesGiveNanRows)
{
    Mfcc mfcc(MfccOptions{});
    std::vector<float> x = noise(3200, 9), ceps(13);
    x[1000] = std::numeric_limits<float>::quiet_NaN();
    x[2000] = std::numeric_limits<float>::infinity();
    EXPECT_FALSE(mfcc.compute(x.data() + 960, ceps.data()));
    for (float v : ceps)
        EXPECT_TRUE(std::isnan(v));
    const Eigen::MatrixXf c = mfcc.computeAll(x);
    ASSERT_EQ(c.rows(), 10);
    for (Eigen::Index t = 0; t < c.rows(); ++t) {
        const bool bad = t == 3 || t == 6;  // samples 1000 and 2000
        EXPECT_EQ(c.row(t).array().isNaN().all(), bad) << t;
        EXPECT_EQ(c.row(t).allFinite(), !bad) << t;
    }
    // The next good frame is unaffected.
    std::vector<float> clean(x.begin() + 1280, x.begin() + 1600), ref(13);
    ASSERT_TRUE(mfcc.compute(clean.data(), ref.data()));
    for (int j = 0; j < 13; ++j)
        EXPECT_FLOAT_EQ(c(4, j), ref[size_t(j)]);
}

// ---------------------------------------------------------------- golden data

// sphinx_fe -transform dct -round_filters no -unit_area no ... on the same
// WAV (see tests/data/mfcc/README.md): identical analysis apart from int16
// sample scaling, which only moves c0 by sqrt(26)·ln(32768²).
TEST(Mfcc, MatchesSphinxFe)
{
    const std::string dir = hf::test::testDataDir() + "/mfcc/";
    const std::vector<float> x = readAudioFile(dir + "lj001-0001_1.0-2.5s_16k.wav", 16000);
    ASSERT_EQ(x.size(), 24000u);
    Mfcc mfcc(MfccOptions{});
    const Eigen::MatrixXf mine = mfcc.computeAll(x);
    const Eigen::MatrixXd ref = loadText(dir + "lj001-0001_1.0-2.5s_16k.sphinx_fe.mfc.txt");
    ASSERT_EQ(ref.rows(), 75);
    ASSERT_EQ(ref.cols(), 13);
    ASSERT_EQ(mine.rows(), 75);

    const double c0Offset = std::sqrt(26.0) * std::log(32768.0 * 32768.0);
    for (int j = 0; j < 13; ++j) {
        const Eigen::VectorXd a = mine.col(j).cast<double>(), b = ref.col(j);
        EXPECT_GE(correlation(a, b), 0.9999) << "c" << j;
        for (Eigen::Index t = 0; t < 75; ++t) {
            const double expect = b(t) - (j == 0 ? c0Offset : 0.0);
            // sphinx_fe prints 5 significant digits.
            EXPECT_NEAR(a(t), expect, 1e-4 * std::abs(b(t)) + 2e-3) << "frame " << t << " c" << j;
        }
    }

    const Eigen::MatrixXd logspec = loadText(dir + "lj001-0001_1.0-2.5s_16k.sphinx_fe.logspec.txt");
    ASSERT_EQ(logspec.rows(), 75);
    ASSERT_EQ(logspec.cols(), 26);
    std::vector<float> logMel(26);
    const double logOffset = std::log(32768.0 * 32768.0);
    for (Eigen::Index t = 0; t < 75; ++t) {
        ASSERT_TRUE(mfcc.computeLogMel(x.data() + t * 320, logMel.data()));
        for (int m = 0; m < 26; ++m)
            EXPECT_NEAR(logMel[size_t(m)] + logOffset, logspec(t, m),
                        1e-4 * std::abs(logspec(t, m)) + 2e-3);
    }
}

// ---------------------------------------------------------------- deltas, CMN

TEST(Deltas, LinearRampHasConstantDelta)
{
    Eigen::MatrixXf c(20, 3);
    for (int t = 0; t < 20; ++t)
        c.row(t) << 0.5f * t, -2.0f * t + 1.0f, 3.0f;
    const Eigen::MatrixXf d = appendDeltas(c, true);
    ASSERT_EQ(d.cols(), 9);
    EXPECT_TRUE(d.leftCols(3).isApprox(c));
    for (int t = 2; t < 18; ++t) {
        EXPECT_NEAR(d(t, 3), 0.5f, 1e-5) << t;
        EXPECT_NEAR(d(t, 4), -2.0f, 1e-5) << t;
        EXPECT_NEAR(d(t, 5), 0.0f, 1e-6) << t;
    }
    for (int t = 4; t < 16; ++t)
        for (int j = 6; j < 9; ++j)
            EXPECT_NEAR(d(t, j), 0.0f, 1e-5) << t;
    // Replicated edges: (1·a + 2·2a) / 10 = a/2 at the first frame.
    EXPECT_NEAR(d(0, 3), 0.25f, 1e-5);
    EXPECT_NEAR(d(19, 4), -1.0f, 1e-5);
}

TEST(Deltas, ComputeAllAppendsThem)
{
    MfccOptions o;
    o.deltas = true;
    o.deltaDeltas = true;
    const std::vector<float> x = noise(8000, 2);
    const Eigen::MatrixXf all = Mfcc(o).computeAll(x);
    ASSERT_EQ(all.cols(), 39);
    MfccOptions s;
    const Eigen::MatrixXf expect = appendDeltas(Mfcc(s).computeAll(x), true);
    EXPECT_TRUE(all.isApprox(expect));
}

TEST(Cmn, UtteranceCmnGivesZeroColumnMeans)
{
    Eigen::MatrixXf f = Mfcc(MfccOptions{}).computeAll(noise(16000, 4));
    f.row(7).setConstant(std::numeric_limits<float>::quiet_NaN());
    applyUtteranceCmn(f);
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(13);
    for (Eigen::Index r = 0; r < f.rows(); ++r)
        if (r != 7)
            sum += f.row(r).transpose().cast<double>();
    EXPECT_LT((sum / double(f.rows() - 1)).cwiseAbs().maxCoeff(), 1e-4);
    EXPECT_TRUE(f.row(7).array().isNaN().all());
    EXPECT_GT(f.col(0).cwiseAbs().maxCoeff(), 0.01f);  // not simply zeroed
}

TEST(Cmn, RunningCmnEqualsBruteForceWindowMean)
{
    const int dims = 4, window = 5;
    std::mt19937 rng(42);
    std::normal_distribution<float> g(3.0f, 2.0f);
    Eigen::MatrixXf in(40, dims);
    for (Eigen::Index r = 0; r < in.rows(); ++r)
        for (int c = 0; c < dims; ++c)
            in(r, c) = g(rng) + 0.1f * float(r);
    in.row(12).setConstant(std::numeric_limits<float>::quiet_NaN());

    RunningCmn cmn(dims, window);
    std::vector<Eigen::Index> kept;  // finite frames seen so far
    for (Eigen::Index r = 0; r < in.rows(); ++r) {
        Eigen::VectorXf frame = in.row(r).transpose();
        cmn.apply(frame.data());
        if (!in.row(r).allFinite()) {
            EXPECT_TRUE(frame.array().isNaN().all());
            continue;
        }
        kept.push_back(r);
        Eigen::VectorXd mean = Eigen::VectorXd::Zero(dims);
        const size_t from = kept.size() > size_t(window) ? kept.size() - window : 0;
        for (size_t i = from; i < kept.size(); ++i)
            mean += in.row(kept[i]).transpose().cast<double>();
        mean /= double(kept.size() - from);
        const Eigen::VectorXf expect = in.row(r).transpose() - mean.cast<float>();
        for (int c = 0; c < dims; ++c)
            EXPECT_NEAR(frame(c), expect(c), 1e-5) << "frame " << r;
    }
    cmn.reset();
    Eigen::VectorXf first = in.row(0).transpose();
    cmn.apply(first.data());
    EXPECT_LT(first.cwiseAbs().maxCoeff(), 1e-6);  // a lone frame is its own mean
    EXPECT_THROW(RunningCmn(0, 5), hf::InvalidArgument);
    EXPECT_THROW(RunningCmn(3, 0), hf::InvalidArgument);
}

TEST(Cmn, ModeNames)
{
    for (CmnMode m : {CmnMode::None, CmnMode::Utterance, CmnMode::Running})
        EXPECT_EQ(parseCmnMode(cmnModeName(m)), m);
    EXPECT_THROW(parseCmnMode("sliding"), hf::InvalidArgument);
}

// ---------------------------------------------------------------- resampling

namespace {

// Least-squares amplitude of a `hz` tone and the RMS of what is left.
void fitTone(const std::vector<float>& y, double hz, int rate, long from, long to,
             double& amplitude, double& residualRms)
{
    double ss = 0, cc = 0, sc = 0, ys = 0, yc = 0;
    for (long i = from; i < to; ++i) {
        const double s = std::sin(2 * kPi * hz * i / rate), c = std::cos(2 * kPi * hz * i / rate);
        ss += s * s;
        cc += c * c;
        sc += s * c;
        ys += y[size_t(i)] * s;
        yc += y[size_t(i)] * c;
    }
    const double det = ss * cc - sc * sc;
    const double a = (ys * cc - yc * sc) / det, b = (yc * ss - ys * sc) / det;
    amplitude = std::hypot(a, b);
    double r2 = 0;
    for (long i = from; i < to; ++i) {
        const double e = y[size_t(i)] - a * std::sin(2 * kPi * hz * i / rate) -
                         b * std::cos(2 * kPi * hz * i / rate);
        r2 += e * e;
    }
    residualRms = std::sqrt(r2 / double(to - from));
}

}  // namespace

TEST(Resample, KeepsToneFrequencyAndAmplitude)
{
    for (auto [from, to] : std::vector<std::pair<int, int>>{{22050, 16000}, {16000, 22050},
                                                            {48000, 16000}, {44100, 16000}}) {
        const std::vector<float> x = sine(1000.0, 0.6, from, from);  // 1 s
        const std::vector<float> y = resample(x, from, to);
        ASSERT_EQ(long(y.size()), long(std::ceil(double(x.size()) * to / from))) << from;
        double amp, res;
        fitTone(y, 1000.0, to, to / 10, to - to / 10, amp, res);
        EXPECT_NEAR(amp, 0.6, 0.6e-3) << from << " → " << to;
        EXPECT_LT(res, 1e-3) << from << " → " << to;  // nothing but the 1 kHz tone
    }
}

TEST(Resample, RemovesWhatWouldAlias)
{
    // 9 kHz cannot exist at 16 kHz; it would fold to 7 kHz.
    const std::vector<float> y = resample(sine(9000.0, 0.5, 22050, 22050), 22050, 16000);
    double rms = 0;
    for (size_t i = 1600; i < y.size() - 1600; ++i)
        rms += double(y[i]) * y[i];
    rms = std::sqrt(rms / double(y.size() - 3200));
    EXPECT_LT(rms, 0.5 / std::sqrt(2.0) * 1e-3);  // at least 60 dB down
}

TEST(Resample, RejectsBadRates)
{
    EXPECT_THROW(Resampler(0, 16000), hf::InvalidArgument);
    EXPECT_THROW(Resampler(16000, 500), hf::InvalidArgument);
    EXPECT_EQ(Resampler(16000, 16000).process({1.0f, 2.0f}), (std::vector<float>{1.0f, 2.0f}));
}

// ---------------------------------------------------------------- audio files

TEST(AudioFile, ReadsStereoAveragedAndResampled)
{
    const std::string dir = hf::test::scratchDir("audio_file");
    const int rate = 22050;
    const std::vector<float> tone = sine(1000.0, 0.8, rate, rate);
    std::vector<float> stereo;
    for (float v : tone) {
        stereo.push_back(v);
        stereo.push_back(-0.5f * v);  // mean of the channels = 0.25 · tone
    }
    writeWav16(dir + "/stereo.wav", stereo, rate, 2);

    AudioFileInfo info;
    const std::vector<float> native = readAudioFile(dir + "/stereo.wav", 0, &info);
    EXPECT_EQ(info.sampleRate, rate);
    EXPECT_EQ(info.channels, 2);
    EXPECT_EQ(info.frames, rate);
    ASSERT_EQ(native.size(), tone.size());
    for (size_t i = 0; i < tone.size(); i += 97)
        EXPECT_NEAR(native[i], 0.25f * tone[i], 1e-4);

    const std::vector<float> y = readAudioFile(dir + "/stereo.wav", 16000);
    ASSERT_EQ(y.size(), 16000u);
    double amp, res;
    fitTone(y, 1000.0, 16000, 1600, 14400, amp, res);
    EXPECT_NEAR(amp, 0.2, 1e-3);
    EXPECT_LT(res, 1e-3);
}

TEST(AudioFile, UnreadableFilesThrowIoError)
{
    const std::string dir = hf::test::scratchDir("audio_file_bad");
    EXPECT_THROW(readAudioFile(dir + "/missing.wav", 16000), hf::IoError);
    std::ofstream(dir + "/text.wav") << "this is not audio\n";
    EXPECT_THROW(readAudioFile(dir + "/text.wav", 16000), hf::IoError);
    try {
        readAudioFile(dir + "/missing.wav", 16000);
    } catch (const hf::IoError& e) {
        EXPECT_NE(std::string(e.what()).find("missing.wav"), std::string::npos);
    }
    EXPECT_THROW(audioFileInfo(dir + "/text.wav"), hf::IoError);
}

// ---------------------------------------------------------------- speech PCA

namespace {

// Correlated 13-dim "features": a few strong latent directions plus noise.
std::vector<Eigen::MatrixXf> syntheticFeatures()
{
    std::mt19937 rng(123);
    std::normal_distribution<float> g(0.0f, 1.0f);
    Eigen::MatrixXf mix(4, 13);
    for (Eigen::Index i = 0; i < mix.size(); ++i)
        mix(i) = g(rng);
    std::vector<Eigen::MatrixXf> out;
    for (int u = 0; u < 3; ++u) {
        Eigen::MatrixXf latent(200 + 50 * u, 4), f;
        for (Eigen::Index i = 0; i < latent.size(); ++i)
            latent(i) = g(rng) * float(4 - i % 4);
        f = latent * mix;
        for (Eigen::Index i = 0; i < f.size(); ++i)
            f(i) += 0.01f * g(rng) + 2.0f;
        out.push_back(f);
    }
    out[1].row(5).setConstant(std::numeric_limits<float>::quiet_NaN());
    return out;
}

}  // namespace

TEST(SpeechModel, FitKeepsTheRequestedEnergy)
{
    const auto feats = syntheticFeatures();
    const SpeechModel m = SpeechModel::fit(feats, MfccOptions{}, CmnMode::Utterance, 0.98);
    EXPECT_EQ(m.featureDims(), 13);
    EXPECT_GE(m.pca().keptEnergy(), 0.98);
    EXPECT_LE(m.modes(), 4);  // four latent directions carry everything
    EXPECT_EQ(m.pca().count(), 200 + 250 + 300 - 1);
    const Eigen::MatrixXd b = m.apply(feats[1]);
    ASSERT_EQ(b.rows(), feats[1].rows());
    ASSERT_EQ(b.cols(), m.modes());
    EXPECT_TRUE(b.row(5).array().isNaN().all());
    std::vector<double> one(size_t(m.modes()));
    const Eigen::VectorXf row0 = feats[1].row(0).transpose();
    m.applyFrame(row0.data(), one.data());
    for (int k = 0; k < m.modes(); ++k)
        EXPECT_NEAR(one[size_t(k)], b(0, k), 1e-9);
    EXPECT_THROW(m.apply(Eigen::MatrixXf::Zero(3, 12)), hf::InvalidArgument);
    EXPECT_THROW(SpeechModel::fit({Eigen::MatrixXf::Zero(5, 12)}, MfccOptions{}, CmnMode::None),
                 hf::InvalidArgument);
    EXPECT_THROW(SpeechModel::fit({Eigen::MatrixXf::Zero(1, 13)}, MfccOptions{}, CmnMode::None),
                 hf::DataError);
}

TEST(SpeechModel, FeaturesApplyTheCmnMode)
{
    const std::vector<float> x = noise(16000, 8);
    MfccOptions o;
    const SpeechModel utt(o, CmnMode::Utterance, 150,
                          SpeechModel::fit(syntheticFeatures(), o, CmnMode::None).pca());
    const Eigen::MatrixXf f = utt.features(x);
    EXPECT_LT(f.colwise().mean().cwiseAbs().maxCoeff(), 1e-4);
    const SpeechModel run(o, CmnMode::Running, 10, utt.pca());
    const Eigen::MatrixXf g = run.features(x);
    Eigen::MatrixXf raw = Mfcc(o).computeAll(x);
    RunningCmn cmn(13, 10);
    for (Eigen::Index r = 0; r < raw.rows(); ++r) {
        Eigen::VectorXf row = raw.row(r).transpose();
        cmn.apply(row.data());
        EXPECT_TRUE(row.transpose().isApprox(g.row(r), 1e-5f)) << r;
    }
}

TEST(SpeechModel, SaveLoadApplyIsIdentical)
{
    const std::string dir = hf::test::scratchDir("speech_model");
    const auto feats = syntheticFeatures();
    MfccOptions o;
    o.preEmphasis = 0.5;
    o.lowFreq = 60.0;
    o.highFreq = 7600.0;
    o.numFilters = 24;
    const SpeechModel m = SpeechModel::fit(feats, o, CmnMode::Running, 0.98, 120);
    {
        auto w = hf::io::ModelWriter::create(dir + "/m.hface");
        m.save(w);
        w.commit();
    }
    const SpeechModel back = SpeechModel::load(hf::io::ModelReader(dir + "/m.hface"));
    EXPECT_EQ(back.cmnMode(), CmnMode::Running);
    EXPECT_EQ(back.cmnWindowFrames(), 120);
    EXPECT_EQ(back.mfccOptions().numFilters, 24);
    EXPECT_DOUBLE_EQ(back.mfccOptions().preEmphasis, 0.5);
    EXPECT_DOUBLE_EQ(back.mfccOptions().lowFreq, 60.0);
    EXPECT_DOUBLE_EQ(back.mfccOptions().highFreq, 7600.0);
    EXPECT_DOUBLE_EQ(back.mfccOptions().energyFloor, o.energyFloor);
    EXPECT_EQ(back.pca().count(), m.pca().count());
    EXPECT_DOUBLE_EQ(back.pca().totalVariance(), m.pca().totalVariance());
    for (const auto& f : feats) {
        const Eigen::MatrixXd a = m.apply(f), b = back.apply(f);
        ASSERT_EQ(a.rows(), b.rows());
        ASSERT_EQ(a.cols(), b.cols());
        for (Eigen::Index i = 0; i < a.size(); ++i) {
            if (!std::isnan(a(i))) {
                ASSERT_EQ(a(i), b(i));
            }
        }
    }
}

TEST(SpeechModel, ForeignTruncatedAndMismatchedFilesThrow)
{
    const std::string dir = hf::test::scratchDir("speech_model_bad");
    const SpeechModel m = SpeechModel::fit(syntheticFeatures(), MfccOptions{}, CmnMode::Utterance);
    {
        auto w = hf::io::ModelWriter::create(dir + "/good.hface");
        m.save(w);
        w.commit();
    }
    // Not HDF5 at all.
    std::ofstream(dir + "/foreign.hface") << "hello\n";
    EXPECT_THROW(SpeechModel::load(hf::io::ModelReader(dir + "/foreign.hface")), hf::Error);
    // Truncated copy of a good model.
    {
        std::ifstream in(dir + "/good.hface", std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        std::ofstream(dir + "/cut.hface", std::ios::binary).write(bytes.data(),
                                                                  std::streamsize(bytes.size() / 2));
    }
    EXPECT_THROW(SpeechModel::load(hf::io::ModelReader(dir + "/cut.hface")), hf::Error);
    // A model without /speech.
    {
        auto w = hf::io::ModelWriter::create(dir + "/empty.hface");
        w.resetGroup("/tracker");
        w.commit();
    }
    EXPECT_THROW(SpeechModel::load(hf::io::ModelReader(dir + "/empty.hface")), hf::FormatError);
    // Options that no longer fit the stored arrays (12 ceps vs a 13-dim mean).
    {
        auto w = hf::io::ModelWriter::update(dir + "/good.hface");
        w.setAttribute(kSpeechGroup, "numCeps", std::int64_t(12));
        w.commit();
    }
    EXPECT_THROW(SpeechModel::load(hf::io::ModelReader(dir + "/good.hface")), hf::FormatError);
    {
        auto w = hf::io::ModelWriter::update(dir + "/good.hface");
        w.setAttribute(kSpeechGroup, "numCeps", std::int64_t(13));
        w.setAttribute(kSpeechGroup, "cmn", std::string("sliding"));
        w.commit();
    }
    EXPECT_THROW(SpeechModel::load(hf::io::ModelReader(dir + "/good.hface")), hf::FormatError);
    {
        auto w = hf::io::ModelWriter::update(dir + "/good.hface");
        w.setAttribute(kSpeechGroup, "cmn", std::string("utterance"));
        w.setAttribute(kSpeechGroup, "version", std::int64_t(99));
        w.commit();
    }
    EXPECT_THROW(SpeechModel::load(hf::io::ModelReader(dir + "/good.hface")), hf::FormatError);
}

// Standardised speech PCA: every coefficient divided by its training s.d.
// before the PCA, so no coefficient dominates by its units alone.
TEST(SpeechModel, StandardisedPcaScalesEachCoefficientAndRoundTrips)
{
    auto feats = syntheticFeatures();
    for (auto& f : feats) f.col(0) *= 100.0f;  // a c0 whose variance dwarfs the rest
    const SpeechModel plain = SpeechModel::fit(feats, MfccOptions{}, CmnMode::Utterance, 0.98);
    const SpeechModel std_ = SpeechModel::fit(feats, MfccOptions{}, CmnMode::Utterance, 0.98,
                                              hf::audio::RunningCmn::kDefaultWindowFrames, true);
    EXPECT_FALSE(plain.standardised());
    ASSERT_TRUE(std_.standardised());
    EXPECT_LT(plain.modes(), std_.modes());  // c0 alone no longer explains 98 %
    // Standardised columns have unit variance: scale = 1 / s.d.
    Eigen::MatrixXf all(0, feats[0].cols());
    for (const auto& f : feats) {
        Eigen::MatrixXf grown(all.rows() + f.rows(), f.cols());
        grown << all, f;
        all = grown;
    }
    std::vector<double> c0;
    for (Eigen::Index r = 0; r < all.rows(); ++r)
        if (all.row(r).allFinite()) c0.push_back(all(r, 0));
    const Eigen::Map<const Eigen::VectorXd> v(c0.data(), static_cast<Eigen::Index>(c0.size()));
    const double sd0 = std::sqrt((v.array() - v.mean()).square().mean());
    EXPECT_NEAR(std_.scale()(0), 1.0 / sd0, 1e-9 / sd0);
    // apply() and applyFrame() agree.
    const Eigen::MatrixXd b = std_.apply(feats[0]);
    std::vector<double> one(static_cast<size_t>(std_.modes()));
    const Eigen::VectorXf row3 = feats[0].row(3).transpose();  // contiguous frame
    std_.applyFrame(row3.data(), one.data());
    for (int j = 0; j < std_.modes(); ++j) EXPECT_NEAR(one[static_cast<size_t>(j)], b(3, j), 1e-9);

    const std::string dir = hf::test::scratchDir("speech_model_std");
    {
        auto w = hf::io::ModelWriter::create(dir + "/m.hface");
        std_.save(w);
        w.commit();
    }
    const SpeechModel back = SpeechModel::load(hf::io::ModelReader(dir + "/m.hface"));
    EXPECT_EQ(back.scale(), std_.scale());
    const Eigen::ArrayXXd a = back.apply(feats[1]).array(), b1 = std_.apply(feats[1]).array();
    EXPECT_TRUE(((a == b1) || (a.isNaN() && b1.isNaN())).all());  // NaN rows stay NaN
    // A version-1 file (no scale) still loads, unscaled.
    {
        auto w = hf::io::ModelWriter::create(dir + "/v1.hface");
        plain.save(w);
        w.setAttribute(kSpeechGroup, "version", std::int64_t(1));
        w.commit();
    }
    EXPECT_FALSE(SpeechModel::load(hf::io::ModelReader(dir + "/v1.hface")).standardised());
}
