// Twins of the launch lines in pipelines/*.sh, run to EOS under a timeout
// (as gst-plugins-good's pipelines/simple-launch-lines.c), on a synthetic
// clip made on the fly and, when present, on GRID.
#include "hierface/gst/media_reader.hpp"
#include "launch_runner.hpp"
#include "test_support.hpp"

#include <gst/gst.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

using hf::test::runCounting;

class GstEnv : public ::testing::Environment {
public:
    void SetUp() override { hf::gst::ensureInit(); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new GstEnv);

// The launch line of pipelines/features.sh with its sink named "out".
std::string featuresLine(const std::string& clip, const std::string& mfccProps = "")
{
    return "clipsrc location=" + clip +
           " ! audioconvert ! audioresample ! audio/x-raw,rate=16000,channels=1,format=F32LE ! mfcc " + mfccProps +
           " ! fakesink name=out";
}

std::string syntheticClip()
{
    static const std::string path = [] {
        const std::string p = hf::test::scratchDir("launch-lines") + "/synthetic.mpg";
        const std::string make =
            "videotestsrc num-buffers=50 ! video/x-raw,format=I420,width=160,height=120,framerate=25/1 ! "
            "mpeg2enc ! queue ! mplex name=m ! filesink name=out location=" + p +
            " audiotestsrc num-buffers=20 samplesperbuffer=4410 ! audio/x-raw,rate=44100,channels=1 ! avenc_mp2 ! "
            "mpegaudioparse ! queue ! m.";
        EXPECT_GT(runCounting(make), 0);
        return p;
    }();
    return path;
}

long expectedFrames(const std::string& clip)
{
    return long(std::ceil(double(hf::gst::readAudio(clip, 16000).size()) / 320.0));
}

TEST(FeaturesLine, SyntheticClipEveryRun)
{
    const std::string clip = syntheticClip();
    const long want = expectedFrames(clip);
    EXPECT_EQ(want, 101);  // 77 MP2 frames of 1152 samples at 44.1 kHz → 32183 samples at 16 kHz
    // Leaves clipsrc's video pad unlinked: must never stall (it did one run
    // in three with plain decodebin).
    for (int run = 0; run < 5; ++run) EXPECT_EQ(runCounting(featuresLine(clip, "cmn=none")), want) << "run " << run;
    EXPECT_EQ(runCounting(featuresLine(clip)), want);  // cmn=utterance holds until EOS
    EXPECT_EQ(runCounting(featuresLine(clip, "cmn=running deltas=true")), want);
}

TEST(FeaturesLine, Grid)
{
    HF_REQUIRE_GRID();
    const std::string clip = hf::test::gridDir() + "/video/bbaf2n.mpg";
    HF_REQUIRE_FILE(clip);
    EXPECT_EQ(runCounting(featuresLine(clip, "cmn=none")), 149);  // ⌈47647 / 320⌉
}

TEST(FeaturesScript, WritesOneFrameOf13FloatsPer20ms)
{
    HF_REQUIRE_PROGRAM("gst-launch-1.0");
    const char* root = std::getenv("HIERFACE_SOURCE_ROOT");
    ASSERT_NE(root, nullptr);
    const std::string clip = syntheticClip();
    const std::string out = hf::test::scratchDir("features-script") + "/features.f32";
    const std::string cmd = std::string(root) + "/pipelines/features.sh " + clip + " " + out + " cmn=none";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    EXPECT_EQ(std::filesystem::file_size(out), size_t(expectedFrames(clip)) * 13 * sizeof(float));
}

}  // namespace

namespace {

// A .npy file of float32 (version 1.0), as hierface features writes it.
std::vector<float> readNpy(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.size() < 10 || bytes.compare(0, 6, "\x93NUMPY") != 0) return {};
    const size_t header = 10 + (unsigned char)bytes[8] + 256u * (unsigned char)bytes[9];
    std::vector<float> v((bytes.size() - header) / sizeof(float));
    std::memcpy(v.data(), bytes.data() + header, v.size() * sizeof(float));
    return v;
}

std::vector<float> readF32(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::vector<float> v(bytes.size() / sizeof(float));
    std::memcpy(v.data(), bytes.data(), v.size() * sizeof(float));
    return v;
}

}  // namespace

// One resampler on every feature path: a WAV at 22.05 kHz gives the same
// features through `hierface features` (the file path) as through the mfcc
// element behind audioresample (pipelines/features.sh, the path of training
// clips and live input).
TEST(FeaturesScript, AResampledWavGivesTheFeaturesOfTheCommandLine)
{
    HF_REQUIRE_PROGRAM("gst-launch-1.0");
    const char* root = std::getenv("HIERFACE_SOURCE_ROOT");
    ASSERT_NE(root, nullptr);
    const std::string dir = hf::test::scratchDir("features-resampled");
    const std::string wav = dir + "/speech-22k.wav";
    const std::string make = "gst-launch-1.0 -q filesrc location=" + hf::test::testDataDir() +
                             "/mfcc/lj001-0001_1.0-2.5s_16k.wav ! wavparse ! audioconvert ! audioresample ! "
                             "audio/x-raw,rate=22050,format=S16LE ! wavenc ! filesink location=" + wav;
    ASSERT_EQ(std::system(make.c_str()), 0) << make;
    const std::string element = dir + "/element.f32", tool = dir + "/tool.npy";
    const std::string script = std::string(root) + "/pipelines/features.sh " + wav + " " + element + " cmn=none cvn=none";
    ASSERT_EQ(std::system(script.c_str()), 0) << script;
    const auto r = hf::test::runTool("features " + wav + " --cmn none --cvn none -o " + tool, dir);
    ASSERT_EQ(r.status, 0) << r.err;
    const std::vector<float> a = readF32(element), b = readNpy(tool);
    ASSERT_GT(a.size(), 13u * 50);
    ASSERT_EQ(a.size(), b.size());
    float worst = 0.0f;
    for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::fabs(a[i] - b[i]));
    std::printf("resampled WAV: %zu frames, largest difference %.3g\n", a.size() / 13, double(worst));
    EXPECT_LE(worst, 1e-5f);
}
