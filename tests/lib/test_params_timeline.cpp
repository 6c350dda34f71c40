// lib/animation parameter trajectories over time: ParamsTimeline (output
// frame times computed from k with no drift over ten minutes or days,
// interpolation, holding, late starts, segment stops, rate changes, the
// EOS tail) and ParamsCleaner (stream layout binding, NaN replacement, the
// ±kParamLimitSd clamp, keyframes added to the stream).
#include "hierface/animation/keyframes.hpp"
#include "hierface/animation/param_limit.hpp"
#include "hierface/animation/params_cleaner.hpp"
#include "hierface/animation/params_timeline.hpp"
#include "hierface/core/error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace {

using namespace hf::animation;

constexpr std::uint64_t kSecond = 1000000000u;
constexpr std::uint64_t kMs = 1000000u;

// floor(k · 10⁹ · d / n) ns, computed as q·(10⁹·d) + floor(r·10⁹·d / n) with
// k = q·n + r: exact in 64 bits for any k a stream reaches.
std::uint64_t expectedTime(std::uint64_t k, int n, int d)
{
    const std::uint64_t q = k / std::uint64_t(n), r = k % std::uint64_t(n);
    return q * kSecond * std::uint64_t(d) + r * kSecond * std::uint64_t(d) / std::uint64_t(n);
}

Eigen::VectorXf values(std::initializer_list<float> v)
{
    Eigen::VectorXf x(Eigen::Index(v.size()));
    Eigen::Index i = 0;
    for (float f : v) x[i++] = f;
    return x;
}

// Every output frame due now (draining: up to the end).
std::vector<std::pair<ParamsTimeline::OutputFrame, Eigen::VectorXf>> drain(ParamsTimeline& t, bool draining)
{
    std::vector<std::pair<ParamsTimeline::OutputFrame, Eigen::VectorXf>> out;
    ParamsTimeline::OutputFrame f;
    Eigen::VectorXf v;
    while (t.next(draining, f, v)) out.emplace_back(f, v);
    return out;
}

// ---- ParamsTimeline --------------------------------------------------------

// Ten minutes of 50 Hz parameters (changing every 10 s) at n/d fps: every
// PTS is exactly t_k, durations tile, the last frame starts before 600 s and
// the next would not.
void tenMinutes(int n, int d)
{
    ParamsTimeline t;
    t.setRate(n, d);
    t.reset(0);
    std::uint64_t k = 0;
    int bad = 0;
    auto check = [&](bool draining) {
        for (const auto& [f, v] : drain(t, draining)) {
            const std::uint64_t expect = expectedTime(k, n, d);
            if ((f.index != std::int64_t(k) || f.pts != expect || f.duration != expectedTime(k + 1, n, d) - expect) &&
                ++bad < 5)
                ADD_FAILURE() << n << "/" << d << " frame " << k << ": PTS " << f.pts << ", expected " << expect;
            ++k;
        }
    };
    Eigen::VectorXf v = values({0.0f});
    for (int i = 0; i < 600 * 50; ++i) {
        if (i % 500 == 0) v[0] = float((i / 500) % 3) - 1.0f;
        ASSERT_TRUE(t.push(expectedTime(std::uint64_t(i), 50, 1), kSecond / 50, v));
        check(false);
    }
    check(true);
    EXPECT_EQ(bad, 0);
    EXPECT_EQ(std::int64_t(k), t.produced());
    EXPECT_NEAR(double(k), 600.0 * n / d, 1.0) << n << "/" << d;
    EXPECT_LT(expectedTime(k - 1, n, d), 600 * kSecond);
    EXPECT_GE(expectedTime(k, n, d), 600 * kSecond);
}

TEST(ParamsTimeline, TenMinutesWithoutDriftAt25Fps) { tenMinutes(25, 1); }
TEST(ParamsTimeline, TenMinutesWithoutDriftAt30Fps) { tenMinutes(30, 1); }
TEST(ParamsTimeline, TenMinutesWithoutDriftAtNtscRate) { tenMinutes(30000, 1001); }

TEST(ParamsTimeline, FrameTimesStayExactAfterDays)
{
    // 200 hours at 30000/1001 fps: k · 10⁹ · 1001 no longer fits 64 bits.
    ParamsTimeline t;
    t.setRate(30000, 1001);
    t.reset(7 * kMs);
    const std::uint64_t k = 200ull * 3600 * 30;
    ASSERT_GT(double(k) * 1e9 * 1001, double(std::numeric_limits<std::uint64_t>::max()));
    EXPECT_EQ(t.frameTime(std::int64_t(k)), 7 * kMs + expectedTime(k, 30000, 1001));
    EXPECT_EQ(t.frameTime(std::int64_t(k) + 1) - t.frameTime(std::int64_t(k)),
              expectedTime(k + 1, 30000, 1001) - expectedTime(k, 30000, 1001));
}

