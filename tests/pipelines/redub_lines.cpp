// Re-dubbing pipelines run to the end: pipelines/redub.sh (its gst-launch
// line), the script's line in-process with 24 s of speech onto a 3 s background
// under a timeout (holding the whole utterance must not deadlock the tee,
// bgcompose and mp4mux), `hierface redub` with the same long speech, and
// pipelines/batch-redub.sh with a bad row. The model is a small model 2 of
// a synthetic speaker (hierface synthetic, build, synth).
#include "hierface/gst/media_reader.hpp"
#include "launch_runner.hpp"
#include "test_support.hpp"

#include <gst/gst.h>
#include <gtest/gtest.h>
#include <sndfile.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace fsys = std::filesystem;

namespace {

class GstEnv : public ::testing::Environment {
public:
    void SetUp() override { hf::gst::ensureInit(); }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new GstEnv);

struct Fixture {
    hf::test::ToolModel m;
    std::string dir, model, error, longSpeech;
    std::vector<std::string> clips;
    std::string truth(const std::string& clip) const { return hf::test::toolModelTruth(m, clip); }
};

constexpr double kLongSpeechSeconds = 24.0;

const Fixture& fixture()
{
    static const Fixture f = [] {
        Fixture r;
        r.m = hf::test::buildSynthToolModel("redub-lines", "model2");
        r.dir = r.m.dir;
        r.error = r.m.error;
        if (!r.error.empty()) return r;
        r.model = r.m.path;
        r.clips = hf::test::toolModelClips(r.m);
        // 24 s of speech: the clips' audio again and again, as a WAV.
        std::vector<float> s;
        for (size_t k = 0; s.size() < size_t(kLongSpeechSeconds * 16000); ++k) {
            const auto a = hf::gst::readAudio(r.clips[k % r.clips.size()], 16000);
            s.insert(s.end(), a.begin(), a.end());
        }
        s.resize(size_t(kLongSpeechSeconds * 16000));
        r.longSpeech = r.dir + "/long.wav";
        SF_INFO info = {};
        info.samplerate = 16000;
        info.channels = 1;
        info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
        SNDFILE* w = sf_open(r.longSpeech.c_str(), SFM_WRITE, &info);
        if (!w) {
            r.error = "cannot write " + r.longSpeech;
            return r;
        }
        sf_writef_float(w, s.data(), sf_count_t(s.size()));
        sf_close(w);
        return r;
    }();
    return f;
}

#define REQUIRE_FIXTURE() ASSERT_TRUE(fixture().error.empty()) << fixture().error

std::string sourceRoot()
{
    const char* root = std::getenv("HIERFACE_SOURCE_ROOT");
    return root ? root : ".";
}

std::string buildRoot()
{
    const char* root = std::getenv("HIERFACE_BUILD_ROOT");
    return root ? root : "build";
}

long videoFrames(const std::string& path)
{
    hf::gst::VideoReader r(path);
    cv::Mat f;
    double pts;
    long n = 0;
    while (r.next(f, pts)) ++n;
    return n;
}

int shell(const std::string& cmd) { return std::system(cmd.c_str()); }

}  // namespace

TEST(RedubLine, ScriptWritesTheBackgroundLengthWithTheSpeech)
{
    REQUIRE_FIXTURE();
    if (shell("command -v gst-launch-1.0 >/dev/null 2>&1") != 0) GTEST_SKIP() << "gst-launch-1.0 missing";
    const Fixture& f = fixture();
    const std::string dir = hf::test::scratchDir("redub-script"), out = dir + "/out.mp4";
    const std::string cmd = "HIERFACE=" + buildRoot() + "/tools/hierface LANDMARKS=" + f.truth(f.clips[1]) + " sh " +
                            sourceRoot() + "/pipelines/redub.sh " + f.model + " " + f.clips[0] + " " + f.clips[1] + " " +
                            out + " 2>" + dir + "/err.txt";
    ASSERT_EQ(shell(cmd), 0) << cmd;
    ASSERT_TRUE(fsys::exists(out));
    EXPECT_TRUE(hf::gst::probeClip(out).hasAudio);
    EXPECT_NEAR(double(videoFrames(out)), double(videoFrames(f.clips[1])), 2.0);
}

