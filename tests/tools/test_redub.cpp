// `hierface redub` run as a user would, on a model-2 model of a synthetic
// speaker (hierface synthetic, build, synth with small settings): the
// output lasts as --fit says and carries the new speech; speech at another
// rate and channel count, silent and clipped speech work; a background
// without a face passes through with one warning; bad input fails with one
// sentence and leaves no file; a pairs file with bad rows still does the
// good ones and exits non-zero; another speaker's face is warned about;
// footage at twice the size and in brighter light gets the face at its size
// and in its light.
#include "hierface/core/landmark_file.hpp"
#include "hierface/core/landmark_playback.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/gst/media_writer.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace fsys = std::filesystem;

namespace {

using hf::test::runTool;

struct Fixture {
    hf::test::ToolModel m;
    std::string dir, model, error;
    std::vector<std::string> clips;  // corpus/video/*.mpg, sorted
    std::string truth(const std::string& clip) const { return hf::test::toolModelTruth(m, clip); }
};

const Fixture& fixture()
{
    static const Fixture f = [] {
        Fixture r;
        r.m = hf::test::buildSynthToolModel("redub-model", "model2");
        r.dir = r.m.dir;
        r.error = r.m.error;
        if (!r.error.empty()) return r;
        r.model = r.m.path;
        r.clips = hf::test::toolModelClips(r.m);
        return r;
    }();
    return f;
}

#define REQUIRE_FIXTURE() ASSERT_TRUE(fixture().error.empty()) << fixture().error

void writeWav(const std::string& path, const std::vector<float>& mono, int rate, int channels)
{
    SF_INFO info = {};
    info.samplerate = rate;
    info.channels = channels;
    info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
    SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
    ASSERT_NE(f, nullptr) << sf_strerror(nullptr);
    std::vector<float> inter;
    for (float s : mono)
        for (int c = 0; c < channels; ++c) inter.push_back(s);
    sf_writef_float(f, inter.data(), sf_count_t(mono.size()));
    sf_close(f);
}

// Speech of `seconds` at `rate`: the corpus clips' audio back to back.
std::string speechWav(const std::string& name, double seconds, int rate, int channels)
{
    std::vector<float> s;
    for (size_t k = 0; s.size() < size_t(seconds * rate); ++k) {
        const auto a = hf::gst::readAudio(fixture().clips[k % fixture().clips.size()], rate);
        s.insert(s.end(), a.begin(), a.end());
    }
    s.resize(size_t(seconds * rate));
    const std::string path = hf::test::scratchDir("redub-speech-" + name) + "/" + name + ".wav";
    writeWav(path, s, rate, channels);
    return path;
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

double audioSeconds(const std::string& path)
{
    return double(hf::gst::readAudio(path, 16000).size()) / 16000.0;
}

std::string redubArgs(const std::string& speech, const std::string& bg, const std::string& out, const std::string& more = "")
{
    return "redub --model " + fixture().model + " --audio " + speech + " --background " + bg + " --landmarks " +
           fixture().truth(bg) + " -o " + out + " " + more;
}

bool noPartFiles(const std::string& dir)
{
    for (const auto& e : fsys::directory_iterator(dir))
        if (e.path().extension() == ".part") return false;
    return true;
}

int lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

}  // namespace

TEST(Redub, HoldLastsAsLongAsTheSpeechWithTheSpeechAsSound)
{
    REQUIRE_FIXTURE();
    // 5 s of speech at 22.05 kHz stereo onto a 3 s background.
    const std::string speech = speechWav("hold", 5.0, 22050, 2);
    const std::string dir = hf::test::scratchDir("redub-hold"), out = dir + "/hold.mp4";
    const auto r = runTool(redubArgs(speech, fixture().clips[1], out), dir);
    ASSERT_EQ(r.status, 0) << r.err;
    const hf::gst::ClipInfo info = hf::gst::probeClip(out);
    EXPECT_TRUE(info.hasVideo);
    ASSERT_TRUE(info.hasAudio) << "the new speech is the sound";
    const long frames = videoFrames(out);
    EXPECT_NEAR(double(frames), 5.0 * 25, 1.0);
    EXPECT_NEAR(audioSeconds(out), 5.0, 0.1);  // AAC frames: 1024 samples
    EXPECT_NEAR(audioSeconds(out), frames / 25.0, 0.1) << "sound and picture end together";
    EXPECT_NE(r.out.find("redub:"), std::string::npos);
    EXPECT_TRUE(noPartFiles(dir));
}

TEST(Redub, TrimCutsToTheShorterAndLoopRepeatsTheBackground)
{
    REQUIRE_FIXTURE();
    const std::string speech = speechWav("trim", 5.0, 16000, 1);
    const std::string dir = hf::test::scratchDir("redub-trim");
    const long bgFrames = videoFrames(fixture().clips[0]);
    ASSERT_GT(bgFrames, 50);
    auto r = runTool(redubArgs(speech, fixture().clips[0], dir + "/trim.mp4", "--fit trim"), dir);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NEAR(double(videoFrames(dir + "/trim.mp4")), double(bgFrames), 1.0);
    EXPECT_NEAR(audioSeconds(dir + "/trim.mp4"), bgFrames / 25.0, 0.1) << "the sound is cut with the picture";
    r = runTool(redubArgs(speech, fixture().clips[0], dir + "/loop.mp4", "--fit loop --region face"), dir);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NEAR(double(videoFrames(dir + "/loop.mp4")), 5.0 * 25, 1.0);
}

TEST(Redub, SilentAndClippedSpeechWorkAndAFacelessBackgroundPassesThrough)
{
    REQUIRE_FIXTURE();
    const std::string dir = hf::test::scratchDir("redub-odd");
    const std::string silent = dir + "/silent.wav", clipped = dir + "/clipped.wav";
    writeWav(silent, std::vector<float>(32000, 0.0f), 16000, 1);
    std::vector<float> square(48000);
    for (size_t i = 0; i < square.size(); ++i) square[i] = (i / 40) % 2 ? 1.0f : -1.0f;
    writeWav(clipped, square, 44100, 1);
    auto r = runTool(redubArgs(silent, fixture().clips[0], dir + "/silent.mp4"), dir);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("silent"), std::string::npos) << r.err;
    EXPECT_NEAR(double(videoFrames(dir + "/silent.mp4")), 2.0 * 25, 1.0);
    EXPECT_EQ(r.err.find("on-finite"), std::string::npos) << "no NaN parameters reached hierrecon: " << r.err;
    r = runTool(redubArgs(clipped, fixture().clips[0], dir + "/clipped.mp4"), dir);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("clipped"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("on-finite"), std::string::npos) << "no NaN parameters reached hierrecon: " << r.err;

