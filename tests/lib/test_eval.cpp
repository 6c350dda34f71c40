// Tests for lib/eval. The lip-sync judge: synthetic landmark series whose
// mouth opening follows a known signal, so shifts, scales, holes and the
// expected distances are known exactly. Blinks: drawn eye-open trajectories
// with known onsets and offsets. Face PSNR: images with a known error inside
// and outside the mask. Fixed seeds.
#include "hierface/core/error.hpp"
#include "hierface/eval/blinks.hpp"
#include "hierface/eval/detail_meter.hpp"
#include "hierface/eval/sharpness.hpp"
#include "hierface/eval/face_psnr.hpp"
#include "hierface/eval/judge.hpp"
#include "hierface/eval/silence.hpp"
#include "hierface/core/word_alignment.hpp"
#include "test_support.hpp"
#include "hierface/eval/ssim.hpp"

#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace hf::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A face with eye corners 100 px apart and a mouth whose lower lip drops
// by `opening` px (inner lip gap = 2 + opening).
Landmarks face(double opening)
{
    Landmarks p;
    for (int i = 0; i < kNumLandmarks; ++i) p.row(i) << 100.0 + 1.5 * i, 150.0 + (i % 7);
    p.row(36) << 100, 100;
    p.row(45) << 200, 100;
    // Outer lip 48..59 on an ellipse, inner lip 60..67 inside it.
    for (int i = 0; i < 12; ++i) {
        const double a = 2 * M_PI * i / 12;
        p.row(48 + i) << 150 - 25 * std::cos(a), 200 - 10 * std::sin(a);
    }
    for (int i = 0; i < 8; ++i) {
        const double a = 2 * M_PI * i / 8;
        p.row(60 + i) << 150 - 15 * std::cos(a), 200 - 1 * std::sin(a);
    }
    for (int i : {55, 56, 57, 65, 66, 67}) p(i, 1) += opening;
    return p;
}

// A speech-like opening signal: smooth random bumps, 0..~12 px.
std::vector<double> openingSignal(int n, unsigned seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> raw(n), s(n, 0.0);
    for (auto& v : raw) v = u(rng) < 0.3 ? 12.0 * u(rng) : 0.0;
    for (int t = 0; t < n; ++t) {
        double sum = 0, w = 0;
        for (int k = -2; k <= 2; ++k) {
            if (t + k < 0 || t + k >= n) continue;
            const double wk = 3 - std::abs(k);
            sum += wk * raw[t + k];
            w += wk;
        }
        s[t] = sum / w;
    }
    return s;
}

std::vector<Landmarks> series(const std::vector<double>& signal, int from = 0, int count = -1)
{
    if (count < 0) count = static_cast<int>(signal.size()) - from;
    std::vector<Landmarks> out;
    for (int t = from; t < from + count; ++t) out.push_back(face(signal[t]));
    return out;
}

Landmarks noFace()
{
    return Landmarks::Constant(kNaN);
}

TEST(MouthOpening, MeanOfTheThreeInnerGaps)
{
    Landmarks p = Landmarks::Zero();
    p.row(61) << 0, 0;
    p.row(67) << 0, 4;
    p.row(62) << 10, 0;
    p.row(66) << 13, 6;  // |(3, 6)| = sqrt(45)
    p.row(63) << 20, 0;
    p.row(65) << 20, -8;
    EXPECT_NEAR(mouthOpening(p), (4 + std::sqrt(45.0) + 8) / 3, 1e-12);
    EXPECT_NEAR(eyeDistance(face(0)), 100.0, 1e-12);
    EXPECT_NEAR(mouthOpening(face(5)) - mouthOpening(face(0)), 5.0, 1e-9);
    EXPECT_TRUE(hasFace(p));
    p(40, 0) = kNaN;
    EXPECT_FALSE(hasFace(p));
}

TEST(Pearson, KnownValuesAndUndefinedCases)
{
    EXPECT_NEAR(pearson({1, 2, 3, 4}, {2, 4, 6, 8}), 1.0, 1e-12);
    EXPECT_NEAR(pearson({1, 2, 3, 4}, {8, 6, 4, 2}), -1.0, 1e-12);
    // x = (-1, 0, 1), y = (1, -1, 1): sum xy = 0.
    EXPECT_NEAR(pearson({-1, 0, 1}, {1, -1, 1}), 0.0, 1e-12);
    EXPECT_NEAR(pearson({1, 2, 3}, {1, 3, 2}), 0.5, 1e-12);
    EXPECT_TRUE(std::isnan(pearson({0.1, 0.1, 0.1, 0.1}, {1, 2, 3, 4})));
    EXPECT_TRUE(std::isnan(pearson({1, 2, 3}, {0, 0, 0})));
    EXPECT_TRUE(std::isnan(pearson({1}, {2})));
    EXPECT_TRUE(std::isnan(pearson({}, {})));
}

