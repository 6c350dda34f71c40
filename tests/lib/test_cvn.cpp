// lib/audio cvn.hpp: per-coefficient variance normalisation (utterance and
// running), its pause gate, the whole-signal and streaming paths, /speech v3.

#include "hierface/audio/cvn.hpp"
#include "hierface/audio/feature_stream.hpp"
#include "hierface/audio/mfcc.hpp"
#include "hierface/audio/speech_pca.hpp"
#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace hf::audio;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Frames × dims of independent Gaussians: column c has mean 10 c - 40 and
// s.d. 0.5 + c (c0 near -40 with s.d. 0.5: every frame within the gate).
Eigen::MatrixXf gaussianFrames(long rows, int dims, unsigned seed)
{
    std::mt19937 rng(seed);
    std::normal_distribution<float> g(0.0f, 1.0f);
    Eigen::MatrixXf f(rows, dims);
    for (long r = 0; r < rows; ++r)
        for (int c = 0; c < dims; ++c) f(r, c) = 10.0f * float(c) - 40.0f + (0.5f + float(c)) * g(rng);
    return f;
}

Eigen::VectorXd columnSd(const Eigen::MatrixXf& f, long from, long to)
{
    const Eigen::MatrixXd x = f.middleRows(from, to - from).cast<double>();
    const Eigen::RowVectorXd mean = x.colwise().mean();
    return ((x.rowwise() - mean).colwise().squaredNorm() / double(x.rows())).cwiseSqrt().transpose();
}

// Speech-like audio: 0.4 s bursts of noise at changing loudness, separated
// by 0.2 s of quiet noise (60 dB down), 16 kHz.
std::vector<float> burstySpeech(double seconds, unsigned seed)
{
    std::mt19937 rng(seed);
    std::normal_distribution<float> g(0.0f, 1.0f);
    const long n = long(seconds * 16000);
    std::vector<float> x(static_cast<size_t>(n));
    for (long i = 0; i < n; ++i) {
        const long block = i / 9600, inBlock = i % 9600;
        const float amp = inBlock < 6400 ? 0.05f * float(1 + block % 3) : 5e-5f;
        x[size_t(i)] = amp * g(rng);
    }
    return x;
}

}  // namespace

TEST(Cvn, ModeNamesAndCombinations)
{
    for (CvnMode m : {CvnMode::None, CvnMode::Utterance, CvnMode::Running}) EXPECT_EQ(parseCvnMode(cvnModeName(m)), m);
    EXPECT_THROW(parseCvnMode("global"), hf::InvalidArgument);
    EXPECT_NO_THROW(checkCvnMode(CmnMode::None, CvnMode::None));
    EXPECT_NO_THROW(checkCvnMode(CmnMode::Utterance, CvnMode::Utterance));
    EXPECT_NO_THROW(checkCvnMode(CmnMode::Running, CvnMode::Running));
    EXPECT_THROW(checkCvnMode(CmnMode::None, CvnMode::Utterance), hf::InvalidArgument);
    EXPECT_THROW(checkCvnMode(CmnMode::Utterance, CvnMode::Running), hf::InvalidArgument);
    // "auto" (the command line's default) takes the CMN's kind; the rest is checked as above.
    EXPECT_EQ(resolveCvnMode("auto", CmnMode::Utterance), CvnMode::Utterance);
    EXPECT_EQ(resolveCvnMode("auto", CmnMode::Running), CvnMode::Running);
    EXPECT_EQ(resolveCvnMode("auto", CmnMode::None), CvnMode::None);
    EXPECT_EQ(resolveCvnMode("none", CmnMode::Running), CvnMode::None);
    EXPECT_THROW(resolveCvnMode("running", CmnMode::Utterance), hf::InvalidArgument);
    EXPECT_THROW(resolveCvnMode("Auto", CmnMode::Utterance), hf::InvalidArgument);
    EXPECT_THROW(checkCvnMode(CmnMode::Running, CvnMode::Utterance), hf::InvalidArgument);
    EXPECT_THROW(RunningCvn(0, 5, 26), hf::InvalidArgument);
    EXPECT_THROW(RunningCvn(3, 0, 26), hf::InvalidArgument);
    EXPECT_THROW(RunningCvn(3, 5, 0), hf::InvalidArgument);
}

