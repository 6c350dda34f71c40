// What the binaries load at start-up (docs/architecture.md, "What each
// binary links"): neither the plugin, libhierface nor the command line may
// link OpenCV's imgcodecs (on Debian it drags in GDAL and ~100 libraries) or
// load libhdf5 before a model is opened, and the command line must not start
// GStreamer for --help or for audio files libsndfile reads.
#include "hierface/audio/audio_file.hpp"
#include "hierface/gst/media_reader.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {

namespace fsys = std::filesystem;

std::string buildRoot()
{
    const char* b = std::getenv("HIERFACE_BUILD_ROOT");
    return b ? b : ".";
}

// Output of a shell command (stdout and stderr); fails the test when it
// cannot run or exits non-zero.
std::string commandOutput(const std::string& cmd)
{
    std::string out;
    FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
    if (!p) {
        ADD_FAILURE() << "cannot run " << cmd;
        return out;
    }
    std::array<char, 4096> buf;
    size_t n;
    while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
    const int status = ::pclose(p);
    EXPECT_EQ(status, 0) << cmd << ":\n" << out;
    return out;
}

// Every shared library `binary` loads, transitively (ldd resolves the tree).
std::string loadedLibraries(const std::string& binary)
{
    return commandOutput("ldd '" + binary + "'");
}

// 1.5 s of 16 kHz mono 16-bit speech, checked in (tests/data/mfcc/README.md).
std::string speechWav()
{
    return hf::test::testDataDir() + "/mfcc/lj001-0001_1.0-2.5s_16k.wav";
}

// Points GStreamer's registry at a file of its own: gst_init() creates it,
// so its absence after a run proves GStreamer was never initialised.
class FreshRegistry {
public:
    explicit FreshRegistry(const std::string& path) : path_(path)
    {
        const char* old = std::getenv("GST_REGISTRY_1_0");
        hadOld_ = old != nullptr;
        if (old) old_ = old;
        ::setenv("GST_REGISTRY_1_0", path.c_str(), 1);
    }
    ~FreshRegistry()
    {
        if (hadOld_)
            ::setenv("GST_REGISTRY_1_0", old_.c_str(), 1);
        else
            ::unsetenv("GST_REGISTRY_1_0");
    }
    bool created() const { return fsys::exists(path_); }

private:
    std::string path_, old_;
    bool hadOld_ = false;
};

}  // namespace

TEST(Linking, NoBinaryLinksImageCodecsOrGdal)
{
    const std::vector<std::string> binaries = {buildRoot() + "/plugins/libgsthierface.so",
                                               buildRoot() + "/libhierface.so", buildRoot() + "/tools/hierface"};
    // OpenCV modules lib/ does not use; imgcodecs is the one that brings GDAL.
    const std::vector<std::string> forbidden = {"libopencv_imgcodecs", "libgdal", "libopencv_videoio",
                                                "libopencv_highgui", "libopencv_dnn"};
    for (const auto& bin : binaries) {
        ASSERT_TRUE(fsys::exists(bin)) << bin;
        const std::string libs = loadedLibraries(bin);
        // The listing is real: what the code does use is there, resolved.
        EXPECT_NE(libs.find("libopencv_core"), std::string::npos) << bin << ":\n" << libs;
        EXPECT_NE(libs.find("libopencv_imgproc"), std::string::npos) << bin << ":\n" << libs;
        EXPECT_EQ(libs.find("not found"), std::string::npos) << bin << ":\n" << libs;
        for (const auto& lib : forbidden) EXPECT_EQ(libs.find(lib), std::string::npos) << bin << " loads " << lib;
    }
}

TEST(Linking, Hdf5IsLoadedOnlyWithTheModelBackEnd)
{
    // libhdf5 and its ~35 libraries (libcurl, GnuTLS, Kerberos...) come with
    // lib/io's back-end module, loaded when a model is opened, not at start.
    for (const auto& bin : {buildRoot() + "/plugins/libgsthierface.so", buildRoot() + "/libhierface.so",
                            buildRoot() + "/tools/hierface"})
        EXPECT_EQ(loadedLibraries(bin).find("libhdf5"), std::string::npos) << bin << " loads libhdf5 at start-up";
    const std::string module = buildRoot() + "/libhierface-hdf5.so";
    ASSERT_TRUE(fsys::exists(module)) << module;
    EXPECT_NE(loadedLibraries(module).find("libhdf5"), std::string::npos);
}

TEST(Linking, HelpAndAudioFilesDoNotStartGStreamer)
{
    const auto dir = hf::test::scratchDir("linking_no_gst");
    {
        FreshRegistry registry(dir + "/help-registry.bin");
        const auto help = hf::test::runTool("--help", dir);
        EXPECT_EQ(help.status, 0) << help.err;
        EXPECT_FALSE(registry.created()) << "hierface --help initialised GStreamer";
    }
    {
        FreshRegistry registry(dir + "/wav-registry.bin");
        const auto wav = hf::test::runTool("features " + speechWav() + " -o " + dir + "/a.csv", dir);
        EXPECT_EQ(wav.status, 0) << wav.err;
        EXPECT_TRUE(fsys::exists(dir + "/a.csv"));
        EXPECT_FALSE(registry.created()) << "hierface features a.wav initialised GStreamer";
    }
}

TEST(Linking, ContainersLibsndfileCannotReadStillGoThroughGStreamer)
{
    // The control for the test above: Matroska is no libsndfile format, so
    // this input needs the media reader, which creates the registry.
    const auto dir = hf::test::scratchDir("linking_gst");
    const std::string mka = dir + "/a.mka";
    commandOutput("GST_REGISTRY_1_0='" + dir + "/maker-registry.bin' gst-launch-1.0 -q audiotestsrc num-buffers=40 "
                  "! audioconvert ! vorbisenc ! matroskamux ! filesink location='" + mka + "'");
    FreshRegistry registry(dir + "/mka-registry.bin");
    const auto r = hf::test::runTool("features " + mka + " -o " + dir + "/a.csv", dir);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(registry.created());
    // 40 buffers of 1024 samples at 44.1 kHz = 0.93 s = 47 frames of 20 ms.
    const std::string csv = commandOutput("wc -l < '" + dir + "/a.csv'");
    EXPECT_NEAR(std::atoi(csv.c_str()) - 1, 47, 1);
}

TEST(Linking, WavReadByLibsndfileMatchesTheMediaReader)
{
    // The command line now reads WAV files through libsndfile instead of
    // GStreamer: for a file at the analysis rate both give the same samples
    // (int16 / 32768), so features are unchanged by the switch.
    const std::vector<float> direct = hf::audio::readAudioFile(speechWav(), 16000);
    const std::vector<float> viaGst = hf::gst::readAudio(speechWav(), 16000);
    ASSERT_EQ(direct.size(), 24000u);
    ASSERT_EQ(viaGst.size(), direct.size());
    float worst = 0.0f;
    for (size_t i = 0; i < direct.size(); ++i) worst = std::max(worst, std::fabs(direct[i] - viaGst[i]));
    EXPECT_LE(worst, 1e-6f);
}