TEST(Judge, IdenticalSeriesGiveROneLagZeroLmdZero)
{
    const auto t = series(openingSignal(75, 1));
    const JudgeResult r = judge(t, t);
    EXPECT_EQ(r.frames, 75);
    EXPECT_EQ(r.valid, 75);
    EXPECT_NEAR(r.r0, 1.0, 1e-12);
    EXPECT_EQ(r.lag, 0);
    EXPECT_NEAR(r.rLag, 1.0, 1e-12);
    EXPECT_NEAR(r.lmd, 0.0, 1e-15);
    EXPECT_NEAR(r.eyePx, 100.0, 1e-12);
    ASSERT_EQ(r.rByLag.size(), 11u);
    EXPECT_LT(r.rByLag[5 + 3], 0.9) << "a smooth random signal should not correlate with itself 3 frames on";
}

TEST(Judge, LateSynthGivesPositiveLag)
{
    // synth(t) = F(t), truth(t) = F(t + 3): synth shows 3 frames late what
    // truth shows, so truth(t) = synth(t + 3).
    const auto f = openingSignal(78, 2);
    const auto truth = series(f, 3, 75), synth = series(f, 0, 75);
    const JudgeResult r = judge(truth, synth);
    EXPECT_EQ(r.lag, 3);
    EXPECT_NEAR(r.rLag, 1.0, 1e-9);
    EXPECT_NEAR(r.rByLag[5 + 3], r.rLag, 0);
    EXPECT_LT(r.r0, 0.9);
    EXPECT_GT(r.lmd, 0.0);

    // Early synth: negative lag.
    const JudgeResult e = judge(series(f, 0, 75), series(f, 2, 75));
    EXPECT_EQ(e.lag, -2);
    EXPECT_NEAR(e.rLag, 1.0, 1e-9);

    // A shift beyond the search range is not found.
    const JudgeResult narrow = judge(truth, synth, 2);
    EXPECT_NE(narrow.lag, 3);
    EXPECT_EQ(narrow.rByLag.size(), 5u);
    EXPECT_LT(narrow.rLag, 0.99);
}

TEST(Judge, InvariantToScaleAndHeadMotion)
{
    const auto f = openingSignal(60, 3);
    auto truth = series(f);
    auto synth = series(f);
    std::mt19937 rng(4);
    std::normal_distribution<double> noise(0.0, 0.8);
    for (auto& p : synth)
        for (int i = 0; i < kNumLandmarks; ++i) p.row(i) += Eigen::RowVector2d(noise(rng), noise(rng));
    const JudgeResult base = judge(truth, synth);
    EXPECT_GT(base.r0, 0.8);
    EXPECT_LT(base.r0, 0.999);
    EXPECT_GT(base.lmd, 0.003);

    // The same videos at 2.5× the resolution, placed elsewhere in the frame.
    auto st = truth, ss = synth;
    for (auto& p : st) p = (2.5 * p).rowwise() + Eigen::RowVector2d(40, -7);
    for (auto& p : ss) p = (2.5 * p).rowwise() + Eigen::RowVector2d(40, -7);
    const JudgeResult scaled = judge(st, ss);
    EXPECT_NEAR(scaled.eyePx, 2.5 * base.eyePx, 1e-9);
    EXPECT_NEAR(scaled.r0, base.r0, 1e-9);
    EXPECT_NEAR(scaled.lmd, base.lmd, 1e-12);
    EXPECT_EQ(scaled.lag, base.lag);

    // A synth head that wanders around the frame: the mouth centroid is
    // removed per frame, the opening is a distance, so nothing changes.
    auto moved = synth;
    for (size_t k = 0; k < moved.size(); ++k) moved[k].rowwise() += Eigen::RowVector2d(3.0 * k, -2.0 * std::sin(k));
    const JudgeResult m = judge(truth, moved);
    EXPECT_NEAR(m.r0, base.r0, 1e-9);
    EXPECT_NEAR(m.lmd, base.lmd, 1e-12);
}

TEST(Judge, MoreNoiseScoresWorse)
{
    const auto f = openingSignal(75, 5);
    const auto truth = series(f);
    double lastR = 1.0, lastLmd = 0.0;
    for (double sd : {0.3, 1.0, 3.0}) {
        auto synth = truth;
        std::mt19937 rng(6);
        std::normal_distribution<double> noise(0.0, sd);
        for (auto& p : synth)
            for (int i = 48; i < 68; ++i) p.row(i) += Eigen::RowVector2d(noise(rng), noise(rng));
        const JudgeResult r = judge(truth, synth);
        EXPECT_LT(r.r0, lastR) << "noise " << sd;
        EXPECT_GT(r.lmd, lastLmd) << "noise " << sd;
        lastR = r.r0;
        lastLmd = r.lmd;
    }
}