// Utterance CVN: zero mean, unit s.d. per column, and the same output for
// any per-column affine copy (another channel or voice width).
TEST(Cvn, UtteranceGivesUnitSdAndIgnoresPerColumnScale)
{
    Eigen::MatrixXf f = gaussianFrames(300, 5, 1);
    f.row(17).setConstant(kNaN);
    Eigen::MatrixXf g = f;
    const float scale[5] = {3.0f, 0.2f, 7.5f, 1.0f, 0.01f};
    for (int c = 0; c < 5; ++c) g.col(c) = g.col(c) * scale[c] + Eigen::VectorXf::Constant(g.rows(), 4.0f * c - 9.0f);
    applyNormalisation(f, CmnMode::Utterance, CvnMode::Utterance, 150, 26);
    applyNormalisation(g, CmnMode::Utterance, CvnMode::Utterance, 150, 26);
    EXPECT_TRUE(f.row(17).array().isNaN().all());
    Eigen::MatrixXf finite(299, 5);
    for (long r = 0, k = 0; r < f.rows(); ++r)
        if (r != 17) finite.row(k++) = f.row(r);
    const Eigen::VectorXd sd = columnSd(finite, 0, finite.rows());
    for (int c = 0; c < 5; ++c) {
        EXPECT_NEAR(sd(c), 1.0, 1e-4) << c;
        EXPECT_NEAR(finite.col(c).cast<double>().mean(), 0.0, 1e-4) << c;
    }
    for (long r = 0; r < f.rows(); ++r) {
        if (r == 17) continue;
        for (int c = 0; c < 5; ++c) EXPECT_NEAR(f(r, c), g(r, c), 2e-3) << r << "," << c;
    }
}

// A constant column (digital silence) has no s.d. to divide by: it stays 0.
TEST(Cvn, ConstantColumnsStayFinite)
{
    Eigen::MatrixXf f = Eigen::MatrixXf::Constant(50, 3, -23.0f);
    applyNormalisation(f, CmnMode::Utterance, CvnMode::Utterance, 150, 26);
    EXPECT_TRUE(f.allFinite());
    EXPECT_LT(f.cwiseAbs().maxCoeff(), 1e-5f);
    Eigen::MatrixXf g = Eigen::MatrixXf::Constant(50, 3, -23.0f);
    applyNormalisation(g, CmnMode::Running, CvnMode::Running, 20, 26);
    EXPECT_TRUE(g.allFinite());
    EXPECT_LT(g.cwiseAbs().maxCoeff(), 1e-5f);
}

// With every frame inside the gate, running CVN is the brute-force s.d. of
// the last `window` frames (after the running mean is removed).
TEST(Cvn, RunningEqualsBruteForceWindowWhenAllFramesAreSpeech)
{
    const int dims = 4, window = 7;
    Eigen::MatrixXf in = gaussianFrames(60, dims, 2);
    in.row(20).setConstant(kNaN);
    Eigen::MatrixXf out = in;
    applyNormalisation(out, CmnMode::Running, CvnMode::Running, window, 26);
    std::vector<long> kept;
    for (long r = 0; r < in.rows(); ++r) {
        if (!in.row(r).allFinite()) {
            EXPECT_TRUE(out.row(r).array().isNaN().all());
            continue;
        }
        kept.push_back(r);
        const size_t from = kept.size() > size_t(window) ? kept.size() - window : 0;
        Eigen::MatrixXd w(long(kept.size() - from), dims);
        for (size_t i = from; i < kept.size(); ++i) w.row(long(i - from)) = in.row(kept[i]).cast<double>();
        const Eigen::RowVectorXd mean = w.colwise().mean();
        const Eigen::RowVectorXd sd = ((w.rowwise() - mean).colwise().squaredNorm() / double(w.rows())).cwiseSqrt();
        for (int c = 0; c < dims; ++c) {
            const double centred = in(r, c) - mean(c);
            const double expect = sd(c) >= RunningCvn::kMinSd ? centred / sd(c) : centred;
            EXPECT_NEAR(out(r, c), expect, 1e-4 * (1.0 + std::abs(expect))) << "frame " << r << " col " << c;
        }
    }
}