    // Landmarks without a face: one warning naming the clip, the footage unchanged.
    hf::LandmarkTrack t = hf::readLandmarkFile(fixture().truth(fixture().clips[0]));
    for (auto& f : t.frames) {
        f.method = "none";
        f.confidence = 0;
        f.points.setConstant(std::nan(""));
    }
    hf::writeLandmarkFile(dir + "/none.landmarks", t);
    r = runTool("redub --model " + fixture().model + " --audio " + silent + " --background " + fixture().clips[0] +
                    " --landmarks " + dir + "/none.landmarks -o " + dir + "/none.mp4",
                dir);
    EXPECT_EQ(r.status, 0) << r.err;
    const std::string warn = "no face found";
    EXPECT_NE(r.err.find(warn), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(fixture().clips[0] + ": " + warn), std::string::npos) << "names the clip: " << r.err;
    EXPECT_NE(r.out.find("50 without a face"), std::string::npos) << r.out;
}

TEST(Redub, BadInputFailsWithOneSentenceAndNoFile)
{
    REQUIRE_FIXTURE();
    const std::string dir = hf::test::scratchDir("redub-bad");
    const std::string speech = speechWav("bad", 1.0, 16000, 1);
    // A model without /synth: built with --no-synth.
    const std::string noSynth = dir + "/plain.hface";
    ASSERT_EQ(runTool("build " + fixture().dir + "/corpus --no-synth -o " + noSynth + " --layout model2 --landmarks " +
                          fixture().dir + "/corpus/truth",
                      dir).status,
              0);
    struct Case {
        std::string args, named;
    };
    const std::string bg = fixture().clips[0];
    const std::vector<Case> cases = {
        {redubArgs(dir + "/missing.wav", bg, dir + "/o1.mp4"), "missing.wav"},
        {redubArgs(speech, speech, dir + "/o2.mp4"), "no video"},
        {"redub --model " + noSynth + " --audio " + speech + " --background " + bg + " -o " + dir + "/o3.mp4", "/s"},
        {redubArgs(speech, bg, dir + "/no/such/dir/o4.mp4"), "folder"},
        {redubArgs(speech, bg, dir + "/o5.mp4", "--fit stretch"), "--fit"},
    };
    for (const Case& c : cases) {
        const auto r = runTool(c.args, dir);
        EXPECT_NE(r.status, 0) << c.args;
        EXPECT_EQ(lines(r.err), 1) << r.err;
        EXPECT_NE(r.err.find(c.named), std::string::npos) << r.err;
    }
    for (int k = 1; k <= 5; ++k) EXPECT_FALSE(fsys::exists(dir + "/o" + std::to_string(k) + ".mp4"));
    EXPECT_TRUE(noPartFiles(dir));
}