TEST(Judge, LmdIsTheCentredMouthDistanceOverTheEyeDistance)
{
    const auto truth = series(openingSignal(20, 7));
    auto synth = truth;
    // Point 48 moves d px: after centring it is 0.95 d off, the other 19
    // points d / 20 each, so the mean is (0.95 + 19 × 0.05) d / 20 = 0.095 d.
    const double d = 4.0;
    for (auto& p : synth) p(48, 0) += d;
    const JudgeResult r = judge(truth, synth);
    EXPECT_NEAR(r.lmd, 0.095 * d / 100.0, 1e-12);
    EXPECT_NEAR(r.r0, 1.0, 1e-12) << "point 48 is no inner-lip point";
}

TEST(Judge, EyeDistanceIsTruthsMedian)
{
    auto truth = series(openingSignal(21, 8));
    auto synth = truth;
    truth[4].row(45) << 1100, 100;  // one bad frame: its eye distance is 1000
    for (auto& p : synth) p.row(45) << 400, 100;  // SYNTH's eyes do not count
    EXPECT_NEAR(judge(truth, synth).eyePx, 100.0, 1e-12);
}

TEST(Judge, FramesWithoutAFaceAreSkippedPairwise)
{
    const auto f = openingSignal(78, 9);
    auto truth = series(f, 3, 75), synth = series(f, 0, 75);
    truth[10] = noFace();
    truth[11] = noFace();
    synth[40] = noFace();
    synth[10] = noFace();
    const JudgeResult r = judge(truth, synth);
    EXPECT_EQ(r.frames, 75);
    EXPECT_EQ(r.valid, 72);  // 10, 11, 40
    EXPECT_EQ(r.lag, 3);
    EXPECT_NEAR(r.rLag, 1.0, 1e-9);

    auto same = series(f);
    auto holes = same;
    for (int k : {0, 7, 30, 77}) holes[k] = noFace();
    const JudgeResult h = judge(same, holes);
    EXPECT_EQ(h.valid, 74);
    EXPECT_NEAR(h.r0, 1.0, 1e-12);
    EXPECT_NEAR(h.lmd, 0.0, 1e-15);
    EXPECT_TRUE(std::isfinite(h.lmd));
}

TEST(Judge, UnequalLengthsCompareTheCommonPrefix)
{
    const auto f = openingSignal(75, 10);
    const auto truth = series(f);
    const auto synth = series(f, 0, 50);
    const JudgeResult r = judge(truth, synth);
    EXPECT_EQ(r.truthFrames, 75);
    EXPECT_EQ(r.synthFrames, 50);
    EXPECT_EQ(r.frames, 50);
    EXPECT_EQ(r.valid, 50);
    EXPECT_NEAR(r.r0, 1.0, 1e-12);
    const JudgeResult back = judge(synth, truth);
    EXPECT_EQ(back.truthFrames, 50);
    EXPECT_EQ(back.synthFrames, 75);
    EXPECT_EQ(back.frames, 50);
}

TEST(Judge, ConstantSeriesGiveUndefinedRNotACrash)
{
    const auto truth = series(openingSignal(30, 11));
    const std::vector<Landmarks> still(30, face(3.0));
    const JudgeResult r = judge(truth, still);
    EXPECT_TRUE(std::isnan(r.r0));
    EXPECT_TRUE(std::isnan(r.rLag));
    EXPECT_EQ(r.lag, 0);
    EXPECT_TRUE(std::isfinite(r.lmd));
    EXPECT_GT(r.lmd, 0.0);
    const std::string json = toJsonLine(r, "a.mpg", "b.mp4");
    EXPECT_NE(json.find("\"r0\":null,\"lag\":null,\"r_lag\":null"), std::string::npos) << json;
    EXPECT_EQ(json.find("nan"), std::string::npos) << json;
}

TEST(Judge, Errors)
{
    const auto t = series(openingSignal(10, 12));
    EXPECT_THROW(judge(t, series(openingSignal(2, 13))), DataError);
    EXPECT_THROW(judge(t, {}), DataError);
    auto holes = t;
    for (size_t k = 2; k < holes.size(); ++k) holes[k] = noFace();
    EXPECT_THROW(judge(t, holes), DataError);  // 2 frames with a face on both sides
    holes[5] = t[5];
    EXPECT_NO_THROW(judge(t, holes));          // 3 are enough
    EXPECT_THROW(judge(std::vector<Landmarks>(10, noFace()), t), DataError);
    EXPECT_THROW(judge(t, t, -1), InvalidArgument);
    try {
        judge(t, std::vector<Landmarks>(10, noFace()));
        FAIL() << "no DataError";
    } catch (const DataError& e) {
        EXPECT_NE(std::string(e.what()).find("only 0 of 10"), std::string::npos) << e.what();
    }
}

