// lib/speech2face StreamingDecoder (the hmcmsynth element's algorithm):
// frames pushed one at a time, segments decoded as soon as the cut and its
// context are known, output bit-equal to whole-utterance decoding
// (Synthesiser::fromFeatures / fromSpeechPca) with the same segment length,
// memory bounded by the segment length. The model is trained here on a
// known source: a hidden phone sequence sets both MFCC-like features and a
// 5-value mouth, with silent (low c0) phones where cuts should go. Also:
// speech with nothing in it (silence, digital silence, clipped audio) gives
// every method a finite mouth at rest.
#include "hierface/audio/speech_pca.hpp"
#include "hierface/core/error.hpp"
#include "hierface/speech2face/fixed_lag_decoder.hpp"
#include "hierface/speech2face/streaming_decoder.hpp"
#include "hierface/speech2face/synth_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>

using namespace hf;
using namespace hf::speech2face;

namespace {

const audio::MfccOptions kMfcc;

// T frames of D = kMfcc.outputDims() features and 5 mouth values from a
// 4-phone source (phone 0 is silence: c0 far lower).
void phoneStream(int frames, std::uint64_t seed, Eigen::MatrixXf& features, Eigen::MatrixXd& mouth)
{
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::uniform_int_distribution<int> dur(4, 12), next(0, 3);
    const int d = kMfcc.outputDims();
    features.resize(frames, d);
    mouth.resize(frames, 5);
    int p = 0, left = 0;
    for (int t = 0; t < frames; ++t) {
        if (left-- <= 0) {
            p = next(rng);
            left = dur(rng);
        }
        for (int j = 0; j < d; ++j)
            features(t, j) = float((j == 0 ? (p == 0 ? -8.0 : 2.0 + p) : std::sin(1.3 * p * (j + 1))) + 0.3 * noise(rng));
        for (int j = 0; j < 5; ++j) mouth(t, j) = (p == 0 ? 0.0 : std::cos(0.7 * p * (j + 2)) * 4.0) + 0.2 * noise(rng);
    }
}

struct Trained {
    audio::SpeechModel speech;
    SynthModel synth;
};

// context: neighbour frames each side of the speech vectors.
const Trained& trained(int context)
{
    static std::map<int, Trained> cache;
    auto it = cache.find(context);
    if (it != cache.end()) return it->second;
    std::vector<Eigen::MatrixXf> feats;
    std::vector<Eigen::MatrixXd> mouths;
    for (int s = 0; s < 12; ++s) {
        Eigen::MatrixXf f;
        Eigen::MatrixXd m;
        phoneStream(90, 100 + std::uint64_t(s), f, m);
        feats.push_back(f);
        mouths.push_back(m);
    }
    Trained t;
    t.speech = audio::SpeechModel::fit(feats, kMfcc, audio::CmnMode::Utterance, 0.98,
                                       audio::RunningCmn::kDefaultWindowFrames, true);
    std::vector<Utterance> utts;
    for (size_t s = 0; s < feats.size(); ++s)
        utts.push_back({"u" + std::to_string(s), t.speech.apply(feats[s]), mouths[s]});
    SynthTrainingOptions o;
    o.context.frames = context;
    o.hmcm.states = 6;
    o.hmcm.restarts = 1;
    o.hmcm.iterations = 8;
    o.sam.clusters = 4;
    o.sam.restarts = 1;
    o.sam.iterations = 10;
    o.mlp.net.hidden = {16, 16};
    o.mlp.net.maxEpochs = 5;
    o.mlp.context.frames = 2 + context;  // its own context, wider than the model's
    t.synth = trainSynthModel(utts, {"mouth"}, {5}, t.speech, o);
    return cache.emplace(context, std::move(t)).first->second;
}

// Pushes every row, taking the output as it comes; checks the memory bound.
Eigen::MatrixXd streamed(StreamingDecoder& dec, const Eigen::MatrixXf& input, int bound, int* decodedEarly = nullptr)
{
    Eigen::MatrixXd out(input.rows(), dec.outputDims());
    Eigen::Index done = 0;
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = input;
    for (Eigen::Index t = 0; t < input.rows(); ++t) {
        const bool gap = !input.row(t).allFinite();
        dec.push(gap ? nullptr : rows.row(t).data());
        EXPECT_LE(dec.held(), bound) << "frame " << t;
        const Eigen::MatrixXd c = dec.take();
        out.middleRows(done, c.rows()) = c;
        done += c.rows();
    }
    if (decodedEarly) *decodedEarly = int(done);
    dec.finish();
    const Eigen::MatrixXd c = dec.take();
    out.middleRows(done, c.rows()) = c;
    EXPECT_EQ(done + c.rows(), input.rows());
    return out;
}

}  // namespace