TEST(Redub, PairsFileDoesTheGoodRowsAndNamesTheBadOnes)
{
    REQUIRE_FIXTURE();
    const std::string dir = hf::test::scratchDir("redub-pairs");
    const std::string speech = speechWav("pairs", 2.0, 16000, 1);
    {
        std::ofstream f(dir + "/pairs.txt");
        f << "# speech background output\n"
          << speech << " " << fixture().clips[0] << " " << dir << "/a.mp4\n"
          << dir << "/nope.wav " << fixture().clips[1] << " " << dir << "/b.mp4\n"
          << speech << " " << fixture().clips[2] << "\n"
          << "\n"
          << speech << " " << fixture().clips[2] << " " << dir << "/c.mp4   # last\n";
    }
    const auto r = runTool("redub --model " + fixture().model + " --pairs " + dir + "/pairs.txt", dir);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(fsys::exists(dir + "/a.mp4"));
    EXPECT_TRUE(fsys::exists(dir + "/c.mp4"));
    EXPECT_FALSE(fsys::exists(dir + "/b.mp4"));
    EXPECT_NE(r.err.find("pairs.txt:3:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("nope.wav"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("pairs.txt:4:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("2 of 4 jobs failed"), std::string::npos) << r.err;

    const auto region = runTool("redub --model " + fixture().model + " --print-region", dir);
    EXPECT_EQ(region.status, 0);
    EXPECT_EQ(region.out, "4-12,31-35,48-67\n");
}

TEST(Redub, AnotherSpeakersFaceIsWarnedAboutAndCheckSaysSo)
{
    REQUIRE_FIXTURE();
    const std::string dir = hf::test::scratchDir("redub-other");
    // Another synthetic speaker (other seed: other face and colours).
    ASSERT_EQ(runTool("synthetic " + dir + "/other --clips 1 --seed 7", dir).status, 0);
    std::string other;
    for (const auto& e : fsys::directory_iterator(dir + "/other/video")) other = e.path().string();
    const std::string lm = dir + "/other/truth/" + fsys::path(other).stem().string() + ".landmarks";
    const std::string speech = speechWav("other", 1.0, 16000, 1);
    auto r = runTool("redub --model " + fixture().model + " --audio " + speech + " --background " + other +
                         " --landmarks " + lm + " -o " + dir + "/out.mp4",
                     dir);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find(other + ": the face fits the model badly"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    r = runTool("redub --model " + fixture().model + " --check --background " + other + " --landmarks " + lm, dir);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.out.find("(poor fit)"), std::string::npos) << r.out;
    r = runTool("redub --model " + fixture().model + " --check --background " + fixture().clips[0] + " --landmarks " +
                    fixture().truth(fixture().clips[0]),
                dir);
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(r.out.find("poor"), std::string::npos) << r.out;
}

namespace {

// `clip`'s frames changed by `change` (same frame count and rate), H.264 in
// MP4 at near-lossless quality, and its truth landmarks rescaled to the new
// size pixel centre to pixel centre.
struct Changed {
    std::string clip, landmarks;
};

Changed changedCopy(const std::string& clip, const std::string& dir, const std::string& name, double scale,
                    const std::function<void(cv::Mat&)>& change)
{
    hf::gst::VideoReader r(clip);
    Changed c{dir + "/" + name + ".mp4", dir + "/" + name + ".landmarks"};
    hf::gst::MediaWriterOptions o;
    o.width = int(std::lround(r.width() * scale));
    o.height = int(std::lround(r.height() * scale));
    o.channels = 0;
    o.container = hf::gst::Container::Mp4;
    o.quantizer = 8;
    {
        hf::gst::MediaWriter w(c.clip, o);
        cv::Mat f, g;
        double pts;
        while (r.next(f, pts)) {
            cv::resize(f, g, cv::Size(o.width, o.height), 0, 0, cv::INTER_CUBIC);
            change(g);
            w.writeVideo(g);
        }
        w.finish();
    }
    hf::LandmarkTrack t = hf::readLandmarkFile(fixture().truth(clip));
    for (auto& fr : t.frames) fr.points = hf::rescaleLandmarks(fr.points, t.width, t.height, o.width, o.height);
    t.width = o.width;
    t.height = o.height;
    t.clip = name + ".mp4";
    hf::writeLandmarkFile(c.landmarks, t);
    return c;
}

// Mean absolute difference (grey levels) of `video`'s frames, resized to
// `reference`'s size, from `reference`'s over the mouth's box (landmarks
// 48–67 of `landmarks`, at the reference's size, grown by half its size) of
// every frame with landmarks.
double mouthDifference(const std::string& video, const std::string& reference, const std::string& landmarks)
{
    const hf::LandmarkTrack t = hf::readLandmarkFile(landmarks);
    hf::gst::VideoReader a(video), b(reference);
    cv::Mat fa, fb, sized;
    double pa, pb, sum = 0;
    long n = 0;
    for (size_t k = 0; k < t.frames.size() && a.next(fa, pa) && b.next(fb, pb); ++k) {
        const hf::Landmarks& p = t.frames[k].points;
        if (!t.frames[k].hasFace() || !p.allFinite()) continue;
        cv::resize(fa, sized, fb.size(), 0, 0, cv::INTER_AREA);
        const Eigen::Vector2d lo = p.middleRows(48, 20).colwise().minCoeff(), hi = p.middleRows(48, 20).colwise().maxCoeff();
        const Eigen::Vector2d grow = 0.5 * (hi - lo);
        const cv::Rect box = cv::Rect(cv::Point(int(lo.x() - grow.x()), int(lo.y() - grow.y())),
                                      cv::Point(int(hi.x() + grow.x()), int(hi.y() + grow.y()))) &
                             cv::Rect(0, 0, fb.cols, fb.rows);
        sum += cv::norm(sized(box), fb(box), cv::NORM_L1) / double(box.area() * 3);
        ++n;
    }
    return n ? sum / n : std::nan("");
}

// The 2.00 of "face 2.00 x the model's size" in the tool's summary line.
double printedFaceScale(const std::string& out)
{
    const size_t at = out.find(" x the model's size");
    const size_t from = at == std::string::npos ? std::string::npos : out.rfind(' ', at - 1);
    return from == std::string::npos ? std::nan("") : std::atof(out.c_str() + from + 1);
}

}  // namespace

// Users' footage is of any size: at twice the model's the face is fitted with
// its scale and drawn at the size it is pasted at, by default, so the re-dub
// brought back to the clip's size looks like the re-dub of the clip itself;
// the thesis's rigid paste (--no-scale-fit) puts a half-size mouth into it.
TEST(Redub, FootageAtTwiceTheSizeGetsTheFaceAtItsSize)
{
    REQUIRE_FIXTURE();
    const std::string dir = hf::test::scratchDir("redub-twice");
    const std::string clip = fixture().clips[0];
    const Changed big = changedCopy(clip, dir, "twice", 2.0, [](cv::Mat&) {});
    const auto run = [&](const std::string& name, const std::string& background, const std::string& landmarks,
                         const std::string& more) {
        const auto r = runTool("redub --model " + fixture().model + " --audio " + clip + " --background " + background +
                                   " --landmarks " + landmarks + " -o " + dir + "/" + name + ".mp4 " + more,
                               dir);
        EXPECT_EQ(r.status, 0) << r.err;
        return r.out;
    };
    const std::string native = run("native", clip, fixture().truth(clip), "");
    const std::string scaled = run("scaled", big.clip, big.landmarks, "");
    const std::string rigid = run("rigid", big.clip, big.landmarks, "--no-scale-fit");
    EXPECT_NEAR(printedFaceScale(native), 1.0, 0.1) << native;
    EXPECT_NEAR(printedFaceScale(scaled), 2.0, 0.1) << scaled;
    EXPECT_EQ(printedFaceScale(rigid), 1.0) << rigid;
    const std::string reference = dir + "/native.mp4", lm = fixture().truth(clip);
    const double dScaled = mouthDifference(dir + "/scaled.mp4", reference, lm),
                 dRigid = mouthDifference(dir + "/rigid.mp4", reference, lm);
    EXPECT_LT(dScaled, 0.5 * dRigid) << "scaled " << dScaled << ", rigid " << dRigid;
}

// Users' footage is under any light: brighter footage gets the face's light
// fitted to its skin by default; --no-colour-match keeps the model's colours,
// a darker mouth region than the skin around it.
TEST(Redub, BrighterFootageGetsTheFaceInItsLight)
{
    REQUIRE_FIXTURE();
    const std::string dir = hf::test::scratchDir("redub-bright");
    const std::string clip = fixture().clips[0];
    const Changed bright = changedCopy(clip, dir, "bright", 1.0, [](cv::Mat& f) { f.convertTo(f, -1, 1.15, 25); });
    const auto run = [&](const std::string& name, const std::string& more) {
        const auto r = runTool("redub --model " + fixture().model + " --audio " + clip + " --background " +
                                   bright.clip + " --landmarks " + bright.landmarks + " -o " + dir + "/" + name +
                                   ".mp4 " + more,
                               dir);
        EXPECT_EQ(r.status, 0) << r.err;
    };
    run("matched", "");
    run("model", "--no-colour-match");
    const double dMatched = mouthDifference(dir + "/matched.mp4", bright.clip, bright.landmarks),
                 dModel = mouthDifference(dir + "/model.mp4", bright.clip, bright.landmarks);
    EXPECT_LT(dMatched, 0.7 * dModel) << "matched " << dMatched << ", model's colours " << dModel;
}