TEST(JudgeJson, OneLineWithEveryFieldInOrder)
{
    JudgeResult r;
    r.truthFrames = 75;
    r.synthFrames = 74;
    r.frames = 74;
    r.valid = 73;
    r.eyePx = 61.234;
    r.r0 = 0.93456;
    r.lag = -1;
    r.rLag = 0.95;
    r.lmd = 0.0089123;
    EXPECT_EQ(toJsonLine(r, "a \"b\"\\c.mpg", "s.mp4"),
              "{\"truth\":\"a \\\"b\\\"\\\\c.mpg\",\"synth\":\"s.mp4\",\"frames\":74,\"r0\":0.9346,\"lag\":-1,"
              "\"r_lag\":0.95,\"lmd\":0.008912,\"truth_frames\":75,\"synth_frames\":74,\"valid\":73,"
              "\"eye_px\":61.23,\"sharp_mouth\":null,\"sharp_face\":null,\"flicker\":null,\"still_pairs\":null}");
    EXPECT_EQ(toJsonLine(r, "tab\there", "x").find('\t'), std::string::npos);
    DetailResult d;
    d.sharpMouth = 0.45678;
    d.sharpFace = 0.3;
    d.flicker = std::numeric_limits<double>::quiet_NaN();
    d.stillPairs = 0;
    const std::string line = toJsonLine(r, "t", "s", &d);
    EXPECT_NE(line.find("\"eye_px\":61.23,\"sharp_mouth\":0.4568,\"sharp_face\":0.3,\"flicker\":null,\"still_pairs\":0}"),
              std::string::npos)
        << line;
}


// ---- sharpness and flicker --------------------------------------------

TEST(Sharpness, BoxIsPaddedRoundedOutwardsAndClipped)
{
    Landmarks p = Landmarks::Zero();
    for (int i = 0; i < kNumLandmarks; ++i) p.row(i) << (i >= kMouthFirst ? 60 : 5), (i >= kMouthFirst ? 65 : 5);
    p.row(48) << 40, 60;  // mouth spans x 40..80, y 60..70
    p.row(54) << 80, 60;
    p.row(57) << 60, 70;
    const cv::Rect box = landmarkBox(p, kMouthFirst, kMouthLast, 0.2, cv::Size(200, 200));
    // width 40 → 8 px each side, height 10 → 2 px; the far edge inclusive.
    EXPECT_EQ(box, cv::Rect(cv::Point(32, 58), cv::Point(89, 73)));
    EXPECT_EQ(landmarkBox(p, kMouthFirst, kMouthLast, 0.2, cv::Size(70, 70)), cv::Rect(cv::Point(32, 58), cv::Point(70, 70)));
    p(50, 0) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(landmarkBox(p, kMouthFirst, kMouthLast, 0.2, cv::Size(200, 200)).empty());
    EXPECT_THROW(landmarkBox(p, 60, 70, 0.2, cv::Size(200, 200)), InvalidArgument);
}

TEST(Sharpness, LaplacianVarianceOfKnownImages)
{
    const cv::Mat flat(40, 40, CV_8UC1, cv::Scalar(90));
    EXPECT_DOUBLE_EQ(laplacianVariance(flat, cv::Rect(5, 5, 20, 20)), 0.0);
    // A checkerboard of 100 ± 10: every Laplacian is ∓80, variance 6400.
    cv::Mat board(40, 40, CV_8UC1);
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 40; ++x) board.at<std::uint8_t>(y, x) = (x + y) % 2 ? 110 : 90;
    EXPECT_NEAR(laplacianVariance(board, cv::Rect(5, 5, 20, 20)), 6400.0, 1e-6);
    EXPECT_TRUE(std::isnan(laplacianVariance(board, cv::Rect())));
    EXPECT_THROW(laplacianVariance(board, cv::Rect(30, 30, 20, 20)), InvalidArgument);
}

namespace {

// A textured frame (seeded noise, smoothed a little so it is image-like)
// and landmarks whose mouth and inner face sit in its middle.
cv::Mat texturedFrame(unsigned seed)
{
    cv::Mat f(120, 160, CV_8UC3);
    cv::theRNG().state = seed;
    cv::randu(f, cv::Scalar::all(40), cv::Scalar::all(220));
    cv::GaussianBlur(f, f, cv::Size(3, 3), 0.5);
    return f;
}

Landmarks boxFace()
{
    Landmarks p;
    for (int i = 0; i < kNumLandmarks; ++i) p.row(i) << 60 + (i % 9) * 5, 40 + (i % 5) * 6;  // inner face 60..100 × 40..64
    for (int i = kMouthFirst; i <= kMouthLast; ++i) p.row(i) << 70 + (i % 5) * 5, 60 + (i % 3) * 4;  // mouth 70..90 × 60..68
    return p;
}

}  // namespace

