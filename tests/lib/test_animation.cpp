// lib/animation keyframes: interpolation, presets (shape and sign from the
// meanings), automatic blinking (determinism, interval statistics,
// combination with keys), the JSON file (every error names FILE:LINE) and
// the shipped example files.
#include "hierface/core/error.hpp"
#include "hierface/animation/blink_schedule.hpp"
#include "hierface/animation/keyframe_player.hpp"
#include "hierface/animation/keyframes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numeric>

namespace {

using hf::model::Feature;
using hf::model::ModeMeaning;
using namespace hf::animation;

KeyframeTarget target(const std::string& name, std::vector<double> sd, std::vector<ModeMeaning> meanings = {})
{
    KeyframeTarget t;
    t.name = name;
    t.modes = int(sd.size());
    t.standardDeviations = Eigen::Map<Eigen::VectorXd>(sd.data(), Eigen::Index(sd.size()));
    t.meanings = std::move(meanings);
    return t;
}

ModeMeaning meaning(Feature f, int mode, int sign)
{
    ModeMeaning m;
    m.feature = f;
    m.mode = mode;
    m.sign = sign;
    m.correlation = 0.9;
    return m;
}

// A model-1-like set: the eyes' eye-open modes differ in index and sign
// (as the thesis's left/right eyes did, §10.1), and so do the brows'.
std::vector<KeyframeTarget> model1()
{
    return {
        target("face", {4.0, 3.0}),
        target("brow_l", {2.0, 1.0}, {meaning(Feature::BrowRaise, 0, -1)}),
        target("eye_l", {2.0, 1.5, 0.5}, {meaning(Feature::EyeOpen, 1, +1)}),
        target("brow_r", {3.0, 1.0}, {meaning(Feature::BrowRaise, 0, +1)}),
        target("eye_r", {1.0, 2.0, 1.0}, {meaning(Feature::EyeOpen, 0, -1)}),
        target("lower_face", {1.0}),
        target("mouth", {5.0, 2.0, 1.0, 0.5}, {meaning(Feature::MouthOpen, 0, +1)}),
    };
}

std::vector<KeyframeTarget> model2() { return {target("face", {4.0, 3.0}), target("mouth", {5.0, 2.0})}; }

std::string file(const std::string& body)
{
    return "{\n  \"format\": \"hierface-keyframes\",\n  \"version\": 1" + (body.empty() ? "" : ",\n" + body) + "\n}\n";
}

// The FormatError message of parsing `text`, "" when it parses.
std::string parseError(const std::string& text, std::vector<KeyframeTarget> targets = model1(),
                       KeyframeOptions opt = {})
{
    try {
        parseKeyframes(text, "k.json", std::move(targets), opt);
    } catch (const hf::FormatError& e) {
        return e.what();
    }
    return "";
}

TEST(Keyframes, LinearInterpolationAndScaling)
{
    Keyframes kf(model1());
    kf.addKey("mouth", 0, 0.0, 0.0);
    kf.addKey("mouth", 0, 2.0, -1.0);  // out of order on purpose: keys are kept sorted
    kf.addKey("mouth", 0, 1.0, 2.0);
    const int mouth = kf.find("mouth");
    EXPECT_DOUBLE_EQ(kf.value(mouth, 0, 0.5), 1.0);
    EXPECT_DOUBLE_EQ(kf.value(mouth, 0, 1.5), 0.5);
    EXPECT_DOUBLE_EQ(kf.value(mouth, 0, 1.0), 2.0);
    EXPECT_DOUBLE_EQ(kf.value(mouth, 0, 7.0), -1.0);  // holds the last key
    EXPECT_DOUBLE_EQ(kf.lastKeyTime(), 2.0);

    std::vector<Eigen::VectorXd> c;
    kf.evaluate(0.5, c);
    ASSERT_EQ(c.size(), 7u);
    EXPECT_DOUBLE_EQ(c[size_t(mouth)][0], 1.0 * 5.0);  // value × s.d.
    EXPECT_EQ(c[size_t(mouth)].size(), 4);
    EXPECT_DOUBLE_EQ(c[size_t(mouth)].tail(3).norm(), 0.0);
    for (size_t i = 0; i < c.size(); ++i) {
        if (int(i) != mouth) {
            EXPECT_DOUBLE_EQ(c[i].norm(), 0.0) << kf.targets()[i].name;
        }
    }
    EXPECT_TRUE(kf.evaluate(mouth, 1.5).isApprox(Eigen::Vector4d(2.5, 0, 0, 0)));
    EXPECT_EQ(kf.animatedTargets(), std::vector<int>{mouth});
}

TEST(Keyframes, SmoothInterpolationEasesWithoutOvershoot)
{
    Keyframes kf(model1(), KeyframeOptions{3.0, Interpolation::Smooth, false});
    kf.addKey("mouth", 1, 0.0, 0.0);
    kf.addKey("mouth", 1, 1.0, 2.0);
    kf.addKey("mouth", 1, 2.0, 1.0);
    const int mouth = kf.find("mouth");
    EXPECT_NEAR(kf.value(mouth, 1, 0.25), 2.0 * (0.0625 * 2.5), 1e-12);  // s²(3−2s), s = 1/4
    EXPECT_NEAR(kf.value(mouth, 1, 0.5), 1.0, 1e-12);
    EXPECT_NEAR(kf.value(mouth, 1, 1.75), 2.0 - 0.84375, 1e-12);
    double peak = 0;
    for (double t = 0; t <= 2.0; t += 0.001) peak = std::max(peak, kf.value(mouth, 1, t));
    EXPECT_LE(peak, 2.0 + 1e-12);
    // Zero slope at the keys (ease in/out) vs linear's constant slope.
    EXPECT_NEAR(kf.value(mouth, 1, 1e-3), 0.0, 1e-5);
    kf.setInterpolation("mouth", 1, Interpolation::Linear);
    EXPECT_NEAR(kf.value(mouth, 1, 0.25), 0.5, 1e-12);
}

TEST(Keyframes, BlinkShapeAndSignFromMeanings)
{
    Keyframes kf(model1());
    kf.addPreset(PresetEvent{Preset::Blink, 1.0});
    const int l = kf.find("eye_l"), r = kf.find("eye_r");
    // eye_l: eye-open is mode 1 with sign +1 → closing is negative; eye_r: mode 0, sign −1 → positive.
    EXPECT_DOUBLE_EQ(kf.value(l, 1, 1.0), 0.0);
    EXPECT_NEAR(kf.value(l, 1, 1.06), -1.5, 1e-9);          // half-way through the 0.12 s onset
    EXPECT_NEAR(kf.value(l, 1, 1.12), -3.0, 1e-9);          // closed at the end of the onset
    EXPECT_NEAR(kf.value(l, 1, 1.12 + 0.14), -1.5, 1e-9);   // half-way through the 0.28 s offset
    EXPECT_NEAR(kf.value(l, 1, 1.40), 0.0, 1e-9);
    EXPECT_NEAR(kf.value(r, 0, 1.12), +3.0, 1e-9);
    EXPECT_DOUBLE_EQ(kf.value(l, 0, 1.12), 0.0);  // other modes untouched
    EXPECT_NEAR(kf.evaluate(l, 1.12)[1], -3.0 * 1.5, 1e-9);
    EXPECT_NEAR(kf.evaluate(r, 1.12)[0], 3.0 * 1.0, 1e-9);
    // At 50 Hz the peak falls on a frame: frame 56 = 1.12 s.
    EXPECT_NEAR(kf.value(l, 1, 56 / 50.0), -3.0, 1e-9);
    EXPECT_NEAR(kf.lastKeyTime(), 1.40, 1e-12);
}

TEST(Keyframes, EyesClosedHoldsAndWinkIsOneSided)
{
    Keyframes kf(model1());
    kf.addPreset(PresetEvent{Preset::EyesClosed, 0.5, 1.0});
    kf.addPreset(PresetEvent{Preset::WinkRight, 3.0});
    const int l = kf.find("eye_l"), r = kf.find("eye_r");
    EXPECT_NEAR(kf.value(l, 1, 0.62), -3.0, 1e-9);
    EXPECT_NEAR(kf.value(l, 1, 1.1), -3.0, 1e-9);
    EXPECT_NEAR(kf.value(l, 1, 1.62), -3.0, 1e-9);
    EXPECT_NEAR(kf.value(l, 1, 1.90), 0.0, 1e-9);
    EXPECT_NEAR(kf.value(r, 0, 3.12), 3.0, 1e-9);
    EXPECT_NEAR(kf.value(l, 1, 3.12), 0.0, 1e-9);
}

TEST(Keyframes, BrowPresetsFollowTheirSigns)
{
    Keyframes kf(model1());
    kf.addPreset(PresetEvent{Preset::BrowRaise, 0.0, 1.0});
    kf.addPreset(PresetEvent{Preset::BrowLowerLeft, 3.0, 0.5, 2.0});
    const int bl = kf.find("brow_l"), br = kf.find("brow_r");
    // Onset 6 frames at 25 fps = 0.24 s; default amount 2.5 s.d.
    EXPECT_NEAR(kf.value(bl, 0, 0.24), -2.5, 1e-9);  // brow_l sign −1
    EXPECT_NEAR(kf.value(br, 0, 0.24), +2.5, 1e-9);
    EXPECT_NEAR(kf.value(br, 0, 0.12), +1.25, 1e-9);
    EXPECT_NEAR(kf.value(br, 0, 1.24 + 0.20), +1.25, 1e-9);  // offset 10 frames = 0.40 s
    EXPECT_NEAR(kf.value(br, 0, 1.64), 0.0, 1e-9);
    EXPECT_NEAR(kf.value(bl, 0, 3.5), +2.0, 1e-9);  // lowering brow_l: +2 with sign −1
    EXPECT_NEAR(kf.value(br, 0, 3.5), 0.0, 1e-9);
    EXPECT_NEAR(kf.evaluate(bl, 0.5)[0], -2.5 * 2.0, 1e-9);
}

TEST(Keyframes, WidenAndNarrowUseTheEyeOpenMeaning)
{
    Keyframes kf(model1());
    kf.addPreset(PresetEvent{Preset::EyeWiden, 0.0, 0.5});
    kf.addPreset(PresetEvent{Preset::EyeNarrow, 2.0, 0.5});
    const int l = kf.find("eye_l"), r = kf.find("eye_r");
    EXPECT_NEAR(kf.value(l, 1, 0.3), +2.0, 1e-9);   // opens (sign +1)
    EXPECT_NEAR(kf.value(r, 0, 0.3), -2.0, 1e-9);   // opens (sign −1)
    EXPECT_NEAR(kf.value(l, 1, 2.3), -1.5, 1e-9);   // closes part way
}

TEST(Keyframes, MissingNodesAreNamedOrIgnored)
{
    Keyframes m2(model2());
    try {
        m2.addPreset(PresetEvent{Preset::Blink, 0.0}, "here");
        FAIL() << "blink on model 2 did not throw";
    } catch (const hf::InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("\"eye_l\""), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).rfind("here: ", 0), 0u) << e.what();
    }
    EXPECT_THROW(m2.addKey("brow_r", 0, 0.0, 1.0), hf::InvalidArgument);
    EXPECT_THROW(m2.addKey("mouth", 2, 0.0, 1.0), hf::InvalidArgument);  // model 2's mouth has 2 modes
    m2.addKey("mouth", 1, 0.0, 1.0);  // raw keys on any node/mode
    EXPECT_NEAR(m2.evaluate(1, 0.0)[1], 2.0, 1e-12);

    Keyframes ignoring(model2(), KeyframeOptions{3.0, Interpolation::Linear, true});
    ignoring.addPreset(PresetEvent{Preset::Blink, 0.0});
    ignoring.addPreset(PresetEvent{Preset::BrowRaise, 1.0});
    EXPECT_FALSE(ignoring.hasKeys());
    EXPECT_EQ(ignoring.warnings().size(), 4u);  // each missing node once

    auto noMeaning = model1();
    noMeaning[2].meanings.clear();  // eye_l
    Keyframes kf(noMeaning);
    try {
        kf.addPreset(PresetEvent{Preset::Blink, 0.0});
        FAIL();
    } catch (const hf::InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("eye-open mode meaning"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(kf.hasKeys()) << "a failed preset must leave no partial keys";
}

TEST(Keyframes, CollisionsAndLimits)
{
    Keyframes kf(model1());
    kf.addPreset(PresetEvent{Preset::Blink, 1.0}, "a");
    EXPECT_THROW(kf.addPreset(PresetEvent{Preset::WinkLeft, 1.2}, "b"), hf::InvalidArgument);  // overlaps
    EXPECT_THROW(kf.addKey("eye_l", 1, 1.3, 0.5), hf::InvalidArgument);                       // inside span
    EXPECT_NO_THROW(kf.addKey("eye_l", 0, 1.3, 0.5));                                          // other mode
    EXPECT_THROW(kf.addKey("eye_l", 0, 1.3, 0.7), hf::InvalidArgument);                       // same time
    EXPECT_NO_THROW(kf.addPreset(PresetEvent{Preset::Blink, 1.5}));
    kf.addKey("mouth", 0, 0.0, 4.5, "m");
    ASSERT_EQ(kf.warnings().size(), 1u);
    EXPECT_EQ(kf.warnings()[0].rfind("m: ", 0), 0u) << kf.warnings()[0];
    EXPECT_DOUBLE_EQ(kf.value(kf.find("mouth"), 0, 0.0), 3.0);  // clamped to the limit
    EXPECT_THROW(kf.addPreset(PresetEvent{Preset::Blink, 5.0, 0.3}), hf::InvalidArgument);  // blink has no duration
    EXPECT_THROW(kf.addKey("mouth", 0, -1.0, 0.0), hf::InvalidArgument);
    EXPECT_THROW(kf.addKey("mouth", 0, 1.0, NAN), hf::InvalidArgument);
}

TEST(BlinkSchedule, DeterministicPerSeed)
{
    AutoBlinkOptions o;
    o.enabled = true;
    o.seed = 42;
    BlinkSchedule a(o), b(o);
    o.seed = 43;
    BlinkSchedule c(o);
    const auto sa = a.startsBetween(0, 120), sb = b.startsBetween(0, 120), sc = c.startsBetween(0, 120);
    EXPECT_EQ(sa, sb);
    EXPECT_NE(sa, sc);
    // Lazily generated and seekable: asking late first gives the same schedule.
    BlinkSchedule d(AutoBlinkOptions{true, 42});
    EXPECT_DOUBLE_EQ(d.start(20), sa.at(20));
    EXPECT_EQ(d.startsBetween(0, 120), sa);
}

TEST(BlinkSchedule, IntervalStatistics)
{
    AutoBlinkOptions o;
    o.enabled = true;
    o.seed = 7;
    BlinkSchedule s(o);
    const int n = 20000;
    std::vector<double> gaps;
    double prev = 0;
    for (int k = 0; k < n; ++k) {
        gaps.push_back(s.start(k) - prev);
        prev = s.start(k);
    }
    const double mean = std::accumulate(gaps.begin(), gaps.end(), 0.0) / n;
    double var = 0;
    for (double g : gaps) var += (g - mean) * (g - mean);
    const double sd = std::sqrt(var / (n - 1));
    EXPECT_NEAR(mean, 4.0, 0.05);
    EXPECT_NEAR(sd, 2.0, 0.1);
    EXPECT_GE(*std::min_element(gaps.begin(), gaps.end()), 1.0);
    // Right-skewed like real inter-blink intervals: median below the mean.
    std::nth_element(gaps.begin(), gaps.begin() + n / 2, gaps.end());
    EXPECT_LT(gaps[size_t(n / 2)], mean - 0.2);
}

TEST(BlinkSchedule, ClosureShapeAndValidation)
{
    AutoBlinkOptions o;
    o.enabled = true;
    BlinkSchedule s(o);
    const double t0 = s.start(0);
    EXPECT_GE(t0, 1.0);
    EXPECT_DOUBLE_EQ(s.closure(t0 - 0.01), 0.0);
    EXPECT_NEAR(s.closure(t0 + 0.06), 1.5, 1e-9);
    EXPECT_NEAR(s.closure(t0 + 0.12), 3.0, 1e-9);
    EXPECT_NEAR(s.closure(t0 + 0.26), 1.5, 1e-9);
    EXPECT_DOUBLE_EQ(s.closure(t0 + 0.41), 0.0);
    o.minInterval = 0.3;  // shorter than one blink
    EXPECT_THROW(BlinkSchedule{o}, hf::InvalidArgument);
    o.minInterval = 5.0;  // above the mean
    EXPECT_THROW(BlinkSchedule{o}, hf::InvalidArgument);
}

TEST(Keyframes, AutoBlinkCombinesByStrongerClosure)
{
    AutoBlinkOptions o;
    o.enabled = true;
    o.seed = 3;
    BlinkSchedule ref(o);
    const double t0 = ref.start(0), t1 = ref.start(1);
    Keyframes kf(model1());
    ASSERT_GE(t1 - t0, 1.0);
    kf.addPreset(PresetEvent{Preset::EyeWiden, 0.0, t0 + 0.3});     // wide over the first blink (ends t0 + 0.94)
    kf.addPreset(PresetEvent{Preset::EyesClosed, t1 - 0.05, 0.5});  // closed over the second
    kf.setAutoBlink(o);
    const int l = kf.find("eye_l"), r = kf.find("eye_r");
    EXPECT_EQ(kf.blinkTargets(), (std::vector<int>{l, r}));
    EXPECT_NEAR(kf.value(l, 1, t0 - 0.05), 2.0, 1e-9);    // widened before the blink
    EXPECT_NEAR(kf.value(l, 1, t0 + 0.12), -3.0, 1e-9);   // the blink still closes fully
    EXPECT_NEAR(kf.value(r, 0, t0 + 0.12), 3.0, 1e-9);
    EXPECT_NEAR(kf.value(l, 1, t0 + 0.12 + 0.14), (2.0 - 3.0) / 2, 1e-9);  // half-way back to wide
    EXPECT_NEAR(kf.value(l, 1, t0 + 0.40), 2.0, 1e-9);    // wide again after the blink
    EXPECT_NEAR(kf.value(l, 1, t1 + 0.2), -3.0, 1e-9);    // closed stays closed
    // Auto-blink alone on model 2 is an error naming the node, ignorable.
    Keyframes m2(model2());
    EXPECT_THROW(m2.setAutoBlink(o), hf::InvalidArgument);
    Keyframes m2i(model2(), KeyframeOptions{3.0, Interpolation::Linear, true});
    EXPECT_NO_THROW(m2i.setAutoBlink(o));
    EXPECT_TRUE(m2i.blinkTargets().empty());
}

TEST(KeyframeFile, ParsesTracksPresetsAndAutoBlink)
{
    const std::string text = file(R"(  "interpolation": "smooth",
  "tracks": [
    { "node": "mouth", "mode": 2, "interpolation": "linear", "keys": [[0, 0], {"time": 1, "value": 2}] },
    { "node": "eye_r", "feature": "eye-open", "keys": [[0, 0], [1, 1]] },
    { "node": "brow_r", "mode": 1, "keys": [[0, 0], [1, 1]] }
  ],
  "presets": [ { "preset": "brow-raise-left", "time": 2.0, "duration": 0.5, "amount": 2.0 } ],
  "auto-blink": { "seed": 9, "mean-interval": 3.0 })");
    Keyframes kf = parseKeyframes(text, "k.json", model1());
    EXPECT_TRUE(kf.warnings().empty());
    const int mouth = kf.find("mouth"), er = kf.find("eye_r"), br = kf.find("brow_r"), bl = kf.find("brow_l");
    EXPECT_NEAR(kf.value(mouth, 2, 0.25), 0.5, 1e-12);                 // per-track linear
    EXPECT_NEAR(kf.value(br, 1, 0.25), 0.15625, 1e-12);                 // file default smooth
    EXPECT_NEAR(kf.value(er, 0, 1.0), -1.0, 1e-12);                     // feature keys: +1 = more open, sign −1
    EXPECT_NEAR(kf.value(bl, 0, 2.24 + 0.25), -2.0, 1e-12);
    EXPECT_TRUE(kf.autoBlink().enabled);
    EXPECT_EQ(kf.autoBlink().seed, 9u);
    EXPECT_DOUBLE_EQ(kf.autoBlink().meanInterval, 3.0);
    EXPECT_NEAR(kf.lastKeyTime(), 2.0 + 0.24 + 0.5 + 0.4, 1e-12);
}

struct BadFile {
    const char* label;
    std::string text;
    std::string where;   // expected "k.json:LINE"
    std::string words;   // expected in the message
};

class KeyframeFileErrors : public ::testing::TestWithParam<BadFile> {};

TEST_P(KeyframeFileErrors, NameTheLine)
{
    const BadFile& b = GetParam();
    const std::string msg = parseError(b.text);
    ASSERT_FALSE(msg.empty()) << b.label << " parsed";
    EXPECT_EQ(msg.rfind(b.where + ":", 0), 0u) << b.label << ": " << msg;
    EXPECT_NE(msg.find(b.words), std::string::npos) << b.label << ": " << msg;
}

INSTANTIATE_TEST_SUITE_P(All, KeyframeFileErrors, ::testing::Values(
    BadFile{"json", "{\n  \"format\": \"hierface-keyframes\",\n  \"version\": 1,\n  \"tracks\": [\n}\n", "k.json:5", "invalid JSON"},
    BadFile{"magic", "{\n  \"format\": \"something-else\",\n  \"version\": 1\n}\n", "k.json:2", "not a keyframe file"},
    BadFile{"version", "{\n  \"format\": \"hierface-keyframes\",\n  \"version\": 2\n}\n", "k.json:3", "version 2"},
    BadFile{"unknown field", file("  \"trakcs\": []"), "k.json:4", "unknown field \"trakcs\""},
    BadFile{"unknown node", file("  \"tracks\": [\n    { \"node\": \"nose\", \"mode\": 0,\n      \"keys\": [[0, 1]] }\n  ]"),
            "k.json:5", "\"nose\""},
    BadFile{"unknown mode", file("  \"tracks\": [\n    { \"node\": \"mouth\",\n      \"mode\": 4, \"keys\": [[0, 1]] }\n  ]"),
            "k.json:6", "modes 0..3, not 4"},
    BadFile{"unsorted", file("  \"tracks\": [ { \"node\": \"mouth\", \"mode\": 0, \"keys\": [\n    [0, 0],\n    [2, 1],\n    [1, 0]\n  ] } ]"),
            "k.json:7", "tracks[0].keys[2]: key time 1"},
    BadFile{"type", file("  \"tracks\": [ { \"node\": \"mouth\", \"mode\": 0, \"keys\": [\n    [\"soon\", 0]\n  ] } ]"),
            "k.json:5", "expected a number"},
    BadFile{"key size", file("  \"tracks\": [ { \"node\": \"mouth\", \"mode\": 0, \"keys\": [\n    [0, 1, 2]\n  ] } ]"),
            "k.json:5", "[time, value]"},
    BadFile{"duplicate track", file("  \"tracks\": [\n    { \"node\": \"mouth\", \"mode\": 0, \"keys\": [[0, 1]] },\n    { \"node\": \"mouth\", \"mode\": 0, \"keys\": [[1, 1]] }\n  ]"),
            "k.json:6", "second track"},
    BadFile{"mode and feature", file("  \"tracks\": [\n    { \"node\": \"eye_l\", \"mode\": 0, \"feature\": \"eye-open\", \"keys\": [[0, 1]] }\n  ]"),
            "k.json:5", "exactly one of"},
    BadFile{"unknown preset", file("  \"presets\": [\n    { \"preset\": \"sneeze\", \"time\": 1 }\n  ]"),
            "k.json:5", "Unknown preset \"sneeze\""},
    BadFile{"preset amount", file("  \"presets\": [\n    { \"preset\": \"brow-raise\", \"time\": 1,\n      \"amount\": -2 }\n  ]"),
            "k.json:6", "amount must be > 0"},
    BadFile{"overlap", file("  \"presets\": [\n    { \"preset\": \"blink\", \"time\": 1 },\n    { \"preset\": \"wink-left\", \"time\": 1.2 }\n  ]"),
            "k.json:6", "overlaps the preset at 1..1.4 s (k.json:5: presets[0])"},
    BadFile{"key in preset", file("  \"tracks\": [ { \"node\": \"eye_l\", \"mode\": 1, \"keys\": [\n    [1.1, 0]\n  ] } ],\n  \"presets\": [\n    { \"preset\": \"blink\", \"time\": 1 }\n  ]"),
            "k.json:8", "contains the key at 1.1 s (k.json:5"},
    BadFile{"auto-blink option", file("  \"auto-blink\": {\n    \"min-interval\": 0.2\n  }"),
            "k.json:4", "min-interval"},
    BadFile{"interpolation", file("  \"interpolation\": \"cubic\""), "k.json:4", "Unknown interpolation \"cubic\""},
    BadFile{"unknown feature", file("  \"tracks\": [\n    { \"node\": \"mouth\",\n      \"feature\": \"smile\", \"keys\": [[0, 1]] }\n  ]"),
            "k.json:6", "unknown feature \"smile\""},
    BadFile{"feature without meaning", file("  \"tracks\": [\n    { \"node\": \"face\", \"feature\": \"eye-open\", \"keys\": [[0, 1]] }\n  ]"),
            "k.json:5", "has no eye-open mode meaning"},
    // Brackets and escaped quotes inside strings must not shift the line map.
    BadFile{"negative time", file("  \"description\": \"tricky [ { \\\" } ] \\\\\",\n  \"presets\": [\n    { \"preset\": \"blink\", \"time\": -1 }\n  ]"),
            "k.json:6: presets[0]", "time must be a non-negative"}));

TEST(KeyframeFile, MissingNodeOnModel2NamesItOrIsIgnored)
{
    const std::string text = file("  \"presets\": [\n    { \"preset\": \"wink-right\", \"time\": 1 }\n  ]");
    const std::string msg = parseError(text, model2());
    EXPECT_EQ(msg.rfind("k.json:5: presets[0]: ", 0), 0u) << msg;
    EXPECT_NE(msg.find("\"eye_r\""), std::string::npos) << msg;
    EXPECT_EQ(parseError(text, model2(), KeyframeOptions{3.0, Interpolation::Linear, true}), "");
    Keyframes kf = parseKeyframes(file("  \"ignore-missing-nodes\": true,\n  \"presets\": [\n    { \"preset\": \"blink\", \"time\": 1 }\n  ]"),
                                  "k.json", model2());
    ASSERT_EQ(kf.warnings().size(), 2u);
    EXPECT_EQ(kf.warnings()[0].rfind("k.json:6: presets[0]: ", 0), 0u) << kf.warnings()[0];
}

TEST(KeyframeFile, ClampsWithAWarningNamingTheLine)
{
    Keyframes kf = parseKeyframes(file("  \"tracks\": [ { \"node\": \"mouth\", \"mode\": 0, \"keys\": [\n    [0, 0],\n    [1, -7.5]\n  ] } ]"),
                                  "k.json", model1());
    ASSERT_EQ(kf.warnings().size(), 1u);
    EXPECT_EQ(kf.warnings()[0].rfind("k.json:6: tracks[0].keys[1]: ", 0), 0u) << kf.warnings()[0];
    EXPECT_DOUBLE_EQ(kf.value(kf.find("mouth"), 0, 1.0), -3.0);
    // A file may widen the limit (the thesis's exaggerated brow reached 4.7 s.d.).
    Keyframes wide = parseKeyframes(file("  \"limit\": 5,\n  \"tracks\": [ { \"node\": \"mouth\", \"mode\": 0, \"keys\": [[0, -4.5]] } ]"),
                                    "k.json", model1());
    EXPECT_TRUE(wide.warnings().empty());
    EXPECT_DOUBLE_EQ(wide.value(wide.find("mouth"), 0, 0.0), -4.5);
}

TEST(KeyframeFile, UnreadableFileIsAnIoError)
{
    EXPECT_THROW(loadKeyframes("/nonexistent/keys.json", model1()), hf::IoError);
}

TEST(KeyframeFile, ShippedExamplesLoadCleanly)
{
    const char* root = std::getenv("HIERFACE_SOURCE_ROOT");
    if (!root) GTEST_SKIP() << "HIERFACE_SOURCE_ROOT not set (run through meson test)";
    const std::string dir = std::string(root) + "/data/keyframes/";
    Keyframes blink = loadKeyframes(dir + "blink.json", model1());
    EXPECT_TRUE(blink.warnings().empty());
    const int l = blink.find("eye_l"), r = blink.find("eye_r");
    EXPECT_NEAR(blink.value(l, 1, 0.16), -3.0, 1e-9);  // blink closed at 0.04 + 0.12
    EXPECT_NEAR(blink.value(r, 0, 0.16), 3.0, 1e-9);
    EXPECT_NEAR(blink.value(l, 1, 1.08), -3.0, 1e-9);  // left wink
    EXPECT_NEAR(blink.value(r, 0, 1.08), 0.0, 1e-9);
    EXPECT_NEAR(blink.value(r, 0, 1.96), 3.0, 1e-9);   // right wink
    EXPECT_NEAR(blink.value(l, 1, 3.0), -3.0, 1e-9);   // held closed
    Keyframes expr = loadKeyframes(dir + "expressions.json", model1());
    EXPECT_TRUE(expr.warnings().empty());
    EXPECT_TRUE(expr.autoBlink().enabled);
    EXPECT_GT(expr.lastKeyTime(), 7.0);
    // On model 2 the expression file needs its eyes and brows.
    EXPECT_THROW(loadKeyframes(dir + "expressions.json", model2()), hf::FormatError);
}

}  // namespace