TEST(ParamsTimeline, InterpolatesBetweenFramesAndHoldsTheLast)
{
    ParamsTimeline t;
    t.setRate(100, 1);
    t.reset(0);
    ASSERT_TRUE(t.push(0, kSecond / 50, values({0.0f, 4.0f})));
    auto out = drain(t, false);
    ASSERT_EQ(out.size(), 1u);  // t = 0 only: 10 ms waits for the frame after it
    EXPECT_EQ(out[0].second, values({0.0f, 4.0f}));
    ASSERT_TRUE(t.push(20 * kMs, kSecond / 50, values({2.0f, -4.0f})));
    out = drain(t, false);
    ASSERT_EQ(out.size(), 2u);  // 10 and 20 ms
    EXPECT_EQ(out[0].first.pts, 10 * kMs);
    EXPECT_FLOAT_EQ(out[0].second[0], 1.0f);  // halfway: the mean
    EXPECT_FLOAT_EQ(out[0].second[1], 0.0f);
    EXPECT_EQ(out[1].second, values({2.0f, -4.0f}));  // exactly at a frame's PTS: its values
    out = drain(t, true);
    ASSERT_EQ(out.size(), 1u);  // the tail: 30 ms, before the last frame's end (40 ms)
    EXPECT_EQ(out[0].first.pts, 30 * kMs);
    EXPECT_EQ(out[0].second, values({2.0f, -4.0f}));
    EXPECT_FALSE(t.next(true, out[0].first, out[0].second));
}

TEST(ParamsTimeline, InterpolationWeightIsExactOverLongStreams)
{
    // Two frames 4 s apart, 3 h into the stream (ns): at 1 fps the weights
    // are exactly 0, 1/4, 1/2, 3/4, 1.
    ParamsTimeline t;
    t.setRate(1, 1);
    const std::uint64_t base = 3 * 3600 * kSecond;
    t.reset(base);
    t.push(base, kSecond, values({0.0f}));
    t.push(base + 4 * kSecond, kSecond, values({1.0f}));
    auto out = drain(t, false);
    ASSERT_EQ(out.size(), 5u);
    for (int k = 0; k < 5; ++k) EXPECT_FLOAT_EQ(out[size_t(k)].second[0], 0.25f * float(k)) << k;
}

TEST(ParamsTimeline, LateStartProducesNoBurstOfHeldFrames)
{
    ParamsTimeline t;
    t.setRate(25, 1);
    t.reset(0);
    t.push(1005 * kMs, kSecond / 50, values({1.0f}));
    t.push(1025 * kMs, kSecond / 50, values({1.0f}));
    auto out = drain(t, true);
    ASSERT_EQ(out.size(), 1u);  // 1.04 s: the first t_k at or after 1.005 s, before 1.045 s
    EXPECT_EQ(out[0].first.index, 26);
    EXPECT_EQ(out[0].first.pts, 1040 * kMs);
}

TEST(ParamsTimeline, SegmentStopEndsTheOutput)
{
    ParamsTimeline t;
    t.setRate(50, 1);
    t.reset(0, 100 * kMs);
    for (int i = 0; i < 10; ++i) t.push(std::uint64_t(i) * 20 * kMs, 20 * kMs, values({0.0f}));
    auto out = drain(t, true);
    ASSERT_EQ(out.size(), 5u);  // 0 .. 80 ms: none at or after 100 ms
    EXPECT_EQ(out.back().first.pts, 80 * kMs);
}

TEST(ParamsTimeline, TimestampsGoingBackAreRefusedAndEqualOnesReplace)
{
    ParamsTimeline t;
    t.setRate(50, 1);
    t.reset(0);
    EXPECT_TRUE(t.push(40 * kMs, 20 * kMs, values({1.0f})));
    EXPECT_FALSE(t.push(20 * kMs, 20 * kMs, values({9.0f})));
    EXPECT_TRUE(t.push(40 * kMs, 20 * kMs, values({2.0f})));
    auto out = drain(t, true);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].first.pts, 40 * kMs);
    EXPECT_EQ(out[0].second, values({2.0f}));
}