TEST(DetailMeter, IdenticalVideosScoreOneAndABlurScoresLow)
{
    const Landmarks p = boxFace();
    DetailMeter same, blurred;
    for (int t = 0; t < 5; ++t) {
        const cv::Mat f = texturedFrame(10 + t);
        cv::Mat b;
        cv::GaussianBlur(f, b, cv::Size(0, 0), 1.5);
        same.add(f, f, p);
        blurred.add(f, b, p);
    }
    const DetailResult s = same.result(), b = blurred.result();
    EXPECT_EQ(s.frames, 5);
    EXPECT_DOUBLE_EQ(s.sharpMouth, 1.0);
    EXPECT_DOUBLE_EQ(s.sharpFace, 1.0);
    EXPECT_TRUE(std::isnan(s.flicker));  // no still frames given
    EXPECT_LT(b.sharpMouth, 0.1);
    EXPECT_LT(b.sharpFace, 0.1);
    EXPECT_GT(b.sharpMouth, 0.0);
}

TEST(DetailMeter, OnlyTheBoxesCountAndFramesWithoutAFaceAreSkipped)
{
    const Landmarks p = boxFace();
    const cv::Size size(160, 120);
    const cv::Rect face = landmarkBox(p, kInnerFaceFirst, kInnerFaceLast, kBoxPad, size);
    const cv::Rect mouth = landmarkBox(p, kMouthFirst, kMouthLast, kBoxPad, size);
    DetailMeter m;
    const cv::Mat f = texturedFrame(3);
    // Outside the inner-face box (and one pixel of neighbours) blurred away:
    // nothing measured changes. Inside the face but outside the mouth
    // flattened: the mouth keeps 1, the face drops.
    cv::Mat s;
    cv::GaussianBlur(f, s, cv::Size(0, 0), 3.0);
    const cv::Rect keep(face.x - 1, face.y - 1, face.width + 2, face.height + 2);
    f(keep).copyTo(s(keep));
    m.add(f, s, p);
    cv::Mat flatOutsideMouth(f.size(), f.type(), cv::Scalar::all(128));
    const cv::Rect mouthKeep(mouth.x - 1, mouth.y - 1, mouth.width + 2, mouth.height + 2);
    f(mouthKeep).copyTo(flatOutsideMouth(mouthKeep));
    DetailMeter m2;
    m2.add(f, flatOutsideMouth, p);
    m2.add(f, cv::Mat(f.size(), f.type(), cv::Scalar::all(0)), Landmarks::Constant(std::numeric_limits<double>::quiet_NaN()));
    EXPECT_DOUBLE_EQ(m.result().sharpMouth, 1.0);
    EXPECT_DOUBLE_EQ(m.result().sharpFace, 1.0);
    EXPECT_DOUBLE_EQ(m2.result().sharpMouth, 1.0);
    EXPECT_LT(m2.result().sharpFace, 0.7);
    EXPECT_EQ(m2.result().frames, 1);
    EXPECT_THROW(m.add(f, cv::Mat(10, 10, CV_8UC3), p), InvalidArgument);
}

TEST(DetailMeter, FlickerComparesChangesInStillStretchesOnly)
{
    // Still frames 2..6 of 10. TRUTH moves by small noise throughout; SYNTH
    // copies it outside the still stretch and, inside, adds noise twice as
    // large (flicker ~2) or holds one frame (flicker 0).
    std::vector<bool> still(10, false);
    for (int t = 2; t <= 6; ++t) still[static_cast<size_t>(t)] = true;
    const Landmarks p = boxFace();
    const cv::Mat base = texturedFrame(7);
    DetailMeter noisy(still), held(still);
    cv::RNG rng(11);
    for (int t = 0; t < 10; ++t) {
        cv::Mat n(base.size(), CV_16SC3), n2(base.size(), CV_16SC3);
        rng.fill(n, cv::RNG::NORMAL, 0, 3);
        rng.fill(n2, cv::RNG::NORMAL, 0, 6);
        cv::Mat truth, loud;
        cv::add(base, n, truth, cv::noArray(), CV_8UC3);
        cv::add(base, n2, loud, cv::noArray(), CV_8UC3);
        noisy.add(truth, still[static_cast<size_t>(t)] ? loud : truth, p);
        held.add(truth, still[static_cast<size_t>(t)] ? base : truth, p);
    }
    const DetailResult a = noisy.result(), b = held.result();
    EXPECT_EQ(a.stillPairs, 4);  // (2,3) (3,4) (4,5) (5,6)
    EXPECT_NEAR(a.flicker, 2.0, 0.25);
    EXPECT_DOUBLE_EQ(b.flicker, 0.0);
    EXPECT_GT(a.truthChange, 1.0);
}