// On a stationary signal the running estimate converges to the utterance one.
TEST(Cvn, RunningConvergesToUtteranceOnAStationarySignal)
{
    const Eigen::MatrixXf in = gaussianFrames(3000, 6, 3);
    Eigen::MatrixXf run = in, utt = in;
    applyNormalisation(run, CmnMode::Running, CvnMode::Running, 150, 26);
    applyNormalisation(utt, CmnMode::Utterance, CvnMode::Utterance, 150, 26);
    const Eigen::VectorXd sd = columnSd(run, 300, 3000);
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(sd(c), 1.0, 0.05) << c;
    const double meanAbsDiff = (run.bottomRows(2700) - utt.bottomRows(2700)).cwiseAbs().mean();
    EXPECT_LT(meanAbsDiff, 0.1);
    // A window as long as the signal is the utterance estimate at the end.
    Eigen::MatrixXf whole = in;
    applyNormalisation(whole, CmnMode::Running, CvnMode::Running, 3000, 26);
    EXPECT_TRUE(whole.row(2999).isApprox(utt.row(2999), 1e-4f));
}

// A pause longer than the window: the gate keeps the speech s.d., so the
// pause's noise stays far below unit variance.
TEST(Cvn, APauseDoesNotBlowUp)
{
    const int dims = 13, window = 150;
    const long speech = 400, pause = 800;
    std::mt19937 rng(4);
    std::normal_distribution<float> g(0.0f, 1.0f);
    Eigen::MatrixXf in(speech + pause, dims);
    for (long r = 0; r < in.rows(); ++r)
        for (int c = 0; c < dims; ++c) {
            const bool talking = r < speech;
            const float level = c == 0 ? (talking ? -40.0f : -110.0f) : 0.0f;  // the pause ~60 dB down
            in(r, c) = level + (talking ? 8.0f : 0.1f) * g(rng);
        }
    Eigen::MatrixXf out = in;
    applyNormalisation(out, CmnMode::Running, CvnMode::Running, window, 26);
    ASSERT_TRUE(out.allFinite());
    const Eigen::VectorXd inPause = columnSd(out, speech + window, speech + pause);
    for (int c = 1; c < dims; ++c) EXPECT_LT(inPause(c), 0.1) << c;
    // (Without the gate the window would hold only pause frames by now and
    // their own s.d., 0.1, would bring them out at about 1.)
    // After the pause, speech is normalised again at about unit s.d.
    Eigen::MatrixXf again(in.rows() + 600, dims);
    again.topRows(in.rows()) = in;
    for (long r = in.rows(); r < again.rows(); ++r)
        for (int c = 0; c < dims; ++c) again(r, c) = (c == 0 ? -40.0f : 0.0f) + 8.0f * g(rng);
    applyNormalisation(again, CmnMode::Running, CvnMode::Running, window, 26);
    const Eigen::VectorXd back = columnSd(again, in.rows() + window, again.rows());
    for (int c = 1; c < dims; ++c) EXPECT_NEAR(back(c), 1.0, 0.2) << c;
}

// The start of a stream: few frames known, the all-frames floor bounds the
// output (|x - mean| <= sqrt(n - 1) s.d. over n frames).
TEST(Cvn, TheFirstFramesAreBounded)
{
    Eigen::MatrixXf in(6, 2);
    in << -30, 1, -90, 2, -91, 0, -89, 3, -30, 1, -92, 2;  // loud, then frames far below the gate
    Eigen::MatrixXf out = in;
    applyNormalisation(out, CmnMode::Running, CvnMode::Running, 150, 26);
    ASSERT_TRUE(out.allFinite());
    for (long r = 0; r < out.rows(); ++r)
        EXPECT_LE(out.row(r).cwiseAbs().maxCoeff(), 2.0 * std::sqrt(double(r)) + 1e-4) << r;
    EXPECT_EQ(out(0, 0), 0.0f);  // a lone frame is its own mean
}

// The audio of a scaled copy (another gain) gives the same features: the
// gain only shifts c0, which the mean removes, and the gate is relative.
TEST(Cvn, ScaledAudioGivesTheSameFeatures)
{
    const std::vector<float> x = burstySpeech(4.0, 5);
    std::vector<float> quiet(x);
    for (auto& v : quiet) v *= 0.125f;
    for (auto mode : {CvnMode::Utterance, CvnMode::Running}) {
        const CmnMode cmn = mode == CvnMode::Utterance ? CmnMode::Utterance : CmnMode::Running;
        const Eigen::MatrixXf a = speechFeatures(x, MfccOptions{}, cmn, 150, mode);
        const Eigen::MatrixXf b = speechFeatures(quiet, MfccOptions{}, cmn, 150, mode);
        ASSERT_EQ(a.rows(), b.rows());
        EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 2e-3f) << cvnModeName(mode);
        const Eigen::VectorXd sd = columnSd(a, 0, a.rows());
        EXPECT_GT(sd.minCoeff(), 0.3) << cvnModeName(mode);  // normalised, not zeroed
    }
}

