// Tests for lib/eval articulation.hpp: constructed mouth-opening
// trajectories with known closures at bilabial onsets, clearly open onsets
// and wide openings, so every count is known.
#include "hierface/core/error.hpp"
#include "hierface/eval/articulation.hpp"
#include "hierface/eval/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hf::eval {
namespace {

constexpr double kFps = 25.0;

// 60 frames. Real gap: rests at 1 px (frames 0..4 and 55..59 give lo = 1),
// open at 6 px, one wide opening to 11 px (hi ≈ 11) in "red" (frames
// 36..39), a closure to 1 px at "bin"'s onset (frame 10) and at "place"'s
// (frame 25).
std::vector<double> realGap()
{
    std::vector<double> v(60, 6.0);
    for (int k : {0, 1, 2, 3, 4, 55, 56, 57, 58, 59}) v[size_t(k)] = 1.0;
    for (int k : {9, 10, 11}) v[size_t(k)] = 1.0;
    for (int k : {24, 25, 26}) v[size_t(k)] = 1.0;
    for (int k : {36, 37, 38, 39}) v[size_t(k)] = 11.0;
    return v;
}

std::vector<WordSegment> words()
{
    // Frame k at k / 25 s: bin 10..17, place 25..32, red 33..44 ("red"'s
    // onset at 33 is open: 6 px), at 45..54.
    return {{0.0, 0.4, "sil"}, {0.4, 0.72, "bin"}, {1.0, 1.32, "place"},
            {1.32, 1.8, "red"}, {1.8, 2.2, "at"}, {2.2, 2.4, "sil"}};
}

TEST(Articulation, CountsClosuresOpenOnsetsAndPeaksOfAPerfectCopy)
{
    const auto t = realGap();
    const ArticulationScores s = scoreArticulation(words(), kFps, t, t);
    EXPECT_EQ(s.realClosures, 2);
    EXPECT_EQ(s.reproducedClosures, 2);
    EXPECT_EQ(s.openOnsets, 2);  // red (frames 31..35 all 6 px or more) and at (43..47)
    EXPECT_EQ(s.falseClosures, 0);
    EXPECT_EQ(s.widePeaks, 1);   // red
    EXPECT_EQ(s.peaksReached, 1);
    EXPECT_DOUBLE_EQ(s.closureRate(), 1.0);
    EXPECT_DOUBLE_EQ(s.falseClosureRate(), 0.0);
}

TEST(Articulation, AnAveragingMouthMissesClosuresAndPeaks)
{
    // Narrows to 4 px at the bilabials (level 0.3 is 1 + 0.3 × 10 = 4 px: 4.5
    // is not closed) and peaks at 8 px (0.7 of the real 10 above lo < 0.8).
    std::vector<double> s = realGap();
    for (double& x : s)
        if (x == 1.0) x = 4.5;
    for (int k : {36, 37, 38, 39}) s[size_t(k)] = 8.0;
    const ArticulationScores a = scoreArticulation(words(), kFps, realGap(), s);
    EXPECT_EQ(a.realClosures, 2);
    EXPECT_EQ(a.reproducedClosures, 0);
    EXPECT_EQ(a.widePeaks, 1);
    EXPECT_EQ(a.peaksReached, 0);
    EXPECT_DOUBLE_EQ(a.closureRate(), 0.0);
}

TEST(Articulation, ClosingEverywhereIsCountedAsFalseClosures)
{
    const std::vector<double> shut(60, 1.0);
    const ArticulationScores a = scoreArticulation(words(), kFps, realGap(), shut);
    EXPECT_EQ(a.reproducedClosures, 2);
    EXPECT_EQ(a.falseClosures, 2);
    EXPECT_DOUBLE_EQ(a.falseClosureRate(), 1.0);
}

TEST(Articulation, ClosureTwoFramesLateStillCountsThreeDoesNot)
{
    std::vector<double> late = realGap();
    for (int k : {9, 10, 11}) late[size_t(k)] = 6.0;
    late[12] = 1.0;  // "bin" onset at 10: window 8..12
    EXPECT_EQ(scoreArticulation(words(), kFps, realGap(), late).reproducedClosures, 2);
    late[12] = 6.0;
    late[13] = 1.0;
    EXPECT_EQ(scoreArticulation(words(), kFps, realGap(), late).reproducedClosures, 1);
}

TEST(Articulation, TheLetterMClosesAtItsEndAndNaNFramesAreSkipped)
{
    bool atEnd = false;
    EXPECT_TRUE(isBilabialWord("m", &atEnd));
    EXPECT_TRUE(atEnd);
    EXPECT_TRUE(isBilabialWord("please", &atEnd));
    EXPECT_FALSE(atEnd);
    EXPECT_FALSE(isBilabialWord("five"));
    EXPECT_FALSE(isBilabialWord("sil"));
    // "m" 10..20: open onset, closed at its end (frame 20).
    std::vector<double> t(40, 6.0);
    for (int k : {0, 1, 2, 3, 36, 37, 38, 39}) t[size_t(k)] = 1.0;
    for (int k : {30, 31}) t[size_t(k)] = 11.0;
    for (int k : {19, 20, 21}) t[size_t(k)] = 1.0;
    const std::vector<WordSegment> w = {{0.0, 0.4, "sil"}, {0.4, 0.8, "m"}, {0.8, 1.44, "red"}, {1.44, 1.6, "sil"}};
    ArticulationScores a = scoreArticulation(w, kFps, t, t);
    EXPECT_EQ(a.realClosures, 1);
    EXPECT_EQ(a.reproducedClosures, 1);
    EXPECT_EQ(a.openOnsets, 1);  // "m"'s own start; "red" starts at the closure
    // Without any scored frame in the window the closure is not counted.
    std::vector<double> s = t;
    for (int k = 18; k <= 22; ++k) s[size_t(k)] = std::nan("");
    a = scoreArticulation(w, kFps, t, s);
    EXPECT_EQ(a.realClosures, 0);
    EXPECT_TRUE(std::isnan(a.closureRate()));
}

TEST(Articulation, FromTrajectoryScoresAndBadInput)
{
    TrajectoryScores sc;
    const auto t = realGap();
    for (int k = 0; k < 60; ++k) {
        sc.openingFrames.push_back(k);
        sc.openingTruth.push_back(t[size_t(k)]);
        sc.openingSynthImage.push_back(t[size_t(k)]);
    }
    const ArticulationScores a = scoreArticulation(words(), kFps, sc, 60);
    EXPECT_EQ(a.reproducedClosures, 2);
    ArticulationScores sum = a;
    sum += a;
    EXPECT_EQ(sum.realClosures, 4);
    EXPECT_EQ(sum.widePeaks, 2);
    // A flat real mouth scores nothing.
    EXPECT_EQ(scoreArticulation(words(), kFps, std::vector<double>(60, 3.0), t).realClosures, 0);
    EXPECT_THROW(scoreArticulation(words(), kFps, t, std::vector<double>(59, 1.0)), InvalidArgument);
    EXPECT_THROW(scoreArticulation(words(), 0.0, t, t), InvalidArgument);
    ArticulationOptions bad;
    bad.openLevel = 0.2;
    EXPECT_THROW(scoreArticulation(words(), kFps, t, t, bad), InvalidArgument);
}

}  // namespace
}  // namespace hf::eval
