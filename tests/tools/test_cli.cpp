// Tests of the `hierface` command line, run as a user would run it.
#include "hierface/core/corpus.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/io/model_file.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <sndfile.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace {

using Result = hf::test::ToolResult;

Result run(const std::string& args, const std::string& dir)
{
    return hf::test::runTool(args, dir);
}

// Writes a 16-bit WAV of a vowel-like harmonic signal with a syllable rhythm.
void writeWav(const std::string& path, int rate, int samples, double f0)
{
    SF_INFO info{};
    info.samplerate = rate;
    info.channels = 1;
    info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
    SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
    ASSERT_NE(f, nullptr) << sf_strerror(nullptr);
    std::vector<float> x(samples);
    for (int i = 0; i < samples; ++i) {
        const double t = double(i) / rate;
        const double env = 0.5 * (1 - std::cos(2 * M_PI * 4 * t));
        double s = 0;
        for (int h = 1; h <= 8; ++h) s += std::sin(2 * M_PI * f0 * h * t + h) / h;
        x[i] = static_cast<float>(0.2 * env * s);
    }
    sf_write_float(f, x.data(), samples);
    sf_close(f);
}

int countLines(const std::string& s)
{
    int n = 0;
    for (char c : s) n += c == '\n';
    return n;
}

}  // namespace

TEST(Cli, HelpListsCommandsAndEachCommandHasHelp)
{
    const auto dir = hf::test::scratchDir("cli_help");
    const auto r = run("--help", dir);
    EXPECT_EQ(r.status, 0);
    EXPECT_NE(r.out.find("features"), std::string::npos);
    const auto f = run("features --help", dir);
    EXPECT_EQ(f.status, 0);
    EXPECT_NE(f.out.find("usage: hierface features AUDIO"), std::string::npos);
    EXPECT_NE(f.out.find("--cmn MODE"), std::string::npos);
}

TEST(Cli, FeaturesGiveOneRowPerTwentyMilliseconds)
{
    const auto dir = hf::test::scratchDir("cli_features");
    const int samples = 16000 + 123;  // 1.0077 s → ⌈16123/320⌉ = 51 frames
    writeWav(dir + "/a.wav", 16000, samples, 120);
    const auto r = run("features " + dir + "/a.wav -o " + dir + "/a.csv", dir);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto csv = hf::readTextFile(dir + "/a.csv");
    EXPECT_EQ(csv.substr(0, csv.find('\n')), "time,c0,c1,c2,c3,c4,c5,c6,c7,c8,c9,c10,c11,c12");
    EXPECT_EQ(countLines(csv), 1 + 51);
    // Second row starts at 20 ms.
    const auto second = csv.find('\n', csv.find('\n') + 1) + 1;
    EXPECT_EQ(csv.substr(second, 5), "0.02,");

    // .npy output holds the same numbers in float32.
    const auto n = run("features " + dir + "/a.wav -o " + dir + "/a.npy --cmn none --deltas", dir);
    ASSERT_EQ(n.status, 0) << n.err;
    const auto npy = hf::readTextFile(dir + "/a.npy");
    ASSERT_GT(npy.size(), 10u);
    EXPECT_EQ(npy.substr(0, 6), "\x93NUMPY");
    EXPECT_NE(npy.find("'shape': (51, 26)"), std::string::npos);
    const size_t headerLen = 10 + (unsigned char)npy[8] + 256 * (unsigned char)npy[9];
    EXPECT_EQ(headerLen % 64, 0u);
    EXPECT_EQ(npy.size(), headerLen + 51u * 26u * 4u);
}

// --cvn beside --cmn: unit s.d. per coefficient; a mismatched pair is one sentence.
TEST(Cli, FeaturesWithVarianceNormalisation)
{
    const auto dir = hf::test::scratchDir("cli_cvn");
    writeWav(dir + "/a.wav", 16000, 32000, 150);
    const auto r = run("features " + dir + "/a.wav -o " + dir + "/a.csv --cvn utterance", dir);
    ASSERT_EQ(r.status, 0) << r.err;
    std::istringstream csv(hf::readTextFile(dir + "/a.csv"));
    std::string line;
    std::getline(csv, line);  // header
    std::vector<double> sum(14, 0.0), sumSq(14, 0.0);
    int rows = 0;
    while (std::getline(csv, line)) {
        std::istringstream cells(line);
        std::string cell;
        for (int c = 0; std::getline(cells, cell, ','); ++c) {
            const double v = std::stod(cell);
            sum[size_t(c)] += v;
            sumSq[size_t(c)] += v * v;
        }
        ++rows;
    }
    ASSERT_EQ(rows, 100);
    for (int c = 1; c < 14; ++c) {  // column 0 is the time
        const double mean = sum[size_t(c)] / rows, var = sumSq[size_t(c)] / rows - mean * mean;
        EXPECT_NEAR(var, 1.0, 1e-2) << "c" << c - 1;
    }
    const auto bad = run("features " + dir + "/a.wav --cvn running", dir);
    EXPECT_EQ(bad.status, 1);
    EXPECT_EQ(countLines(bad.err), 1) << bad.err;
    EXPECT_NE(bad.err.find("cmn=running"), std::string::npos) << bad.err;
}