TEST(DetailMeter, StillFramesLieInsideSilenceTwoFramesFromItsEdges)
{
    const std::vector<WordSegment> w = {{0.0, 0.95, "sil"}, {0.95, 2.12, "bin"}, {2.12, 2.98, "sil"}};
    const std::vector<bool> s = stillFrames(w, 25.0, 75);
    std::vector<int> on;
    for (int i = 0; i < 75; ++i)
        if (s[static_cast<size_t>(i)]) on.push_back(i);
    // sil 0–0.95 s: frames 0..22 wholly inside → 2..20; 2.12–2.98 s: 53..73 → 55..71.
    ASSERT_EQ(on.size(), 19u + 17u);
    EXPECT_EQ(on.front(), 2);
    EXPECT_EQ(on[18], 20);
    EXPECT_EQ(on[19], 55);
    EXPECT_EQ(on.back(), 71);
    EXPECT_EQ(stillFrames(w, 25.0, 10, 0).size(), 10u);
    EXPECT_THROW(stillFrames(w, 0.0, 10), InvalidArgument);
}

// ---- blinks ------------------------------------------------------------

// An eye-open trajectory of n frames, open at 1, with a blink from frame
// `start`: `onset` frames down to `low`, then `offset` frames back up to 1.
std::vector<double> blinkTrajectory(int n, int start, int onset, int offset, double low)
{
    std::vector<double> v(size_t(n), 1.0);
    for (int k = 1; k <= onset; ++k) v[size_t(start + k)] = 1.0 + (low - 1.0) * k / onset;
    for (int k = 1; k < offset; ++k) v[size_t(start + onset + k)] = low + (1.0 - low) * k / offset;
    return v;
}

std::vector<int> framesFrom(int first, int n)
{
    std::vector<int> f(static_cast<size_t>(n));
    for (int k = 0; k < n; ++k) f[size_t(k)] = first + k;
    return f;
}

TEST(Blinks, ThreeFrameOnsetSevenFrameOffset)
{
    const std::vector<double> v = blinkTrajectory(50, 10, 3, 7, -2.0);
    const std::vector<int> frames = framesFrom(100, 50);  // frame numbers, not indices
    const std::vector<Blink> b = findBlinks(frames, v, blinkThreshold(v, 1.0));
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b[0].start, 110);
    EXPECT_EQ(b[0].minimum, 113);
    EXPECT_EQ(b[0].end, 120);
    EXPECT_DOUBLE_EQ(b[0].depth, 3.0);  // the open level is the median, 1
    EXPECT_TRUE(b[0].complete);
    const BlinkStats st = summariseBlinks(b);
    EXPECT_EQ(st.detected, 1);
    EXPECT_EQ(st.complete, 1);
    EXPECT_EQ(st.onsetMedian, 3.0);
    EXPECT_EQ(st.offsetMedian, 7.0);
}

TEST(Blinks, SmallWigglesDoNotEndTheWalkButDeeperDipsDo)
{
    std::vector<double> v = blinkTrajectory(50, 10, 3, 7, -2.0);
    const std::vector<int> frames = framesFrom(0, 50);
    const double threshold = blinkThreshold(v, 1.0);
    v[16] = v[15] - 0.2;  // a dip of 7 % of the depth (3): walked through
    std::vector<Blink> b = findBlinks(frames, v, threshold);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b[0].end, 20);
    v[16] = v[15] - 0.5;  // 17 %: the eye is taken to stop opening at frame 15
    b = findBlinks(frames, v, threshold);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b[0].end, 15);
    EXPECT_TRUE(b[0].complete);  // stopped by the trajectory, not by the clip
    BlinkOptions strict;
    strict.wiggle = 0.01;
    v[16] = v[15] - 0.2;
    EXPECT_EQ(findBlinks(frames, v, threshold, strict)[0].end, 15);
}

TEST(Blinks, TheClipEdgeOrAMissingFrameLeavesABlinkIncomplete)
{
    const std::vector<double> v = blinkTrajectory(50, 10, 3, 7, -2.0);
    const double threshold = blinkThreshold(v, 1.0);
    // The clip starts while the eye is closing.
    const std::vector<double> late(v.begin() + 12, v.end());
    std::vector<Blink> b = findBlinks(framesFrom(12, 38), late, threshold);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b[0].start, 12);
    EXPECT_FALSE(b[0].complete);
    // Frames 16..18 are missing: the walk up stops at 15.
    std::vector<int> frames;
    std::vector<double> values;
    for (int k = 0; k < 50; ++k)
        if (k < 16 || k > 18) frames.push_back(k), values.push_back(v[size_t(k)]);
    b = findBlinks(frames, values, threshold);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(b[0].end, 15);
    EXPECT_FALSE(b[0].complete);
    EXPECT_EQ(summariseBlinks(b).complete, 0);
    EXPECT_TRUE(std::isnan(summariseBlinks(b).onsetMedian));
}