TEST(StreamingDecoder, EqualsWholeUtteranceDecodingAcrossCuts)
{
    for (const int context : {0, 3}) {
        const Trained& t = trained(context);
        for (const Method method : {Method::Hmcm, Method::Sam, Method::Mlp}) {
            SynthesisOptions so = t.synth.defaults;
            so.method = method;
            Synthesiser syn(t.synth, t.speech, so);
            syn.maxSegmentFrames = 40;
            Eigen::MatrixXf f;
            Eigen::MatrixXd m;
            phoneStream(333, 7, f, m);
            const Eigen::MatrixXd whole = syn.fromFeatures(f);
            StreamingDecoder dec(syn, SpeechInput::Features, f.cols());
            int early = 0;
            const Eigen::MatrixXd got = streamed(dec, f, 40 + syn.contextFrames(), &early);
            EXPECT_GT(early, 250) << "segments are decoded while the stream runs";
            EXPECT_TRUE(got == whole) << "context " << context << " " << methodName(method) << ": max difference "
                                      << (got - whole).cwiseAbs().maxCoeff();
        }
    }
}

TEST(StreamingDecoder, SpeechPcaInputCutsLikeFromSpeechPca)
{
    const Trained& t = trained(2);
    Synthesiser syn(t.synth, t.speech, t.synth.defaults);
    syn.maxSegmentFrames = 32;
    Eigen::MatrixXf f;
    Eigen::MatrixXd m;
    phoneStream(150, 9, f, m);
    const Eigen::MatrixXf bm = t.speech.apply(f).cast<float>();
    StreamingDecoder dec(syn, SpeechInput::SpeechPca, bm.cols());
    const Eigen::MatrixXd got = streamed(dec, bm, 32 + syn.contextFrames());
    EXPECT_TRUE(got == syn.fromSpeechPca(bm.cast<double>()));
}

TEST(StreamingDecoder, GapFramesAreFilledAndAllGapGivesTheMeanMouth)
{
    const Trained& t = trained(0);
    Synthesiser syn(t.synth, t.speech, t.synth.defaults);
    syn.maxSegmentFrames = 60;
    Eigen::MatrixXf f;
    Eigen::MatrixXd m;
    phoneStream(100, 3, f, m);
    f.row(10).setConstant(std::numeric_limits<float>::quiet_NaN());  // far from the cut (45..59)
    f.row(11).setConstant(std::numeric_limits<float>::quiet_NaN());
    StreamingDecoder dec(syn, SpeechInput::Features, f.cols());
    const Eigen::MatrixXd got = streamed(dec, f, 60);
    EXPECT_TRUE(got.allFinite());
    EXPECT_TRUE(got == syn.fromFeatures(f));
    EXPECT_TRUE(dec.anyValid());

    dec.reset();
    EXPECT_FALSE(dec.anyValid());
    Eigen::MatrixXf gaps = Eigen::MatrixXf::Constant(20, f.cols(), std::numeric_limits<float>::quiet_NaN());
    const Eigen::MatrixXd none = streamed(dec, gaps, 60);
    EXPECT_FALSE(dec.anyValid());
    EXPECT_TRUE(none.isZero(0.0));
}

