// Tests of lib/core: landmark scheme, landmark files (and playing them
// against a stream: lookup by time, rescaling, seeks), atomic writes, the
// comma splitter.
#include "hierface/core/error.hpp"
#include "hierface/core/enum_names.hpp"
#include "hierface/core/landmark_cache.hpp"
#include "hierface/core/landmark_file.hpp"
#include "hierface/core/landmark_playback.hpp"
#include "hierface/core/landmark_scheme.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/core/text.hpp"
#include "hierface/core/word_alignment.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

namespace {

hf::LandmarkTrack sampleTrack(int frames, unsigned seed = 7)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 360.0);
    hf::LandmarkTrack t;
    t.clip = "bbaf2n.mpg";
    t.width = 360;
    t.height = 288;
    for (int i = 0; i < frames; ++i) {
        hf::LandmarkFrame f;
        f.index = i;
        f.time = i * 0.04;
        if (i % 5 == 3) {  // a frame without a face
            f.method = "none";
            f.confidence = 0;
        } else {
            f.method = i % 2 ? "dlib" : "dsm";
            f.confidence = 0.5 + 0.01 * i;
            for (int p = 0; p < hf::kNumLandmarks; ++p) f.points.row(p) << u(rng), u(rng);
        }
        t.frames.push_back(f);
    }
    return t;
}

std::string sampleText()
{
    return hf::formatLandmarkText(sampleTrack(4));
}

void expectFormatError(const std::string& text, const std::string& fragment)
{
    try {
        hf::parseLandmarkText(text, "x.landmarks");
        FAIL() << "no error for text expected to contain '" << fragment << "'";
    } catch (const hf::FormatError& e) {
        EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("x.landmarks"), std::string::npos) << e.what();
    }
}

}  // namespace

TEST(LandmarkScheme, RegionsCoverAll68PointsOnce)
{
    std::vector<int> seen(hf::kNumLandmarks, 0);
    for (const auto& r : hf::ibug68Regions())
        for (int i = r.first; i <= r.last; ++i) seen[i]++;
    for (int i = 0; i < hf::kNumLandmarks; ++i) EXPECT_EQ(seen[i], 1) << "point " << i;
    EXPECT_STREQ(hf::regionOf(48), "mouth");
    EXPECT_STREQ(hf::regionOf(36), "eye_l");
    EXPECT_EQ(hf::regionIndices("mouth").size(), 20u);
    EXPECT_THROW(hf::regionIndices("forehead"), hf::InvalidArgument);
    EXPECT_THROW(hf::regionOf(68), hf::InvalidArgument);
}

TEST(LandmarkFile, RoundTripKeepsEverything)
{
    const auto dir = hf::test::scratchDir("landmark_roundtrip");
    const auto path = dir + "/a.landmarks";
    const auto track = sampleTrack(30);
    hf::writeLandmarkFile(path, track);
    const auto back = hf::readLandmarkFile(path);
    EXPECT_EQ(back.clip, track.clip);
    EXPECT_EQ(back.width, 360);
    EXPECT_EQ(back.height, 288);
    EXPECT_EQ(back.fpsNum, 25);
    ASSERT_EQ(back.frames.size(), track.frames.size());
    EXPECT_EQ(back.facesFound(), track.facesFound());
    for (size_t i = 0; i < track.frames.size(); ++i) {
        const auto& a = track.frames[i];
        const auto& b = back.frames[i];
        EXPECT_EQ(a.index, b.index);
        EXPECT_NEAR(a.time, b.time, 1e-6);
        EXPECT_NEAR(a.confidence, b.confidence, 1e-4);
        EXPECT_EQ(a.method, b.method);
        if (a.hasFace())
            EXPECT_LT((a.points - b.points).cwiseAbs().maxCoeff(), 6e-4);  // 3 decimals
        else
            EXPECT_TRUE(b.points.array().isNaN().all());
    }
    // Writing what was read gives the same bytes (a stable, diffable format).
    EXPECT_EQ(hf::formatLandmarkText(back), hf::readTextFile(path));
}