TEST(Blinks, TwoBlinksAreTwo)
{
    std::vector<double> v = blinkTrajectory(80, 10, 3, 7, -2.0);
    const std::vector<double> second = blinkTrajectory(80, 50, 4, 9, -1.0);
    for (int k = 50; k < 64; ++k) v[size_t(k)] = second[size_t(k)];
    const double threshold = 0.0;
    const std::vector<Blink> b = findBlinks(framesFrom(0, 80), v, threshold);
    ASSERT_EQ(b.size(), 2u);
    EXPECT_EQ(b[0].minimum, 13);
    EXPECT_EQ(b[1].start, 50);
    EXPECT_EQ(b[1].minimum, 54);
    EXPECT_EQ(b[1].end, 63);
    EXPECT_DOUBLE_EQ(b[1].depth, 2.0);
    EXPECT_THROW(findBlinks({0, 1}, {1.0}, 0.0), hf::InvalidArgument);
}

TEST(Blinks, ThresholdIsMeanMinusPopulationSd)
{
    EXPECT_DOUBLE_EQ(blinkThreshold({1, 2, 3, 4}, 2.0), 2.5 - 2.0 * std::sqrt(1.25));
    EXPECT_DOUBLE_EQ(blinkThreshold({5}, 3.0), 5.0);
    EXPECT_THROW(blinkThreshold({}, 1.0), hf::InvalidArgument);
}

TEST(Blinks, SummaryTimesOnlyCompleteBlinks)
{
    std::vector<Blink> b(3);
    b[0] = {10, 13, 20, 3.0, true};
    b[1] = {40, 44, 53, 2.0, true};
    b[2] = {70, 71, 72, 1.0, false};
    const BlinkStats st = summariseBlinks(b);
    EXPECT_EQ(st.detected, 3);
    EXPECT_EQ(st.complete, 2);
    EXPECT_EQ(st.onsetMedian, 4.0);  // the upper of the two middle values
    EXPECT_EQ(st.offsetMedian, 9.0);
    EXPECT_DOUBLE_EQ(st.onsetMean, 3.5);
    EXPECT_DOUBLE_EQ(st.offsetMean, 8.0);
    const BlinkStats none = summariseBlinks({});
    EXPECT_EQ(none.detected, 0);
    EXPECT_TRUE(std::isnan(none.offsetMean));
}

// ---- face PSNR ---------------------------------------------------------

TEST(FacePsnr, OverTheMaskOnly)
{
    cv::Mat a(10, 20, CV_8UC3), b;
    cv::RNG rng(3);
    rng.fill(a, cv::RNG::UNIFORM, 20, 200);
    cv::Mat mask(a.size(), CV_8UC1, cv::Scalar(0));
    mask.colRange(0, 8).setTo(200);
    mask.col(8).setTo(128);  // in
    mask.col(9).setTo(127);  // out
    b = a.clone();
    b.colRange(0, 9) += cv::Scalar::all(10);        // inside: every channel off by 10
    cv::bitwise_not(a.colRange(9, 20), b.colRange(9, 20));  // outside: wildly off, ignored
    EXPECT_NEAR(maskedPsnr(a, b, mask), 10.0 * std::log10(255.0 * 255.0 / 100.0), 1e-9);
    EXPECT_EQ(maskedPsnr(a, a, mask), kMaxPsnrDb);
    EXPECT_TRUE(std::isnan(maskedPsnr(a, b, cv::Mat(a.size(), CV_8UC1, cv::Scalar(0)))));
    EXPECT_THROW(maskedPsnr(a, b, cv::Mat(5, 5, CV_8UC1, cv::Scalar(255))), hf::InvalidArgument);
    EXPECT_THROW(maskedPsnr(a, cv::Mat(a.size(), CV_8UC4), mask), hf::InvalidArgument);
}

TEST(FacePsnr, ReplacedMaskIsTheFaceAlphaMovedByTheFit)
{
    cv::Mat face(20, 20, CV_8UC4, cv::Scalar(10, 20, 30, 0));
    face(cv::Rect(5, 5, 10, 10)).setTo(cv::Scalar(10, 20, 30, 255));
    render::ComposeResult fit;
    fit.transform.scale = 2.0;
    fit.transform.translation << 30.0, 40.0;
    cv::Mat alpha, mask;
    replacedFaceMask(face, fit, cv::Size(100, 80), alpha, mask);
    ASSERT_EQ(mask.size(), cv::Size(100, 80));
    ASSERT_EQ(mask.type(), CV_8UC1);
    // The square (5..14)² lands on about (40..59) × (50..69): inside 255, well outside 0.
    EXPECT_EQ(mask.at<uchar>(60, 55), 255);
    EXPECT_EQ(mask.at<uchar>(51, 41), 255);
    EXPECT_EQ(mask.at<uchar>(45, 55), 0);
    EXPECT_EQ(mask.at<uchar>(60, 35), 0);
    EXPECT_EQ(mask.at<uchar>(10, 10), 0);
    EXPECT_NEAR(cv::countNonZero(mask > 127), 20 * 20, 2 * 20 + 2);
}