TEST(StreamingDecoder, ResetDropsHeldFramesAndRejectsBadSettings)
{
    const Trained& t = trained(0);
    Synthesiser syn(t.synth, t.speech, t.synth.defaults);
    Eigen::MatrixXf f;
    Eigen::MatrixXd m;
    phoneStream(30, 5, f, m);
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = f;
    StreamingDecoder dec(syn, SpeechInput::Features, f.cols());
    for (int r = 0; r < 10; ++r) dec.push(rows.row(r).data());
    EXPECT_EQ(dec.held(), 10);
    dec.reset();
    EXPECT_EQ(dec.held(), 0);
    for (int r = 10; r < 30; ++r) dec.push(rows.row(r).data());
    dec.finish();
    EXPECT_TRUE(dec.take() == syn.fromFeatures(f.bottomRows(20)));  // nothing of the first 10 frames remains
    EXPECT_THROW(StreamingDecoder(syn, SpeechInput::Features, 0), InvalidArgument);
    syn.maxSegmentFrames = 4;
    EXPECT_THROW(StreamingDecoder(syn, SpeechInput::Features, f.cols()), InvalidArgument);
    EXPECT_THROW(syn.fromFeatures(f, Segment{5, 5}), InvalidArgument);
}

// Speech with nothing in it (issue 11, bad input): silent frames only give
// every method the mouth at rest (the source's silent phone has mouth 0 ±
// 0.2 noise, speech phones reach ±4), finite and steady (no chatter); the
// features of digital silence and of a full-scale square wave (clipped
// audio) give finite, bounded parameters.
TEST(Synthesiser, SilenceAndClippedSpeechGiveAFiniteMouthAtRest)
{
    const Trained& t = trained(2);
    std::mt19937_64 rng(9);
    std::normal_distribution<double> noise(0.0, 1.0);
    Eigen::MatrixXf silent(150, kMfcc.outputDims());
    for (Eigen::Index i = 0; i < silent.size(); ++i) silent.data()[i] = float(0.3 * noise(rng));
    silent.col(0).array() -= 8.0f;  // phone 0's c0
    std::vector<float> zeros(16000 * 3, 0.0f), square(16000 * 3);
    for (size_t i = 0; i < square.size(); ++i) square[i] = (i / 20) % 2 ? 1.0f : -1.0f;
    const Eigen::MatrixXf digitalSilence = t.speech.features(zeros), clipped = t.speech.features(square);
    for (Method method : {Method::Nn, Method::Hmcm, Method::Sam}) {
        for (TrellisSearch search : {TrellisSearch::Thesis, TrellisSearch::Viterbi}) {
            if (method != Method::Hmcm && search == TrellisSearch::Thesis) continue;
            SynthesisOptions o = t.synth.defaults;
            o.method = method;
            o.hmcm.search = search;
            const Synthesiser syn(t.synth, t.speech, o);
            const std::string name = std::string(methodName(method)) + "/" + searchName(search);
            const Eigen::MatrixXd rest = syn.fromFeatures(silent);
            ASSERT_TRUE(rest.allFinite()) << name;
            EXPECT_LT(rest.cwiseAbs().maxCoeff(), 1.5) << name << ": the mouth moves in silence";
            for (const Eigen::MatrixXf* f : {&digitalSilence, &clipped}) {
                const Eigen::MatrixXd c = syn.fromFeatures(*f);
                ASSERT_TRUE(c.allFinite()) << name;
                EXPECT_LT(c.cwiseAbs().maxCoeff(), 10.0) << name;
            }
            // Digital silence: every frame the same speech, so no chatter —
            // except from the thesis search, whose greedy per-column choice
            // need not repeat a candidate (it moves by 0.26 here, within the
            // rest bound above: reported, not the default).
            if (method == Method::Hmcm && search == TrellisSearch::Thesis) continue;
            const Eigen::MatrixXd still = syn.fromFeatures(digitalSilence);
            EXPECT_LT((still.rowwise() - still.colwise().mean()).cwiseAbs().maxCoeff(), 1e-9) << name;
        }
    }
}

// ---- fixed-lag decoding (live input, issue 19) ------------------------------