TEST(Cli, FeaturesOfAResampledFileMatchTheDuration)
{
    const auto dir = hf::test::scratchDir("cli_resampled");
    writeWav(dir + "/b.wav", 22050, 22050 * 2, 200);  // 2 s at 22.05 kHz
    const auto r = run("features " + dir + "/b.wav", dir);
    ASSERT_EQ(r.status, 0) << r.err;
    // 2 s = 32000 samples at 16 kHz = 100 frames, ±1 for resampler edges.
    EXPECT_NEAR(countLines(r.out) - 1, 100, 1);
}

TEST(Cli, BadInputGivesOneSentenceAndNonZeroExit)
{
    const auto dir = hf::test::scratchDir("cli_bad");
    const auto missing = run("features " + dir + "/nope.wav", dir);
    EXPECT_EQ(missing.status, 1);
    EXPECT_EQ(countLines(missing.err), 1) << missing.err;
    EXPECT_NE(missing.err.find("nope.wav"), std::string::npos) << missing.err;

    hf::writeTextAtomically(dir + "/text.wav", "not audio at all\n");
    const auto notAudio = run("features " + dir + "/text.wav", dir);
    EXPECT_EQ(notAudio.status, 1);
    EXPECT_EQ(countLines(notAudio.err), 1) << notAudio.err;
    EXPECT_NE(notAudio.err.find("text.wav"), std::string::npos) << notAudio.err;

    const auto usage = run("features", dir);
    EXPECT_EQ(usage.status, 2);
    const auto unknown = run("features x.wav --colour red", dir);
    EXPECT_EQ(unknown.status, 2);
    EXPECT_NE(unknown.err.find("--colour"), std::string::npos);
    const auto badModel = run("features x.wav --model " + dir + "/text.wav", dir);
    EXPECT_EQ(badModel.status, 1);
    EXPECT_NE(badModel.err.find("not a hierface model"), std::string::npos) << badModel.err;
}

TEST(Cli, SpeechModelIsFittedAndApplied)
{
    const auto dir = hf::test::scratchDir("cli_speech");
    writeWav(dir + "/a.wav", 16000, 32000, 110);
    writeWav(dir + "/b.wav", 16000, 40000, 170);
    const auto fit = run("speech " + dir + "/a.wav " + dir + "/b.wav -o " + dir + "/m.hface", dir);
    ASSERT_EQ(fit.status, 0) << fit.err;
    hf::io::ModelReader model(dir + "/m.hface");
    ASSERT_TRUE(model.has("/speech/basis"));
    const auto basis = model.readMatrix("/speech/basis");
    EXPECT_EQ(basis.rows(), 13);
    const int k = static_cast<int>(basis.cols());
    EXPECT_GE(k, 1);
    EXPECT_LE(k, 13);

    const auto feat = run("features " + dir + "/a.wav --model " + dir + "/m.hface", dir);
    ASSERT_EQ(feat.status, 0) << feat.err;
    const auto header = feat.out.substr(0, feat.out.find('\n'));
    EXPECT_EQ(std::count(header.begin(), header.end(), ','), k);
    EXPECT_EQ(header.substr(0, 8), "time,b0,");
    EXPECT_EQ(countLines(feat.out) - 1, 100);

    // Updating keeps the model id.
    const auto id = model.modelId();
    const auto again = run("speech " + dir + "/b.wav -o " + dir + "/m.hface --energy 0.9", dir);
    ASSERT_EQ(again.status, 0) << again.err;
    EXPECT_NE(again.out.find("updated"), std::string::npos);
    EXPECT_EQ(hf::io::ModelReader(dir + "/m.hface").modelId(), id);

    // By default the variance is normalised like the mean (--cvn auto).
    EXPECT_NE(fit.out.find("cmn=utterance cvn=utterance"), std::string::npos) << fit.out;
    EXPECT_EQ(model.stringAttribute("/speech", "cvn"), "utterance");

    // --cvn is stored, and the model's features are computed with it.
    const auto cvn = run("speech " + dir + "/a.wav " + dir + "/b.wav -o " + dir + "/v.hface --cmn running --cvn running "
                         "--cmn-window 60 --standardise", dir);
    ASSERT_EQ(cvn.status, 0) << cvn.err;
    EXPECT_NE(cvn.out.find("cmn=running cvn=running"), std::string::npos) << cvn.out;
    hf::io::ModelReader v(dir + "/v.hface");
    EXPECT_EQ(v.stringAttribute("/speech", "cvn"), "running");
    EXPECT_EQ(v.intAttribute("/speech", "cmnWindowFrames"), 60);
    const auto bad = run("speech " + dir + "/a.wav -o " + dir + "/w.hface --cvn utterance --cmn none", dir);
    EXPECT_EQ(bad.status, 1);
    EXPECT_EQ(countLines(bad.err), 1) << bad.err;
}

TEST(Cli, GridClipGivesCeilSamplesOver320Frames)
{
    HF_REQUIRE_GRID();
    const auto dir = hf::test::scratchDir("cli_grid");
    const auto clips = hf::findClips(hf::test::gridDir() + "/video");
    const auto r = run("features " + clips.front().videoPath + " -o " + dir + "/g.csv", dir);
    ASSERT_EQ(r.status, 0) << r.err;
    const int frames = countLines(hf::readTextFile(dir + "/g.csv")) - 1;
    const auto samples = hf::gst::readAudio(clips.front().videoPath, 16000);
    EXPECT_EQ(frames, static_cast<int>((samples.size() + 319) / 320));
    // GRID clips are 3.0 s (a few 2.96 s): 150 frames (148 for 2.96 s).
    EXPECT_GE(frames, 148);
    EXPECT_LE(frames, 150);
    EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
}