TEST(LandmarkFile, HumanEditsAreAccepted)
{
    // A person moves one point, marks the frame manual and adds a comment.
    auto text = sampleText();
    text += "# corrected by hand\n";
    auto track = hf::parseLandmarkText(text, "edit");
    track.frames[1].method = "manual";
    track.frames[1].points(48, 0) = 12.5;
    const auto again = hf::parseLandmarkText(hf::formatLandmarkText(track), "edit2");
    EXPECT_EQ(again.frames[1].method, "manual");
    EXPECT_DOUBLE_EQ(again.frames[1].points(48, 0), 12.5);
}

TEST(LandmarkFile, CorruptFilesGiveLineNumbers)
{
    expectFormatError("", "empty file");
    expectFormatError("P6 360 288\n", "not a hierface landmark file");
    expectFormatError("hierface-landmarks 9\n", "version 9 is not supported");
    // Truncated: header announces more frames than present.
    auto text = sampleText();
    const auto cut = text.rfind('\n', text.size() - 2);
    expectFormatError(text.substr(0, cut + 1), "truncated");
    // A frame line cut in the middle.
    expectFormatError(text.substr(0, text.size() - 40) + "\n", "fields");
    // Bad number.
    auto bad = text;
    bad.replace(bad.find(" dlib ") + 6, 3, "1x2");
    expectFormatError(bad, "bad coordinate");
    expectFormatError("hierface-landmarks 1\ncolour red\n", ":2: unknown header key");
    expectFormatError("hierface-landmarks 1\nscheme helen194\n", "ibug68");
}

TEST(LandmarkFile, FrameOrderAndConfidenceAreChecked)
{
    auto track = sampleTrack(3);
    track.frames[2].index = 1;
    expectFormatError(hf::formatLandmarkText(track), "must increase");
    track = sampleTrack(3);
    track.frames[1].confidence = 1.5;
    expectFormatError(hf::formatLandmarkText(track), "0..1");
    track = sampleTrack(3);
    track.frames[0].points(10, 1) = std::numeric_limits<double>::quiet_NaN();
    expectFormatError(hf::formatLandmarkText(track), "all 68 points");
}

TEST(LandmarkFile, MissingFileIsAnIoError)
{
    EXPECT_THROW(hf::readLandmarkFile("/nonexistent/dir/x.landmarks"), hf::IoError);
}

// sampleTrack: 25 fps, frame i at 0.04·i s, frames 3, 8, ... without a face.
TEST(LandmarkPlayback, FaceAtIsTheNearestFrameWithinHalfAFrame)
{
    const hf::LandmarkTrack t = sampleTrack(10);
    const auto indexAt = [&](double time) {
        const hf::LandmarkFrame* f = hf::faceAt(t, time);
        return f ? f->index : -1;
    };
    EXPECT_EQ(indexAt(0.0), 0);
    EXPECT_EQ(indexAt(0.05), 1);    // 0.04 is 10 ms away, 0.08 30 ms
    EXPECT_EQ(indexAt(0.0601), 2);  // just past the midpoint
    EXPECT_EQ(indexAt(-0.02), 0);   // half a frame before the first
    EXPECT_EQ(indexAt(-0.0201), -1);
    EXPECT_EQ(indexAt(0.38), 9);    // half a frame after the last
    EXPECT_EQ(indexAt(0.3801), -1);
    EXPECT_EQ(indexAt(0.12), -1);   // the nearest frame (3) has no face
    EXPECT_EQ(indexAt(0.139), -1);  // ... and it stays the nearest: frame 4 is not taken
    EXPECT_EQ(indexAt(0.141), 4);
    hf::LandmarkTrack lost = t;
    lost.frames[5].points(30, 0) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(hf::faceAt(lost, 0.2), nullptr);  // a face with a non-finite point
    EXPECT_EQ(hf::faceAt(hf::LandmarkTrack{}, 0.0), nullptr);
    // Half a frame follows the file's rate: at 30000/1001 fps it is 16.68 ms.
    hf::LandmarkTrack ntsc = t;
    ntsc.fpsNum = 30000;
    ntsc.fpsDen = 1001;
    for (size_t i = 0; i < ntsc.frames.size(); ++i) ntsc.frames[i].time = double(i) * 1001 / 30000;
    EXPECT_NE(hf::faceAt(ntsc, 0.0166), nullptr);
    EXPECT_EQ(hf::faceAt(ntsc, -0.0168), nullptr);
}