// SSIM: 1 for identical images, lower for a blur (lost structure) than for
// a small brightness offset (kept structure), independent of the channel
// order only through the grey conversion; NaN outside the frame.
TEST(Ssim, StructureNotBrightness)
{
    cv::Mat a(120, 160, CV_8UC3);
    std::mt19937 rng(7);
    cv::randu(a, cv::Scalar::all(40), cv::Scalar::all(200));
    cv::GaussianBlur(a, a, cv::Size(0, 0), 1.0);
    const cv::Rect box(30, 20, 80, 60);
    EXPECT_NEAR(ssim(a, a, box), 1.0, 1e-12);
    cv::Mat blurred, brighter;
    cv::GaussianBlur(a, blurred, cv::Size(0, 0), 2.0);
    a.convertTo(brighter, -1, 1.0, 8.0);
    const double sb = ssim(a, blurred, box), sl = ssim(a, brighter, box);
    EXPECT_LT(sb, 0.8);
    EXPECT_GT(sl, 0.97);
    EXPECT_LT(sl, 1.0);
    EXPECT_NEAR(ssim(a, blurred, box), ssim(blurred, a, box), 1e-12);  // symmetric
    EXPECT_TRUE(std::isnan(ssim(a, a, cv::Rect(500, 500, 10, 10))));
    EXPECT_THROW(ssim(a, cv::Mat(10, 10, CV_8UC3), box), hf::InvalidArgument);
}

TEST(Ssim, UpperFaceBoxSpansBrowsToEyes)
{
    Landmarks p = Landmarks::Zero();
    for (int i = 0; i < 68; ++i) p.row(i) << 100 + i, 50 + 2 * i;
    const cv::Rect b = upperFaceBox(p, cv::Size(400, 400));
    EXPECT_EQ(b, cv::Rect(cv::Point(117, 84), cv::Point(148, 145)));
    p(20, 0) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(upperFaceBox(p, cv::Size(400, 400)).empty());
}

}  // namespace
}  // namespace hf::eval

namespace hf::eval {

TEST(Silence, PoolsOnlySilentFramesAndJudgesCalm)
{
    SilenceAccumulator acc;
    // Frames 0..9; silent 0..4. Real mouth at rest ≈ 2 px (± 0.5); the
    // synthetic one chatters in frames 0..4 with s.d. ≈ 1.6 px.
    const std::vector<double> truth = {2.5, 1.5, 2.5, 1.5, 2.0, 9, 9, 9, 9, 9};
    const std::vector<double> calm = {2.2, 1.8, 2.2, 1.8, 2.0, 0, 0, 0, 0, 0};
    const std::vector<double> chatter = {0.0, 4.0, 0.0, 4.0, 2.0, 9, 9, 9, 9, 9};
    std::vector<int> frames(10);
    for (int k = 0; k < 10; ++k) frames[size_t(k)] = k;
    const std::vector<bool> still = {true, true, true, true, true, false, false, false, false, false};
    acc.add(calm, truth, frames, still);
    const SilenceScores a = acc.result();
    EXPECT_EQ(a.frames, 5);
    EXPECT_NEAR(a.truthMean, 2.0, 1e-12);
    EXPECT_NEAR(a.truthSd, 0.5, 1e-12);
    EXPECT_NEAR(a.sdRatio(), 0.4, 1e-12);
    EXPECT_TRUE(a.calm());
    SilenceAccumulator b;
    b.add(chatter, truth, frames, still);
    EXPECT_FALSE(b.result().calm());
    EXPECT_GT(b.result().sdRatio(), 1.5);
    SilenceAccumulator gaping;
    gaping.add({5, 5.2, 4.8, 5, 5, 0, 0, 0, 0, 0}, truth, frames, still);
    EXPECT_FALSE(gaping.result().calm());  // mean 6 s.d. above the real one
    EXPECT_NEAR(gaping.result().meanOffset(), 6.0, 1e-9);
    EXPECT_THROW(gaping.add({1, 2}, truth, frames, still), InvalidArgument);
    SilenceAccumulator pooled = acc;
    pooled.merge(b);
    EXPECT_EQ(pooled.result().frames, 10);
    SilenceAccumulator none;
    none.add(calm, truth, frames, {});  // no alignment: nothing pooled
    EXPECT_EQ(none.result().frames, 0);
    EXPECT_EQ(SilenceAccumulator().result().frames, 0);
}

}  // namespace hf::eval