namespace {

// Pushes every row; checks that frame t is out once frame t + L (+1 for
// the post-filter's first window) is in, and the memory bound.
Eigen::MatrixXd fixedLag(FixedLagDecoder& dec, const Eigen::MatrixXf& input, int heldBound = -1)
{
    Eigen::MatrixXd out(input.rows(), dec.outputDims());
    Eigen::Index done = 0;
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = input;
    for (Eigen::Index t = 0; t < input.rows(); ++t) {
        dec.push(input.row(t).allFinite() ? rows.row(t).data() : nullptr);
        if (dec.lookahead() < FixedLagDecoder::kWholeStream)
            EXPECT_GE(dec.emitted(), t + 1 - dec.lookahead() - 1) << "frame " << t;
        if (heldBound >= 0) EXPECT_LE(dec.held(), heldBound) << "frame " << t;
        const Eigen::MatrixXd c = dec.take();
        out.middleRows(done, c.rows()) = c;
        done += c.rows();
    }
    dec.finish();
    const Eigen::MatrixXd c = dec.take();
    EXPECT_EQ(done + c.rows(), input.rows());
    out.middleRows(done, c.rows()) = c;
    return out;
}

double correlation(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b)
{
    const Eigen::ArrayXd x = Eigen::Map<const Eigen::ArrayXd>(a.data(), a.size()) - a.mean();
    const Eigen::ArrayXd y = Eigen::Map<const Eigen::ArrayXd>(b.data(), b.size()) - b.mean();
    return (x * y).sum() / std::sqrt(x.square().sum() * y.square().sum());
}

}  // namespace

// Offline decoding is the fixed-lag decoder with the whole utterance as
// horizon: bit-equal for every method and search, with GAP frames, for a
// lookahead of exactly T frames and for an unbounded one.
TEST(FixedLagDecoder, EqualsOfflineWhenTheLookaheadCoversTheUtterance)
{
    for (const int context : {0, 3}) {
        const Trained& t = trained(context);
        for (const Method method : {Method::Hmcm, Method::Sam, Method::Mlp, Method::Nn})
            for (const TrellisSearch search : {TrellisSearch::Viterbi, TrellisSearch::Thesis})
                for (const bool post : {true, false}) {
                    SynthesisOptions so = t.synth.defaults;
                    so.method = method;
                    so.hmcm.search = search;
                    so.postFilter = post;
                    Synthesiser syn(t.synth, t.speech, so);
                    Eigen::MatrixXf f;
                    Eigen::MatrixXd m;
                    phoneStream(200, 7, f, m);
                    f.row(0).setConstant(std::numeric_limits<float>::quiet_NaN());
                    f.row(77).setConstant(std::numeric_limits<float>::quiet_NaN());
                    const Eigen::MatrixXd whole = syn.fromFeatures(f);
                    for (const int lag : {200, FixedLagDecoder::kWholeStream}) {
                        FixedLagDecoder dec(syn, SpeechInput::Features, int(f.cols()), lag);
                        const Eigen::MatrixXd got = fixedLag(dec, f);
                        EXPECT_TRUE(got == whole) << "context " << context << " " << methodName(method) << " "
                                                  << searchName(search) << " post " << post << " lag " << lag
                                                  << ": max difference " << (got - whole).cwiseAbs().maxCoeff();
                    }
                }
    }
    const Trained& t = trained(2);
    Synthesiser syn(t.synth, t.speech, t.synth.defaults);
    Eigen::MatrixXf f;
    Eigen::MatrixXd m;
    phoneStream(120, 9, f, m);
    const Eigen::MatrixXf bm = t.speech.apply(f).cast<float>();
    FixedLagDecoder dec(syn, SpeechInput::SpeechPca, int(bm.cols()), 120);
    EXPECT_TRUE(fixedLag(dec, bm) == syn.fromSpeechPca(bm.cast<double>()));
}