TEST(LandmarkPlayback, RescaleMapsPixelCentresOntoPixelCentres)
{
    hf::Landmarks p = sampleTrack(1).frames[0].points;
    const hf::Landmarks q = hf::rescaleLandmarks(p, 360, 288, 720, 432);
    for (int i = 0; i < hf::kNumLandmarks; ++i) {
        EXPECT_DOUBLE_EQ(q(i, 0), (p(i, 0) + 0.5) * 2.0 - 0.5);
        EXPECT_DOUBLE_EQ(q(i, 1), (p(i, 1) + 0.5) * 1.5 - 0.5);
    }
    // The top-left pixel's edge (-0.5) stays the edge; the same size is the identity.
    p(0, 0) = p(0, 1) = -0.5;
    EXPECT_DOUBLE_EQ(hf::rescaleLandmarks(p, 360, 288, 90, 72)(0, 0), -0.5);
    EXPECT_EQ(hf::rescaleLandmarks(p, 360, 288, 360, 288), p);
    // An unknown size (0 in the file) leaves the points alone.
    EXPECT_EQ(hf::rescaleLandmarks(p, 0, 0, 720, 576), p);
}

TEST(LandmarkPlayback, KeepLastPassDropsFramesBeforeTheLastSeek)
{
    hf::LandmarkTrack t = sampleTrack(6);       // 0 .. 0.20 s
    hf::LandmarkTrack once = t;
    hf::keepLastPass(once);
    ASSERT_EQ(once.frames.size(), 6u);          // no seek: unchanged
    for (const double s : {0.08, 0.12, 0.0, 0.04}) {  // seek back to 0.08 s, then to 0
        hf::LandmarkFrame f = t.frames[0];
        f.time = s;
        f.index = 99;
        t.frames.push_back(f);
    }
    hf::keepLastPass(t);
    ASSERT_EQ(t.frames.size(), 2u);
    EXPECT_DOUBLE_EQ(t.frames[0].time, 0.0);
    EXPECT_DOUBLE_EQ(t.frames[1].time, 0.04);
    EXPECT_EQ(t.frames[0].index, 0);
    EXPECT_EQ(t.frames[1].index, 1);
}

TEST(Text, SplitCommasKeepsOrSkipsEmptyFields)
{
    using V = std::vector<std::string>;
    EXPECT_EQ(hf::splitCommas("mouth,eye_l,eye_r"), (V{"mouth", "eye_l", "eye_r"}));
    EXPECT_EQ(hf::splitCommas("a b, c"), (V{"a b", " c"}));  // no trimming
    EXPECT_EQ(hf::splitCommas(""), (V{""}));
    EXPECT_EQ(hf::splitCommas("a,,b,"), (V{"a", "", "b", ""}));
    EXPECT_EQ(hf::splitCommas(",a"), (V{"", "a"}));
    EXPECT_EQ(hf::splitCommas("", hf::EmptyFields::Skip), V{});
    EXPECT_EQ(hf::splitCommas(",a,,b,", hf::EmptyFields::Skip), (V{"a", "b"}));
    EXPECT_EQ(hf::splitCommas(",,", hf::EmptyFields::Skip), V{});
}

TEST(Paths, AtomicWriteLeavesOldFileOnFailure)
{
    const auto dir = hf::test::scratchDir("atomic");
    const auto path = dir + "/f.txt";
    hf::writeTextAtomically(path, "old");
    EXPECT_THROW(hf::writeAtomically(path,
                                     [](const std::string& tmp) {
                                         std::ofstream(tmp) << "half-written";
                                         throw hf::IoError("simulated failure");
                                     }),
                 hf::IoError);
    EXPECT_EQ(hf::readTextFile(path), "old");
    // No temporary left behind.
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) n += e.is_regular_file();
    EXPECT_EQ(n, 1);
    EXPECT_THROW(hf::writeTextAtomically("/nonexistent/dir/f.txt", "x"), hf::IoError);
}

