// `hierface track` run as a user would: landmark files of a synthetic clip
// (checked against the exact truth) in the user cache, never beside the clip
// unless asked (--beside-clips, --out), one cache file per clip folder, the
// up-to-date skip, overlays, clear errors; and on 20 GRID clips when the
// corpus is present.
#include "hierface/core/landmark_file.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/gst/media_writer.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/synthetic/speaker.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

namespace fsys = std::filesystem;

namespace {

using Result = hf::test::ToolResult;

Result run(const std::string& args, const std::string& dir)
{
    return hf::test::runTool(args, dir);
}

// A 2-s synthetic clip (video only, MP4) in dir/clips; returns its truth.
std::vector<hf::Landmarks> writeClip(const std::string& path)
{
    hf::synthetic::SyntheticSpeaker s(33);
    std::vector<float> audio(32000, 0.0f);
    for (size_t i = 8000; i < 24000; ++i) audio[i] = static_cast<float>(0.3 * std::sin(2 * M_PI * 180.0 * i / 16000));
    const auto clip = s.makeClipFromAudio("bbaf2n", audio, 16000, {{0, 50000, "sil"}}, 9);
    hf::gst::MediaWriterOptions o;
    o.channels = 0;
    o.container = hf::gst::Container::Mp4;
    o.quantizer = 18;
    hf::gst::MediaWriter w(path, o);
    std::vector<hf::Landmarks> truth;
    cv::Mat f;
    for (int k = 0; k < static_cast<int>(clip.frames.size()); ++k) {
        s.renderFrame(clip, k, f);
        w.writeVideo(f);
        truth.push_back(clip.frames[k].landmarks);
    }
    w.finish();
    return truth;
}

class TrackTool : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        dir_ = hf::test::scratchDir("tool-track");
        fsys::create_directories(dir_ + "/clips");
        truth_ = writeClip(dir_ + "/clips/bbaf2n.mp4");
    }
    static std::string dir_;
    static std::vector<hf::Landmarks> truth_;
};
std::string TrackTool::dir_;
std::vector<hf::Landmarks> TrackTool::truth_;

// The folder named by the summary's "landmark files: DIR" line.
std::string landmarkFolder(const Result& r)
{
    const std::string key = "landmark files: ";
    const size_t at = r.out.find(key);
    if (at == std::string::npos) return {};
    const size_t end = r.out.find('\n', at);
    return r.out.substr(at + key.size(), end == std::string::npos ? std::string::npos : end - at - key.size());
}

std::string userLandmarkCache()
{
    const char* xdg = std::getenv("XDG_CACHE_HOME");  // meson test sets it inside the build folder
    return (xdg ? std::string(xdg) : std::string(std::getenv("HOME")) + "/.cache") + "/hierface/landmarks/";
}