TEST(RedubLine, LongSpeechOntoAShortBackgroundReachesEos)
{
    REQUIRE_FIXTURE();
    const Fixture& f = fixture();
    const std::string unbounded = "queue max-size-buffers=0 max-size-bytes=0 max-size-time=0";
    const std::string out = hf::test::scratchDir("redub-long-line") + "/out.mp4";
    const std::string line =
        "clipsrc location=" + f.longSpeech + " name=s s.audio ! audioconvert ! audio/x-raw,channels=1 ! tee name=t "
        "t. ! " + unbounded + " ! audioresample ! mfcc model=" + f.model + " ! hmcmsynth model=" + f.model +
        " ! hierrecon model=" + f.model + " ! c.face "
        "t. ! " + unbounded + " ! audioconvert ! audioresample ! avenc_aac ! aacparse ! mux. "
        "clipsrc location=" + f.clips[0] + " name=b b.video ! videoconvert ! landmarktrack landmark-file=" +
        f.truth(f.clips[0]) + " ! c.background "
        "bgcompose name=c face-eos=stop ! videoconvert ! video/x-raw,format=I420 ! "
        "x264enc pass=quant quantizer=18 speed-preset=faster ! "
        "h264parse ! mux. mp4mux name=mux ! filesink name=out location=" + out;
    EXPECT_GT(hf::test::runCounting(line, 300), 0) << "EOS within 300 s";
    // The file holds 3 s of picture and 24 s of sound; clipsrc does not find
    // the video stream of such a file (a known limitation, docs/tutorial.md),
    // so only its size is checked here.
    EXPECT_GT(fsys::file_size(out), 100000u);
}

TEST(RedubLine, ToolHoldsAShortBackgroundThroughLongSpeech)
{
    REQUIRE_FIXTURE();
    const Fixture& f = fixture();
    const std::string dir = hf::test::scratchDir("redub-long-tool"), out = dir + "/out.mp4";
    const auto r = hf::test::runTool("redub --model " + f.model + " --audio " + f.longSpeech + " --background " +
                                         f.clips[0] + " --landmarks " + f.truth(f.clips[0]) + " -o " + out,
                                     dir);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NEAR(double(videoFrames(out)), kLongSpeechSeconds * 25, 1.0);
    EXPECT_NEAR(double(hf::gst::readAudio(out, 16000).size()) / 16000, kLongSpeechSeconds, 0.1);  // AAC frames: 64 ms
}

TEST(RedubLine, BatchScriptDoesTheGoodRowsAndFailsForTheBadOne)
{
    REQUIRE_FIXTURE();
    if (shell("command -v parallel >/dev/null 2>&1") != 0) {
        if (hf::test::underCi()) FAIL() << "GNU parallel is missing (scripts/install-deps.sh installs it)";
        GTEST_SKIP() << "GNU parallel missing";
    }
    const Fixture& f = fixture();
    const std::string dir = hf::test::scratchDir("redub-batch");
    {
        std::ofstream p(dir + "/pairs.txt");
        p << "# speech background output\n"
          << f.clips[0] << " " << f.clips[1] << " " << dir << "/a.mp4\n\n"
          << dir << "/missing.wav " << f.clips[2] << " " << dir << "/b.mp4\n"
          << f.clips[2] << " " << f.clips[0] << " " << dir << "/c.mp4\n";
    }
    const std::string cmd = "MODEL=" + f.model + " HIERFACE=" + buildRoot() + "/tools/hierface sh " + sourceRoot() +
                            "/pipelines/batch-redub.sh " + dir + "/pairs.txt -j 2 >" + dir + "/out.txt 2>" + dir +
                            "/err.txt";
    const int status = shell(cmd);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 1) << "one job failed";
    EXPECT_TRUE(fsys::exists(dir + "/a.mp4"));
    EXPECT_TRUE(fsys::exists(dir + "/c.mp4"));
    EXPECT_FALSE(fsys::exists(dir + "/b.mp4"));
    std::ifstream e(dir + "/err.txt");
    const std::string err((std::istreambuf_iterator<char>(e)), {});
    EXPECT_NE(err.find("missing.wav"), std::string::npos) << err;
}
