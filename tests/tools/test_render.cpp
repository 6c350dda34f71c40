// `hierface resynth` and `hierface render` run as a user would, on models
// built from a small synthetic corpus with exact landmarks: the resynthesised
// MP4 keeps the clip's frames and audio and its face is far closer to the
// original than the model's mean face; a rendered blink closes the eyes (the
// upper face changes, then returns); bad input fails with one sentence and
// leaves no file behind.
#include "hierface/gst/media_reader.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace fsys = std::filesystem;

namespace {

using hf::test::runTool;

double field(const std::string& json, const std::string& name)
{
    std::smatch m;
    if (!std::regex_search(json, m, std::regex("\"" + name + "\":(-?[0-9.]+)"))) return std::nan("");
    return std::stod(m[1]);
}

std::string readFile(const std::string& path)
{
    std::ifstream in(path);
    return {std::istreambuf_iterator<char>(in), {}};
}

std::vector<cv::Mat> readFrames(const std::string& path)
{
    hf::gst::VideoReader r(path);
    std::vector<cv::Mat> out;
    cv::Mat f;
    double pts;
    while (r.next(f, pts)) out.push_back(f.clone());
    return out;
}

double psnr(const cv::Mat& a, const cv::Mat& b)
{
    const double mse = cv::norm(a, b, cv::NORM_L2SQR) / static_cast<double>(a.total() * a.channels());
    return mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99.0;
}

class RenderTool : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        dir_ = hf::test::scratchDir("tool-render");
        auto r = runTool("synthetic " + dir_ + "/corpus --clips 3 --seed 5", dir_);
        ASSERT_EQ(r.status, 0) << r.err;
        for (const auto& e : fsys::directory_iterator(dir_ + "/corpus/video"))
            if (e.path().extension() == ".mpg") ids_.push_back(e.path().stem().string());
        std::sort(ids_.begin(), ids_.end());
        ASSERT_EQ(ids_.size(), 3u);
        r = runTool("build " + dir_ + "/corpus --no-synth --landmarks " + dir_ + "/corpus/truth -o " + dir_ + "/m2.hface", dir_);
        ASSERT_EQ(r.status, 0) << r.err;
        r = runTool("build " + dir_ + "/corpus --no-synth --landmarks " + dir_ + "/corpus/truth --layout model1 -o " + dir_ + "/m1.hface",
                    dir_);
        ASSERT_EQ(r.status, 0) << r.err;
        std::ofstream(dir_ + "/blink.json")
            << "{\"format\": \"hierface-keyframes\", \"version\": 1,\n"
               " \"presets\": [{\"preset\": \"blink\", \"time\": 0.4, \"onset\": 0.12, \"offset\": 0.28}]}\n";
    }
    static std::string video(int i) { return dir_ + "/corpus/video/" + ids_[i] + ".mpg"; }
    static std::string dir_;
    static std::vector<std::string> ids_;
};
std::string RenderTool::dir_;
std::vector<std::string> RenderTool::ids_;

TEST_F(RenderTool, ResynthKeepsFramesAndAudioAndBeatsTheMeanFace)
{
    const std::string out = dir_ + "/resynth.mp4", mean = dir_ + "/mean.mp4";
    const std::string json = dir_ + "/psnr.jsonl", meanJson = dir_ + "/mean.jsonl", strip = dir_ + "/strip.png";
    const std::string common = "resynth --model " + dir_ + "/m2.hface --landmarks " + dir_ + "/corpus/truth " + video(0);
    auto r = runTool(common + " -o " + out + " --psnr " + json + " --strip " + strip, dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("face PSNR mean"), std::string::npos) << r.out;
    r = runTool(common + " --mean-face -o " + mean + " --psnr " + meanJson, dir_);
    ASSERT_EQ(r.status, 0) << r.err;

    const std::vector<cv::Mat> original = readFrames(video(0)), resynth = readFrames(out);
    ASSERT_GT(original.size(), 10u);
    EXPECT_EQ(resynth.size(), original.size());
    const hf::gst::ClipInfo info = hf::gst::probeClip(out);
    EXPECT_TRUE(info.hasVideo);
    EXPECT_TRUE(info.hasAudio);
    EXPECT_EQ(info.width, original[0].cols);
    EXPECT_EQ(info.height, original[0].rows);

    const std::string line = readFile(json), meanLine = readFile(meanJson);
    const double db = field(line, "psnr_mean"), meanDb = field(meanLine, "psnr_mean");
    EXPECT_EQ(field(line, "frames"), static_cast<double>(original.size())) << line;
    EXPECT_EQ(field(line, "face_frames"), static_cast<double>(original.size())) << line;
    // The mean face already has the right colours and sits at the right
    // place, so beating it by a clear margin needs the analysed parameters
    // to reach the render; a swapped channel order or a c = 0 render fails.
    EXPECT_GT(db, meanDb + 3.0) << line << "\n" << meanLine;
    EXPECT_GT(db, 30.0) << line;
    EXPECT_GE(field(line, "psnr_min"), db - 6.0) << line;

    // The encoded frames are the composited ones, in order: each is close
    // to its own original, closer than to a frame a third of a clip away.
    const size_t far = original.size() / 3;
    double own = 0, shifted = 0;
    for (size_t i = 0; i + far < original.size(); ++i) {
        own += psnr(resynth[i], original[i]);
        shifted += psnr(resynth[i], original[i + far]);
    }
    EXPECT_GT(own, shifted) << "frames out of order";
    EXPECT_GT(own / static_cast<double>(original.size() - far), 30.0);

    const cv::Mat s = cv::imread(strip);
    ASSERT_FALSE(s.empty());
    EXPECT_GT(s.cols, 4 * s.rows / 2) << "six columns of two rows";
}