// FeatureStream frame by frame (with Δ) equals the whole-signal features.
TEST(Cvn, StreamingEqualsWholeSignal)
{
    MfccOptions o;
    o.deltas = true;
    const std::vector<float> x = burstySpeech(3.0, 6);
    for (auto mode : {CvnMode::Utterance, CvnMode::Running}) {
        const CmnMode cmn = mode == CvnMode::Utterance ? CmnMode::Utterance : CmnMode::Running;
        const Eigen::MatrixXf want = speechFeatures(x, o, cmn, 40, mode);
        FeatureStream s(o, cmn, 40, mode);
        EXPECT_EQ(s.cvn(), mode);
        std::vector<FeatureFrame> got;
        std::vector<float> padded(x);
        padded.resize(size_t(want.rows() * o.frameShift() + o.frameLength()), 0.0f);
        for (long k = 0; k < want.rows(); ++k) s.push(padded.data() + k * o.frameShift(), got);
        s.finish(got);
        ASSERT_EQ(long(got.size()), want.rows()) << cvnModeName(mode);
        for (long k = 0; k < want.rows(); ++k)
            for (int c = 0; c < want.cols(); ++c)
                ASSERT_NEAR(got[size_t(k)].values[size_t(c)], want(k, c), 1e-4f) << cvnModeName(mode) << k << "," << c;
    }
    EXPECT_THROW(FeatureStream(o, CmnMode::Utterance, 40, CvnMode::Running), hf::InvalidArgument);
}

// /speech version 3 stores cvn; a version-2 file reads as cvn=none.
TEST(Cvn, SpeechModelStoresTheModeAndOldFilesReadAsNone)
{
    const std::string dir = hf::test::scratchDir("speech_cvn");
    std::vector<Eigen::MatrixXf> feats;
    for (unsigned s = 0; s < 3; ++s) {
        feats.push_back(gaussianFrames(200, 13, 10 + s));
        applyNormalisation(feats.back(), CmnMode::Running, CvnMode::Running, 150, 26);
    }
    const SpeechModel m = SpeechModel::fit(feats, MfccOptions{}, CmnMode::Running, 0.98, 150, true, CvnMode::Running);
    EXPECT_EQ(m.cvnMode(), CvnMode::Running);
    EXPECT_THROW(SpeechModel::fit(feats, MfccOptions{}, CmnMode::None, 0.98, 150, true, CvnMode::Running),
                 hf::InvalidArgument);
    {
        auto w = hf::io::ModelWriter::create(dir + "/m.hface");
        m.save(w);
        w.commit();
    }
    const hf::io::ModelReader r(dir + "/m.hface");
    EXPECT_EQ(r.intAttribute(kSpeechGroup, "version"), 3);
    EXPECT_EQ(r.stringAttribute(kSpeechGroup, "cvn"), "running");
    EXPECT_EQ(SpeechModel::load(r).cvnMode(), CvnMode::Running);
    // The features a model computes are normalised with its CVN.
    const std::vector<float> x = burstySpeech(2.0, 7);
    EXPECT_TRUE(SpeechModel::load(r).features(x).isApprox(speechFeatures(x, MfccOptions{}, CmnMode::Running, 150,
                                                                         CvnMode::Running)));
    {
        auto w = hf::io::ModelWriter::update(dir + "/m.hface");
        w.setAttribute(kSpeechGroup, "version", std::int64_t(2));  // cvn is not read before version 3
        w.commit();
    }
    EXPECT_EQ(SpeechModel::load(hf::io::ModelReader(dir + "/m.hface")).cvnMode(), CvnMode::None);
    {
        auto w = hf::io::ModelWriter::update(dir + "/m.hface");
        w.setAttribute(kSpeechGroup, "version", std::int64_t(3));
        w.setAttribute(kSpeechGroup, "cvn", std::string("utterance"));  // running CMN with utterance CVN
        w.commit();
    }
    EXPECT_THROW(SpeechModel::load(hf::io::ModelReader(dir + "/m.hface")), hf::FormatError);
}