namespace {

TEST(KeyframePlayer, FramesNodesAndDuration)
{
    Keyframes kf(model1());
    kf.addPreset(PresetEvent{Preset::Blink, 1.0});
    kf.addKey("mouth", 0, 0.5, 1.0);
    KeyframePlayer player(std::move(kf));
    // Default output: animated nodes in model order.
    EXPECT_EQ(player.outputNames(), (std::vector<std::string>{"eye_l", "eye_r", "mouth"}));
    EXPECT_EQ(player.outputDims(), (std::vector<int>{3, 3, 4}));
    EXPECT_EQ(player.dims(), 10);
    // Last key 1.40 s + 1 s → 2.4 s → 120 frames at 50 Hz.
    EXPECT_EQ(player.frameCount(), 120);
    EXPECT_DOUBLE_EQ(player.frameTime(56), 1.12);
    EXPECT_EQ(player.frameAt(1.12), 56);
    EXPECT_EQ(player.frameAt(1.121), 57);
    std::vector<float> f(10);
    player.frame(56, f.data());
    EXPECT_NEAR(f[1], -3.0f * 1.5f, 1e-6);  // eye_l mode 1
    EXPECT_NEAR(f[3], 3.0f, 1e-6);          // eye_r mode 0
    EXPECT_NEAR(f[6], 5.0f, 1e-6);          // mouth mode 0 holds 1 s.d. × 5
    EXPECT_FLOAT_EQ(f[0], 0.0f);
    EXPECT_THROW(player.frame(120, f.data()), hf::InvalidArgument);
}

TEST(KeyframePlayer, ExplicitNodesAndUnboundedBlinking)
{
    Keyframes kf(model1());
    AutoBlinkOptions o;
    o.enabled = true;
    kf.setAutoBlink(o);
    KeyframePlayerOptions po;
    po.nodes = {"mouth", "eye_r"};
    KeyframePlayer p(std::move(kf), po);
    EXPECT_EQ(p.frameCount(), -1);  // only blinking: forever
    EXPECT_EQ(p.outputNames(), (std::vector<std::string>{"mouth", "eye_r"}));
    BlinkSchedule ref(o);
    const std::int64_t peak = p.frameAt(ref.start(0) + 0.12);
    std::vector<float> f(size_t(p.dims()));
    p.frame(peak, f.data());
    // Closure reaches 3 s.d. only at exactly start + onset; a frame lies within 20 ms of it.
    EXPECT_GT(f[4], 3.0f * (1.0f - 0.02f / 0.28f) - 1e-4f);  // eye_r mode 0, sign −1 → positive
    for (int k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(f[size_t(k)], 0.0f);

    Keyframes kf2(model1());
    kf2.addKey("mouth", 0, 0.0, 1.0);
    po.nodes = {"nose"};
    EXPECT_THROW(KeyframePlayer(kf2, po), hf::InvalidArgument);
    po.nodes = {"mouth", "mouth"};
    EXPECT_THROW(KeyframePlayer(kf2, po), hf::InvalidArgument);
    po.nodes.clear();
    po.duration = 0.5;
    EXPECT_EQ(KeyframePlayer(kf2, po).frameCount(), 25);
    EXPECT_THROW(KeyframePlayer(Keyframes(model1())), hf::InvalidArgument);  // nothing animated
}

}  // namespace