TEST(ParamsTimeline, UnknownDurationEndsAtThePts)
{
    ParamsTimeline t;
    t.setRate(100, 1);
    t.reset(0);
    t.push(0, 0, values({0.0f}));
    t.push(20 * kMs, 0, values({1.0f}));
    auto out = drain(t, true);
    ASSERT_EQ(out.size(), 3u);  // 0, 10, 20 ms: nothing after the last PTS
    EXPECT_EQ(out.back().first.pts, 20 * kMs);
}

TEST(ParamsTimeline, RateChangeGoesOnFromTheNextFrameTime)
{
    ParamsTimeline t;
    t.setRate(25, 1);
    t.reset(0);
    for (int i = 0; i < 75; ++i) t.push(std::uint64_t(i) * 20 * kMs, 20 * kMs, values({0.0f}));
    auto before = drain(t, false);
    ASSERT_EQ(before.size(), 38u);  // 0 .. 1.48 s
    t.changeRate(50, 1);
    EXPECT_EQ(t.rateNum(), 50);
    for (int i = 75; i < 100; ++i) t.push(std::uint64_t(i) * 20 * kMs, 20 * kMs, values({0.0f}));
    auto after = drain(t, true);
    ASSERT_EQ(after.size(), 24u);  // 1.52 .. 1.98 s every 20 ms
    for (size_t k = 0; k < after.size(); ++k) {
        EXPECT_EQ(after[k].first.pts, 1520 * kMs + k * 20 * kMs) << k;
        EXPECT_EQ(after[k].first.duration, 20 * kMs) << k;
        EXPECT_EQ(after[k].first.index, std::int64_t(k));
    }
}

TEST(ParamsTimeline, ResetStartsANewSegmentAndClearFramesKeepsCounting)
{
    ParamsTimeline t;
    t.setRate(50, 1);
    t.reset(0);
    for (int i = 0; i < 5; ++i) t.push(std::uint64_t(i) * 20 * kMs, 20 * kMs, values({-1.0f}));
    EXPECT_EQ(drain(t, false).size(), 5u);
    t.clearFrames();  // a new layout: no interpolation towards the old frames
    EXPECT_FALSE(t.hasFrames());
    t.push(100 * kMs, 20 * kMs, values({1.0f}));
    auto out = drain(t, false);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].first.index, 5);
    EXPECT_EQ(out[0].second, values({1.0f}));
    t.reset(5010 * kMs);  // a seek: frames at 5.01 + k/50 s
    t.push(5020 * kMs, 20 * kMs, values({2.0f}));
    out = drain(t, true);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].first.pts, 5030 * kMs);
    EXPECT_EQ(out[0].first.index, 1);
    EXPECT_EQ(out[0].second, values({2.0f}));
}

TEST(ParamsTimeline, RatesMustBePositive)
{
    ParamsTimeline t;
    EXPECT_THROW(t.setRate(0, 1), hf::InvalidArgument);
    EXPECT_THROW(t.setRate(25, 0), hf::InvalidArgument);
    EXPECT_THROW(t.changeRate(-25, 1), hf::InvalidArgument);
    EXPECT_EQ(t.rateNum(), 25);
}

// ---- ParamsCleaner ---------------------------------------------------------

ParamsNode node(const std::string& name, std::initializer_list<double> sd)
{
    ParamsNode n{name, Eigen::VectorXd(Eigen::Index(sd.size()))};
    Eigen::Index i = 0;
    for (double s : sd) n.standardDeviations[i++] = s;
    return n;
}

std::vector<ParamsNode> nodes() { return {node("face", {4.0, 2.0}), node("eye_l", {1.0}), node("mouth", {5.0, 2.0, 0.5})}; }

TEST(ParamsCleaner, TheLimitIsTable10Point1sThreeSd)
{
    EXPECT_EQ(kParamLimitSd, 3.0);
    EXPECT_EQ(KeyframeOptions().limit, kParamLimitSd);
    EXPECT_THROW(ParamsCleaner(nodes(), 0.0), hf::InvalidArgument);
    EXPECT_THROW(ParamsCleaner(nodes(), std::numeric_limits<double>::infinity()), hf::InvalidArgument);
}