// Memory per stream does not grow with the speech: ten minutes (30 000
// frames) at a 150 ms lookahead keep at most lookahead + both sides'
// context + the filters' windows, and every frame is out L frames after it.
TEST(FixedLagDecoder, MemoryIsBoundedForTenMinutes)
{
    const Trained& t = trained(3);
    for (const Method method : {Method::Mlp, Method::Hmcm}) {
        SynthesisOptions so = t.synth.defaults;
        so.method = method;
        Synthesiser syn(t.synth, t.speech, so);
        Eigen::MatrixXf f;
        Eigen::MatrixXd m;
        phoneStream(30000, 21, f, m);
        const int lag = lookaheadFrames(150, 50);
        EXPECT_EQ(lag, 7);
        FixedLagDecoder dec(syn, SpeechInput::Features, int(f.cols()), lag);
        const int bound = lag + 2 * syn.contextFrames() + 4;
        const Eigen::MatrixXd got = fixedLag(dec, f, bound);
        EXPECT_TRUE(got.allFinite());
        EXPECT_EQ(dec.emitted(), 30000);
    }
}

// At 150 ms the fixed-lag output stays close to offline decoding on the
// synthetic speaker (measured: see the printed figures; bounds below them
// with a margin).
TEST(FixedLagDecoder, CloseToOfflineAt150Ms)
{
    const Trained& t = trained(3);
    Eigen::MatrixXf f;
    Eigen::MatrixXd m;
    phoneStream(1000, 31, f, m);
    for (const Method method : {Method::Mlp, Method::Hmcm, Method::Sam}) {
        SynthesisOptions so = t.synth.defaults;
        so.method = method;
        Synthesiser syn(t.synth, t.speech, so);
        const Eigen::MatrixXd whole = syn.fromFeatures(f);
        for (const int ms : {60, 100, 150, 300}) {
            FixedLagDecoder dec(syn, SpeechInput::Features, int(f.cols()), lookaheadFrames(ms, 50));
            const Eigen::MatrixXd got = fixedLag(dec, f);
            const double r = correlation(got, whole), rTruth = correlation(got, m), rOffline = correlation(whole, m);
            const double rms = std::sqrt((got - whole).squaredNorm() / double(got.size()));
            std::printf("%-4s %3d ms: r(offline) %.4f  rms(offline) %.4f  r(truth) %.4f  offline r(truth) %.4f\n",
                        methodName(method), ms, r, rms, rTruth, rOffline);
            if (ms == 150) {
                EXPECT_GT(r, method == Method::Hmcm ? 0.90 : 0.97) << methodName(method);
                EXPECT_GT(rTruth, rOffline - 0.05) << methodName(method);
            }
        }
    }
}

TEST(FixedLagDecoder, ResetStartsAgainAndBadSettingsAreRefused)
{
    const Trained& t = trained(0);
    Synthesiser syn(t.synth, t.speech, t.synth.defaults);
    Eigen::MatrixXf f;
    Eigen::MatrixXd m;
    phoneStream(60, 5, f, m);
    FixedLagDecoder dec(syn, SpeechInput::Features, int(f.cols()), 7);
    const Eigen::MatrixXd first = fixedLag(dec, f);
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = f;
    for (int r = 0; r < 20; ++r) dec.push(rows.row(r).data());
    dec.reset();
    EXPECT_EQ(dec.held(), 0);
    EXPECT_EQ(dec.ready(), 0);
    EXPECT_FALSE(dec.anyValid());
    EXPECT_TRUE(fixedLag(dec, f) == first);
    // All GAP: the mean mouth, on time.
    dec.reset();
    const Eigen::MatrixXf gaps = Eigen::MatrixXf::Constant(30, f.cols(), std::numeric_limits<float>::quiet_NaN());
    EXPECT_TRUE(fixedLag(dec, gaps).isZero(0.0));
    EXPECT_FALSE(dec.anyValid());
    EXPECT_THROW(FixedLagDecoder(syn, SpeechInput::Features, int(f.cols()) + 1, 7), InvalidArgument);
    EXPECT_THROW(FixedLagDecoder(syn, SpeechInput::Features, int(f.cols()), 0), InvalidArgument);  // post-filter needs 1
}