TEST_F(TrackTool, WritesLandmarksToTheUserCacheAndSkipsUpToDateOnes)
{
    Result r = run("track " + dir_ + "/clips --detect-interval 5 --force", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("1 clips (0 up to date, 0 failed), 50 frames, 50 faces found"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("worst frames: bbaf2n:"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("frames/s"), std::string::npos) << "no progress with a rate: " << r.err;
    EXPECT_FALSE(fsys::exists(dir_ + "/clips/bbaf2n.landmarks")) << "a file the user did not ask for beside the clip";
    const std::string folder = landmarkFolder(r);
    EXPECT_EQ(folder.rfind(userLandmarkCache(), 0), 0u) << folder << " is not in " << userLandmarkCache();
    const std::string lm = folder + "/bbaf2n.landmarks";

    const hf::LandmarkTrack t = hf::readLandmarkFile(lm);
    EXPECT_EQ(t.clip, "bbaf2n.mp4");
    EXPECT_EQ(t.width, 360);
    EXPECT_EQ(t.height, 288);
    ASSERT_EQ(t.frames.size(), truth_.size());
    double mouth = 0;
    for (size_t k = 0; k < t.frames.size(); ++k) {
        ASSERT_EQ(t.frames[k].method, "dlib") << "frame " << k;
        EXPECT_NEAR(t.frames[k].time, k * 0.04, 0.002);
        EXPECT_GT(t.frames[k].confidence, 0.3);
        for (int i = 48; i < 68; ++i) mouth += (t.frames[k].points.row(i) - truth_[k].row(i)).norm();
    }
    EXPECT_LT(mouth / (20.0 * t.frames.size()), 3.5) << "mean mouth error vs synthetic truth";

    const auto stamp = fsys::last_write_time(lm);
    r = run("track " + dir_ + "/clips/bbaf2n.mp4", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("(1 up to date"), std::string::npos) << r.out;
    EXPECT_EQ(fsys::last_write_time(lm), stamp) << "an up-to-date file was rewritten";

    // A newer clip makes the cache stale.
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    fsys::last_write_time(dir_ + "/clips/bbaf2n.mp4", fsys::file_time_type::clock::now());
    r = run("track " + dir_ + "/clips", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("(0 up to date"), std::string::npos) << r.out;
    EXPECT_NE(fsys::last_write_time(lm), stamp);
}

TEST_F(TrackTool, BesideTheClipsOnlyWhenAsked)
{
    const std::string lm = dir_ + "/clips/bbaf2n.landmarks";
    Result r = run("track " + dir_ + "/clips --beside-clips", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(hf::readLandmarkFile(lm).facesFound(), 50);
    EXPECT_EQ(fsys::path(landmarkFolder(r)), fsys::path(dir_ + "/clips"));
    fsys::remove(lm);
    r = run("track " + dir_ + "/clips --beside-clips --out " + dir_ + "/out", dir_);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("--beside-clips"), std::string::npos) << r.err;
}

TEST_F(TrackTool, EqualIdsInTwoFoldersKeepTwoCacheFiles)
{
    // Another speaker's clip with the same id: a black 2-s clip.
    fsys::create_directories(dir_ + "/other");
    {
        hf::gst::MediaWriterOptions o;
        o.channels = 0;
        o.container = hf::gst::Container::Mp4;
        hf::gst::MediaWriter w(dir_ + "/other/bbaf2n.mp4", o);
        const cv::Mat black(288, 360, CV_8UC3, cv::Scalar::all(0));
        for (int k = 0; k < 50; ++k) w.writeVideo(black);
        w.finish();
    }
    const Result a = run("track " + dir_ + "/clips", dir_);
    ASSERT_EQ(a.status, 0) << a.err;
    const Result b = run("track " + dir_ + "/other", dir_);
    ASSERT_EQ(b.status, 0) << b.err;
    EXPECT_NE(b.out.find("1 clips (0 up to date, 0 failed), 50 frames, 0 faces found"), std::string::npos) << b.out;
    ASSERT_NE(landmarkFolder(a), landmarkFolder(b));
    EXPECT_EQ(hf::readLandmarkFile(landmarkFolder(a) + "/bbaf2n.landmarks").facesFound(), 50);
    EXPECT_EQ(hf::readLandmarkFile(landmarkFolder(b) + "/bbaf2n.landmarks").facesFound(), 0);
}

TEST_F(TrackTool, OutFolderAndOverlay)
{
    const std::string out = dir_ + "/out";
    const Result r = run("track " + dir_ + "/clips/bbaf2n.mp4 --out " + out + " --overlay", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(hf::readLandmarkFile(out + "/bbaf2n.landmarks").facesFound(), 50);
    const hf::gst::ClipInfo info = hf::gst::probeClip(out + "/overlay/bbaf2n.mp4");
    EXPECT_TRUE(info.hasVideo);
    EXPECT_EQ(info.width, 360);
}

TEST_F(TrackTool, BootstrapTrainsTheDsmTrackerThenTracks)
{
    const std::string out = dir_ + "/dsm", model = dir_ + "/speaker.hface";
    const Result r = run("track " + dir_ + "/clips --method dsm --bootstrap 20 --model " + model + " --out " + out, dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    hf::io::ModelReader reader(model);
    EXPECT_TRUE(reader.has("/tracker"));
    const hf::LandmarkTrack t = hf::readLandmarkFile(out + "/bbaf2n.landmarks");
    ASSERT_EQ(t.frames.size(), truth_.size());
    double mouth = 0;
    for (size_t k = 0; k < t.frames.size(); ++k) {
        ASSERT_EQ(t.frames[k].method, "dsm") << "frame " << k;
        for (int i = 48; i < 68; ++i) mouth += (t.frames[k].points.row(i) - truth_[k].row(i)).norm();
    }
    std::printf("dsm bootstrapped from 20 dlib frames: mean mouth error %.2f px\n", mouth / (20.0 * t.frames.size()));
    EXPECT_LT(mouth / (20.0 * t.frames.size()), 4.0);
    // Up to date for dsm now, but not for dlib.
    EXPECT_NE(run("track " + dir_ + "/clips --method dsm --model " + model + " --out " + out, dir_).out.find("(1 up to date"),
              std::string::npos);
    EXPECT_NE(run("track " + dir_ + "/clips --out " + out, dir_).out.find("(0 up to date"), std::string::npos);
}

TEST_F(TrackTool, ErrorsAreOneSentenceNamingTheInput)
{
    Result r = run("track " + dir_ + "/nope.mp4", dir_);
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find("nope.mp4"), std::string::npos) << r.err;
    r = run("track " + dir_ + "/clips --method dsm", dir_);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("--model"), std::string::npos) << r.err;
    r = run("track " + dir_ + "/clips --method dsm --model " + dir_ + "/none.hface --force", dir_);
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find("none.hface"), std::string::npos) << r.err;
    r = run("track " + dir_ + "/clips --predictor " + dir_ + "/missing.dat --force", dir_);
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("missing.dat"), std::string::npos) << r.err;
}

TEST(TrackToolGrid, TwentyClips)
{
    HF_REQUIRE_GRID();
    const std::string dir = hf::test::scratchDir("tool-track-grid");
    std::vector<std::string> ids;
    for (const auto& e : fsys::directory_iterator(hf::test::gridDir() + "/video"))
        if (e.path().extension() == ".mpg") ids.push_back(e.path().stem().string());
    std::sort(ids.begin(), ids.end());
    ASSERT_GE(ids.size(), 20u);
    ids.resize(20);
    std::string list;
    for (const auto& id : ids) list += id + "\n";
    hf::writeTextAtomically(dir + "/ids.txt", list);
    const Result r = run("track " + hf::test::gridDir() + "/video --ids " + dir + "/ids.txt --out " + dir + "/lm", dir);
    ASSERT_EQ(r.status, 0) << r.err;
    std::printf("%s", r.out.c_str());
    long frames = 0, faces = 0;
    for (const auto& id : ids) {
        const hf::LandmarkTrack t = hf::readLandmarkFile(dir + "/lm/" + id + ".landmarks");
        EXPECT_EQ(t.width, 360) << id;
        EXPECT_GE(t.frames.size(), 70u) << id;
        frames += static_cast<long>(t.frames.size());
        faces += t.facesFound();
    }
    EXPECT_GE(faces, frames * 99 / 100) << "GRID s1 shows one frontal face in every frame";
}

}  // namespace