TEST(ParamsCleaner, BindNamesEveryMismatchAndKeepsTheOldBinding)
{
    ParamsCleaner c(nodes());
    EXPECT_EQ(c.bind({"mouth", "eye_l"}, {3, 1}), "");
    EXPECT_EQ(c.streamDims(), 4);
    EXPECT_EQ(c.bind({"nose"}, {2}), "The stream's node \"nose\" is not in the model (its nodes: face, eye_l, mouth).");
    EXPECT_EQ(c.bind({"mouth"}, {4}), "The stream has 4 parameters for node \"mouth\" but the model's node has 3 modes.");
    EXPECT_EQ(c.bind({"eye_l", "eye_l"}, {1, 1}), "The stream names node \"eye_l\" twice.");
    EXPECT_EQ(c.bind({"eye_l"}, {1, 1}), "The stream's node list and node-dims differ in length.");
    EXPECT_EQ(c.streamDims(), 4);
    EXPECT_EQ(c.lastValid(), Eigen::VectorXf::Zero(4));
    Eigen::VectorXf wrong = Eigen::VectorXf::Zero(3);
    EXPECT_THROW(c.clean(wrong), hf::InvalidArgument);
}

TEST(ParamsCleaner, NonFiniteValuesRepeatTheLastValidOnes)
{
    ParamsCleaner c(nodes());
    ASSERT_EQ(c.bind({"mouth"}, {3}), "");
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    Eigen::VectorXf f = values({nan, 1.0f, 0.5f});
    auto counts = c.clean(f);
    EXPECT_EQ(counts.nonFinite, 1);
    EXPECT_EQ(counts.clamped, 0);
    EXPECT_EQ(f, values({0.0f, 1.0f, 0.5f}));  // before any valid value: 0 (the mean)
    f = values({nan, -inf, 0.25f});
    counts = c.clean(f);
    EXPECT_EQ(counts.nonFinite, 2);
    EXPECT_EQ(f, values({0.0f, 1.0f, 0.25f}));
    EXPECT_EQ(c.lastValid(), f);
}

TEST(ParamsCleaner, EachModeIsClampedToThreeSd)
{
    ParamsCleaner c(nodes());
    ASSERT_EQ(c.bind({"eye_l", "mouth"}, {1, 3}), "");
    Eigen::VectorXf f = values({2.9f, 16.0f, -6.5f, 1.5f});  // mouth s.d. 5, 2, 0.5
    auto counts = c.clean(f);
    EXPECT_EQ(counts.clamped, 2);
    EXPECT_EQ(f, values({2.9f, 15.0f, -6.0f, 1.5f}));
    // A NaN after a clamped value repeats the clamped value.
    f = values({std::nanf(""), 0.0f, 0.0f, 0.0f});
    c.clean(f);
    EXPECT_FLOAT_EQ(f[0], 2.9f);
    // Another limit scales every bound.
    ParamsCleaner two(nodes(), 2.0);
    ASSERT_EQ(two.bind({"eye_l"}, {1}), "");
    f = values({-2.5f});
    EXPECT_EQ(two.clean(f).clamped, 1);
    EXPECT_EQ(f, values({-2.0f}));
}

TEST(ParamsCleaner, AssembleAddsKeyframesToTheStreamAndClampsTheSum)
{
    ParamsCleaner c(nodes());
    ASSERT_EQ(c.bind({"mouth", "eye_l"}, {3, 1}), "");
    const Eigen::VectorXf stream = values({10.0f, -1.0f, 0.5f, 2.0f});
    std::vector<Eigen::VectorXd> out;
    // Without animation: the stream's slices; face (not streamed) empty.
    EXPECT_EQ(c.assemble(stream, nullptr, {false, false, false}, out), 0);
    ASSERT_EQ(out.size(), 3u);
    EXPECT_EQ(out[0].size(), 0);
    EXPECT_EQ(out[1], Eigen::VectorXd::Constant(1, 2.0));
    EXPECT_EQ(out[2], (Eigen::VectorXd(3) << 10.0, -1.0, 0.5).finished());
    // Animated face and eye: face from zeros, eye added and clamped to 3 s.d.
    const std::vector<Eigen::VectorXd> anim = {(Eigen::VectorXd(2) << 1.0, -7.0).finished(),
                                               Eigen::VectorXd::Constant(1, 1.5), Eigen::VectorXd::Constant(3, 100.0)};
    EXPECT_EQ(c.assemble(stream, &anim, {true, true, false}, out), 2);  // face mode 1 (-7 < -6), eye (3.5 > 3)
    EXPECT_EQ(out[0], (Eigen::VectorXd(2) << 1.0, -6.0).finished());
    EXPECT_EQ(out[1], Eigen::VectorXd::Constant(1, 3.0));
    EXPECT_EQ(out[2], (Eigen::VectorXd(3) << 10.0, -1.0, 0.5).finished());  // not animated: untouched
}

}  // namespace