TEST(Paths, ReadOnlyFoldersAreNotWritableEvenForRoot)
{
    const auto dir = hf::test::scratchDir("readonly");
    EXPECT_TRUE(hf::isWritableDir(dir));
    std::filesystem::permissions(dir, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec |
                                          std::filesystem::perms::group_read | std::filesystem::perms::others_read);
    EXPECT_FALSE(hf::isWritableDir(dir));
    std::filesystem::permissions(dir, std::filesystem::perms::owner_all);
    EXPECT_FALSE(hf::isWritableDir(dir + "/missing"));
}

TEST(WordAlignment, GridTicksAreSecondsAndBadLinesNameTheirLine)
{
    const auto w = hf::parseWordAlignment("0 23750 sil\n23750 29500 bin\n\n53000 74500 sil\n", "a.align");
    ASSERT_EQ(w.size(), 3u);
    EXPECT_DOUBLE_EQ(w[0].end, 0.95);
    EXPECT_EQ(w[1].word, "bin");
    EXPECT_DOUBLE_EQ(w[2].start, 2.12);
    const auto fails = [](const std::string& text, const std::string& needle) {
        try {
            hf::parseWordAlignment(text, "a.align");
            ADD_FAILURE() << "accepted: " << text;
        } catch (const hf::FormatError& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    fails("0 100 sil\n100 50 bin\n", "a.align:2:");
    fails("0 100 sil\n50 150 bin\n", "a.align:2:");
    fails("0 1.5 sil\n", "a.align:1:");
    fails("0 100 sil extra\n", "a.align:1:");
    EXPECT_THROW(hf::readWordAlignment("/nonexistent/x.align"), hf::IoError);
}

// The cache folder's name is fixed by FNV-1a's definition (not std::hash):
// the published test vectors of the 64-bit variant.
TEST(LandmarkCache, StableHashIsFnv1a64)
{
    EXPECT_EQ(hf::stableHash64(""), 0xcbf29ce484222325ull);
    EXPECT_EQ(hf::stableHash64("a"), 0xaf63dc4c8601ec8cull);
    EXPECT_EQ(hf::stableHash64("foobar"), 0x85944171f73967e8ull);
}

TEST(LandmarkCache, PathsFollowThePlaceAndTheCacheFolderIsTheClipFoldersHash)
{
    namespace fsys = std::filesystem;
    const std::string dir = hf::test::scratchDir("lm-cache-paths");
    const std::string corpus = dir + "/corpus";
    fsys::create_directories(corpus);
    const hf::ClipEntry clip{"bbaf2n", corpus + "/bbaf2n.mpg", ""};
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx",
                  static_cast<unsigned long long>(hf::stableHash64(fsys::weakly_canonical(corpus).string())));
    const std::string cached = hf::userCacheDir() + "/landmarks/" + hex + "/bbaf2n.landmarks";
    EXPECT_EQ(hf::landmarkPathFor(clip, {}), cached);
    EXPECT_TRUE(fsys::is_directory(fsys::path(cached).parent_path()));
    EXPECT_EQ(hf::landmarkPathFor(clip, {dir + "/out", false}), dir + "/out/bbaf2n.landmarks");
    EXPECT_EQ(hf::landmarkPathFor(clip, {{}, true}), corpus + "/bbaf2n.landmarks");
    const std::vector<std::string> known = hf::knownLandmarkPaths(clip);
    ASSERT_EQ(known.size(), 3u);
    EXPECT_EQ(known[0], cached);
    EXPECT_EQ(known[1], corpus + "/bbaf2n.landmarks");
    EXPECT_NE(known[2], cached);  // the older std::hash folder, still read
}

TEST(LandmarkCache, OnlyUpToDateFilesOfThisClipAndMethodAreTaken)
{
    namespace fsys = std::filesystem;
    const std::string dir = hf::test::scratchDir("lm-cache-fresh");
    const hf::ClipEntry clip{"bbaf2n", dir + "/bbaf2n.mpg", ""};
    std::ofstream(clip.videoPath) << "not a video";
    const std::string lm = dir + "/x.landmarks";
    hf::writeTextAtomically(lm, hf::formatLandmarkText(sampleTrack(6)));  // dlib and dsm frames
    const auto now = fsys::last_write_time(clip.videoPath);
    fsys::last_write_time(lm, now + std::chrono::seconds(5));

    ASSERT_TRUE(hf::cachedTrack(lm, clip, "").has_value());
    EXPECT_EQ(hf::cachedTrack(lm, clip, "")->frames.size(), 6u);
    EXPECT_FALSE(hf::cachedTrack(lm, clip, "dlib").has_value());  // some faces came from dsm
    EXPECT_FALSE(hf::cachedTrack(dir + "/missing.landmarks", clip, "").has_value());

    fsys::last_write_time(lm, now - std::chrono::seconds(5));  // older than the clip
    EXPECT_FALSE(hf::cachedTrack(lm, clip, "").has_value());
    fsys::last_write_time(lm, now + std::chrono::seconds(5));

    const hf::ClipEntry other{"bbaf3n", dir + "/bbaf3n.mpg", ""};
    std::ofstream(other.videoPath) << "another";
    fsys::last_write_time(other.videoPath, now);
    EXPECT_FALSE(hf::cachedTrack(lm, other, "").has_value());  // the file is about bbaf2n.mpg

    hf::LandmarkTrack manual = sampleTrack(6);
    for (auto& f : manual.frames)
        if (f.hasFace() && f.method == "dsm") f.method = "manual";
    hf::writeTextAtomically(lm, hf::formatLandmarkText(manual));
    fsys::last_write_time(lm, now + std::chrono::seconds(5));
    EXPECT_TRUE(hf::cachedTrack(lm, clip, "dlib").has_value());  // hand-corrected frames count as any method

    hf::writeTextAtomically(lm, "garbage\n");
    fsys::last_write_time(lm, now + std::chrono::seconds(5));
    EXPECT_FALSE(hf::cachedTrack(lm, clip, "").has_value());  // unreadable: tracked again
}

TEST(LandmarkCache, KnownTrackFindsTheFileOfTheOlderCacheFolder)
{
    namespace fsys = std::filesystem;
    const std::string dir = hf::test::scratchDir("lm-cache-legacy");
    const hf::ClipEntry clip{"bbaf2n", dir + "/bbaf2n.mpg", ""};
    std::ofstream(clip.videoPath) << "not a video";
    EXPECT_FALSE(hf::knownTrack(clip).has_value());
    const std::string legacy = hf::knownLandmarkPaths(clip)[2];
    fsys::create_directories(fsys::path(legacy).parent_path());
    hf::writeTextAtomically(legacy, hf::formatLandmarkText(sampleTrack(4)));
    fsys::last_write_time(legacy, fsys::last_write_time(clip.videoPath) + std::chrono::seconds(5));
    ASSERT_TRUE(hf::knownTrack(clip).has_value());
    EXPECT_EQ(hf::knownTrack(clip)->frames.size(), 4u);
}

namespace {
enum class Colour { Red, Green, Blue };
constexpr hf::EnumName<Colour> kColours[] = {{Colour::Red, "red"}, {Colour::Green, "green"}, {Colour::Blue, "blue"}};
}  // namespace

// One table prints and parses an enum; a wrong name is refused with every
// accepted name listed, in order.
TEST(EnumNames, OneTableNamesParsesAndListsTheChoices)
{
    EXPECT_STREQ(hf::enumName(kColours, Colour::Green), "green");
    EXPECT_STREQ(hf::enumName(kColours, static_cast<Colour>(7)), "red");
    EXPECT_EQ(hf::parseEnum(kColours, "blue", "colour"), Colour::Blue);
    EXPECT_EQ(hf::enumChoices(kColours), "red, green or blue");
    Colour c = Colour::Red;
    EXPECT_FALSE(hf::tryParseEnum(kColours, "Blue", c));  // names are exact
    EXPECT_EQ(c, Colour::Red);
    try {
        hf::parseEnum(kColours, "mauve", "colour");
        FAIL() << "no error";
    } catch (const hf::InvalidArgument& e) {
        EXPECT_STREQ(e.what(), "Unknown colour 'mauve' (use red, green or blue).");
    }
}