TEST_F(RenderTool, RenderedBlinkClosesAndReopensTheEyes)
{
    const std::string out = dir_ + "/blink.mp4";
    const auto r = runTool("render --model " + dir_ + "/m1.hface --keyframes " + dir_ + "/blink.json --duration 1.2 -o " + out,
                           dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    const std::vector<cv::Mat> f = readFrames(out);
    ASSERT_EQ(f.size(), 30u);  // 1.2 s × 25 fps
    EXPECT_FALSE(hf::gst::probeClip(out).hasAudio);
    // Closed at 0.52 s (frame 13), open again from 0.80 s (frame 20).
    const cv::Mat open = f[0], shut = f[13], after = f[25];
    cv::Mat d;
    cv::absdiff(open, shut, d);
    cv::Mat grey;
    cv::transform(d, grey, cv::Matx13f(1.f / 3, 1.f / 3, 1.f / 3));
    const double change = cv::mean(grey)[0];
    EXPECT_GT(change, 0.3) << "the blink changed nothing";
    EXPECT_GT(psnr(open, after), psnr(open, shut) + 10.0) << "the eyes did not reopen";
    // The change is in the upper half of the face (eyes), not at the mouth.
    cv::Mat mask = grey > 8;
    const cv::Moments m = cv::moments(mask, true);
    ASSERT_GT(m.m00, 0);
    EXPECT_LT(m.m01 / m.m00, 0.55 * grey.rows) << "the change is not around the eyes";
}

TEST_F(RenderTool, RenderOntoABackgroundTakesItsAudioAndLength)
{
    const std::string out = dir_ + "/onclip.mp4";
    const auto r = runTool("render --model " + dir_ + "/m1.hface --blink --seed 3 --background " + video(1) + " --landmarks " +
                               dir_ + "/corpus/truth -o " + out,
                           dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    const hf::gst::ClipInfo info = hf::gst::probeClip(out);
    EXPECT_TRUE(info.hasAudio);
    const std::vector<cv::Mat> bg = readFrames(video(1)), f = readFrames(out);
    EXPECT_EQ(f.size(), bg.size());
    ASSERT_FALSE(f.empty());
    EXPECT_EQ(f[0].size(), bg[0].size());
}

TEST_F(RenderTool, BadInputFailsWithOneSentenceAndNoFile)
{
    const std::string bad = dir_ + "/bad";
    fsys::create_directories(bad);
    {  // a model cut short
        std::ifstream in(dir_ + "/m2.hface", std::ios::binary);
        std::string head(4096, '\0');
        in.read(head.data(), static_cast<std::streamsize>(head.size()));
        std::ofstream(dir_ + "/cut.hface", std::ios::binary) << head;
    }
    {  // a media file without video: a WAV named like a clip
        SF_INFO si{};
        si.samplerate = 16000;
        si.channels = 1;
        si.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
        SNDFILE* f = sf_open((dir_ + "/voice.mkv").c_str(), SFM_WRITE, &si);
        ASSERT_NE(f, nullptr);
        std::vector<float> tone(16000);
        for (size_t i = 0; i < tone.size(); ++i) tone[i] = 0.3f * std::sin(0.1f * static_cast<float>(i));
        sf_write_float(f, tone.data(), static_cast<sf_count_t>(tone.size()));
        sf_close(f);
    }
    std::ofstream(dir_ + "/broken.json") << "{\"format\": \"hierface-keyframes\", \"version\": 1, \"presets\": [{\"preset\": \"blonk\"}]}\n";
    const std::string m2 = dir_ + "/m2.hface", m1 = dir_ + "/m1.hface", out = bad + "/out.mp4";
    const std::string lm = " --landmarks " + dir_ + "/corpus/truth ";
    struct Case {
        std::string args, expect;
    };
    const std::vector<Case> cases = {
        {"resynth --model " + dir_ + "/nothing.hface" + lm + video(0) + " -o " + out, "nothing.hface"},
        {"resynth --model " + dir_ + "/cut.hface" + lm + video(0) + " -o " + out, "cut.hface"},
        {"resynth --model " + m2 + lm + dir_ + "/voice.mkv -o " + out, "voice.mkv"},
        {"resynth --model " + m2 + lm + dir_ + "/nowhere.mpg -o " + out, "nowhere.mpg"},
        {"resynth --model " + m2 + " --landmarks " + dir_ + "/nolm " + video(0) + " -o " + out, "landmark file"},
        {"resynth --model " + m2 + lm + video(0), "-o"},
        {"resynth --model " + m2 + lm + video(0) + " -o " + dir_ + "/no/such/dir/out.mp4", "out.mp4"},
        {"render --model " + m1 + " --keyframes " + dir_ + "/broken.json -o " + out, "broken.json"},
        {"render --model " + m1 + " --keyframes " + dir_ + "/absent.json -o " + out, "absent.json"},
        {"render --model " + dir_ + "/cut.hface --blink --duration 1 -o " + out, "cut.hface"},
        {"render --model " + m1 + " --blink -o " + out, "--duration"},
        {"render --model " + m1 + " --blink --duration 1 --size 99x100 -o " + out, "--size"},
        {"render --model " + m1 + " --blink --duration 1 --background " + dir_ + "/voice.mkv" + lm + "-o " + out, "voice.mkv"},
    };
    for (const auto& c : cases) {
        const auto r = runTool(c.args, dir_);
        EXPECT_NE(r.status, 0) << c.args;
        EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
        EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << "\n" << r.err;
        EXPECT_TRUE(fsys::is_empty(bad)) << c.args << ": a file was left in " << bad;
    }
    EXPECT_FALSE(fsys::exists(dir_ + "/no"));
}

}  // namespace
