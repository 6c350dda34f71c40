// Tests of the synthetic speaker (lib/synthetic): determinism, geometry of
// the exact landmarks, that the drawn pixels follow the landmarks, the
// speech-driven mouth, exact alignments, bounded head pose
// and the corpus layout.
#include "test_support.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/landmark_file.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/synthetic/corpus.hpp"
#include "hierface/synthetic/speaker.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>

using namespace hf;
using namespace hf::synthetic;

namespace {

bool haveEspeak()
{
    return !Espeak::findExecutable().empty();
}

#define REQUIRE_ESPEAK() HF_REQUIRE(haveEspeak(), "espeak-ng")

// A deterministic "speech" signal without espeak: tone bursts of varying
// level and brightness separated by silence.
std::vector<float> toneBursts(int rate, double seconds)
{
    std::vector<float> a(static_cast<size_t>(rate * seconds), 0.0f);
    const double bursts[][4] = {{0.5, 0.8, 0.3, 200.0}, {0.9, 1.3, 0.1, 2500.0}, {1.5, 1.7, 0.02, 800.0},
                                {1.9, 2.4, 0.25, 300.0}};
    for (const auto& b : bursts)
        for (size_t i = static_cast<size_t>(b[0] * rate); i < static_cast<size_t>(b[1] * rate); ++i)
            a[i] = static_cast<float>(b[2] * std::sin(2.0 * M_PI * b[3] * i / rate));
    return a;
}

SyntheticClip toneClip(SyntheticSpeaker& s, std::uint64_t seed)
{
    return s.makeClipFromAudio("bbaf2n", toneBursts(44100, 3.0), 44100, {{0, 75000, "sil"}}, seed);
}

double pearson(const std::vector<double>& a, const std::vector<double>& b)
{
    const double n = static_cast<double>(a.size());
    const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n, mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
    double sab = 0, saa = 0, sbb = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
    }
    return sab / std::sqrt(saa * sbb);
}

cv::Vec3d meanAround(const cv::Mat& img, cv::Point2d c, int r = 1)
{
    cv::Vec3d s(0, 0, 0);
    int n = 0;
    for (int y = -r; y <= r; ++y)
        for (int x = -r; x <= r; ++x) {
            const cv::Vec3b v = img.at<cv::Vec3b>(static_cast<int>(std::lround(c.y)) + y, static_cast<int>(std::lround(c.x)) + x);
            s += cv::Vec3d(v[0], v[1], v[2]);
            ++n;
        }
    return s / n;
}

cv::Point2d centroid(const Landmarks& p, int first, int last)
{
    cv::Point2d c(0, 0);
    for (int i = first; i <= last; ++i) c += cv::Point2d(p(i, 0), p(i, 1));
    return c / static_cast<double>(last - first + 1);
}

double brightness(const cv::Vec3d& v)
{
    return (v[0] + v[1] + v[2]) / 3.0;
}

}  // namespace

TEST(SyntheticRng, ReproducibleAndDistributed)
{
    Rng a(42), b(42), c(43);
    double sum = 0, sum2 = 0;
    bool differs = false;
    for (int i = 0; i < 20000; ++i) {
        const double x = a.normal();
        EXPECT_EQ(x, b.normal());
        differs |= x != c.normal();
        sum += x;
        sum2 += x * x;
    }
    EXPECT_TRUE(differs);
    EXPECT_NEAR(sum / 20000, 0.0, 0.03);
    EXPECT_NEAR(sum2 / 20000, 1.0, 0.04);
}

TEST(SyntheticSpeaker, SameSeedSameFramesDifferentSeedDifferent)
{
    SyntheticSpeaker s1(7), s2(7), s3(8);
    const SyntheticClip c1 = toneClip(s1, 99), c2 = toneClip(s2, 99), c3 = toneClip(s3, 100);
    ASSERT_EQ(c1.frames.size(), 75u);
    cv::Mat f1, f2, f3;
    for (int k : {0, 20, 60}) {
        EXPECT_TRUE(c1.frames[k].landmarks == c2.frames[k].landmarks);
        s1.renderFrame(c1, k, f1);
        s2.renderFrame(c2, k, f2);
        s3.renderFrame(c3, k, f3);
        EXPECT_EQ(cv::norm(f1, f2, cv::NORM_INF), 0.0) << "frame " << k;
        EXPECT_GT(cv::norm(f1, f3, cv::NORM_L1) / f1.total(), 3.0) << "frame " << k;
    }
    EXPECT_FALSE(c1.frames[30].landmarks == c3.frames[30].landmarks);
    // Sensor noise differs between frames even when the face does not move.
    FaceRenderer r(s1.model(), 7);
    const Landmarks m = s1.model().meanShape();
    const cv::Mat a = r.render(m, {}, {}, 1), b = r.render(m, {}, {}, 2);
    cv::Mat d;
    cv::absdiff(a, b, d);
    EXPECT_NEAR(cv::mean(d)[0], 2.0 * 2.0 / std::sqrt(M_PI), 0.5);  // E|N1-N2| for sigma 2
}

TEST(SyntheticSpeaker, LandmarksInsideFrameAndFace)
{
    SyntheticSpeaker s(3);
    const SyntheticClip c = toneClip(s, 5);
    const auto& arc = s.model().foreheadArc();
    for (const FrameTruth& f : c.frames) {
        const Landmarks& p = f.landmarks;
        std::vector<cv::Point2f> face;
        for (int i = 0; i <= 16; ++i) face.emplace_back(static_cast<float>(p(i, 0)), static_cast<float>(p(i, 1)));
        const Eigen::Matrix<double, 2, 3> a = s.model().poseMatrix(f.params.pose);
        const auto posedArc = transformPoints(a, arc);
        for (int k = 0; k < posedArc.rows(); ++k)
            face.emplace_back(static_cast<float>(posedArc(k, 0)), static_cast<float>(posedArc(k, 1)));
        for (int i = 0; i < kNumLandmarks; ++i) {
            ASSERT_GT(p(i, 0), 5.0);
            ASSERT_LT(p(i, 0), 355.0);
            ASSERT_GT(p(i, 1), 5.0);
            ASSERT_LT(p(i, 1), 283.0);
            if (i > 16) {
                ASSERT_GT(cv::pointPolygonTest(face, cv::Point2f(static_cast<float>(p(i, 0)), static_cast<float>(p(i, 1))), true), 3.0)
                    << "point " << i << " is not well inside the face";
            }
        }
        // Anatomy keeps its order: brows above eyes above nose tip above mouth above chin.
        EXPECT_LT(centroid(p, 17, 26).y, centroid(p, 36, 47).y);
        EXPECT_LT(centroid(p, 36, 47).y, p(33, 1));
        EXPECT_LT(p(33, 1), centroid(p, 48, 67).y);
        EXPECT_LT(centroid(p, 48, 67).y, p(8, 1));
    }
    // GRID-like size: about 150 px across the jaw, eye corners ~95 px apart.
    const Landmarks& m = s.model().meanShape();
    EXPECT_NEAR(m(16, 0) - m(0, 0), 146.0, 10.0);
    EXPECT_NEAR(eyeDistance(m), 94.0, 8.0);
}

TEST(SyntheticRenderer, InnerMouthDarkWhenOpenLipColouredWhenClosed)
{
    FaceModel model;
    FaceRenderer r(model, 11);
    FaceParams open;
    open.open = 0.8;
    FaceParams closed;
    const Landmarks po = model.shape(open), pc = model.shape(closed);
    const cv::Mat io = r.render(po, open.pose, {}, 1), ic = r.render(pc, closed.pose, {}, 1);
    const cv::Vec3d vo = meanAround(io, centroid(po, 60, 67)), vc = meanAround(ic, centroid(pc, 60, 67));
    EXPECT_LT(brightness(vo), 60.0) << vo;
    EXPECT_GT(brightness(vc), 70.0) << vc;
    EXPECT_GT(vc[2], vc[1] + 30.0) << "closed lips must be red, got BGR " << vc;
    EXPECT_GT(vc[2], vc[0] + 30.0) << vc;
    // Lip pixels lie between the outer and inner contour (upper lip middle).
    const cv::Point2d upperLip = 0.5 * (cv::Point2d(po(51, 0), po(51, 1)) + cv::Point2d(po(62, 0), po(62, 1)));
    const cv::Vec3d lip = meanAround(io, upperLip, 0);
    EXPECT_GT(lip[2], lip[1] + 30.0) << lip;
    // Skin just outside the outer lip is not lip red.
    const cv::Vec3d skin = meanAround(io, cv::Point2d(po(51, 0), po(51, 1) - 6.0), 1);
    EXPECT_LT(lip[1] - 0.0, skin[1] - 20.0) << "lip " << lip << " skin " << skin;
}

TEST(SyntheticRenderer, ClosedEyeShowsLidNotPupil)
{
    FaceModel model;
    FaceRenderer r(model, 4);
    FaceParams open, shut;
    shut.eyeClose[0] = shut.eyeClose[1] = 1.0;
    const Landmarks po = model.shape(open), ps = model.shape(shut);
    const cv::Mat io = r.render(po, {}, {}, 3), is = r.render(ps, {}, {}, 3);
    for (int b : {36, 42}) {
        const cv::Point2d c0(po(b, 0), po(b, 1)), c1(po(b + 3, 0), po(b + 3, 1));
        const cv::Point2d pupil = 0.5 * (c0 + c1) + cv::Point2d(0, -0.4);
        const cv::Point2d sclera = 0.8 * c0 + 0.2 * c1 + cv::Point2d(0, -0.5);
        EXPECT_LT(brightness(meanAround(io, pupil)), 60.0);
        EXPECT_GT(brightness(meanAround(io, sclera, 0)), 150.0);
        // Shut: where the pupil was there is skin above the lash line.
        const cv::Vec3d lid = meanAround(is, pupil + cv::Point2d(0, -3.0));
        EXPECT_GT(brightness(lid), 90.0) << lid;
        EXPECT_GT(lid[2], lid[0] + 25.0) << "closed lid must be skin coloured, got " << lid;
        // The eye region as a whole loses its white.
        const cv::Rect box(static_cast<int>(c0.x) + 2, static_cast<int>(po(b + 1, 1)), static_cast<int>(c1.x - c0.x) - 4,
                           static_cast<int>(po(b + 4, 1) - po(b + 1, 1)));
        cv::Mat wo, ws;
        cv::inRange(io(box), cv::Scalar(170, 170, 170), cv::Scalar(255, 255, 255), wo);
        cv::inRange(is(box), cv::Scalar(170, 170, 170), cv::Scalar(255, 255, 255), ws);
        EXPECT_GT(cv::countNonZero(wo), 8);
        EXPECT_EQ(cv::countNonZero(ws), 0);
    }
}

TEST(SyntheticDrive, MouthFollowsLoudnessButIsNotACopy)
{
    REQUIRE_ESPEAK();
    SyntheticSpeaker s(1);
    const SyntheticClip c = s.makeClip(sentenceFromId("bbaf2n"), 17);
    std::vector<double> open, loud;
    for (const auto& f : c.frames) {
        open.push_back(f.params.open);
        loud.push_back(std::max(-60.0, f.audio.loudnessDb));
    }
    const double r = pearson(open, loud);
    EXPECT_GT(r, 0.5);
    EXPECT_LT(r, 0.99);
    // Closed throughout the leading silence (anticipation starts 1-2 frames early).
    const int firstWord = static_cast<int>(c.align[1].start / 1000);
    ASSERT_GT(firstWord, 5);
    for (int k = 0; k + 2 < firstWord; ++k) EXPECT_EQ(c.frames[k].params.open, 0.0) << "frame " << k;
    // Rounding and width move too, and oppose each other.
    std::vector<double> round, width;
    for (const auto& f : c.frames) {
        round.push_back(f.params.round);
        width.push_back(f.params.width);
    }
    EXPECT_GT(*std::max_element(round.begin(), round.end()), 0.2);
    EXPECT_LT(pearson(round, width), 0.0);
}

TEST(SyntheticDrive, BlinksAndBrows)
{
    Rng rng(5);
    const int n = 25 * 60;
    const std::vector<double> b = blinkTrack(n, 25.0, rng);
    std::vector<int> peaks;
    for (int k = 0; k < n; ++k)
        if (b[k] == 1.0) peaks.push_back(k);
    ASSERT_GE(peaks.size(), 10u);
    ASSERT_LE(peaks.size(), 30u);
    for (size_t i = 1; i < peaks.size(); ++i) {
        EXPECT_GE(peaks[i] - peaks[i - 1], 50);
        EXPECT_LE(peaks[i] - peaks[i - 1], 150);
    }
    const int p = peaks[3];
    EXPECT_EQ(b[p - 3], 0.0);  // closes in 3 frames
    EXPECT_GT(b[p - 1], 0.0);
    EXPECT_GT(b[p + 6], 0.0);  // reopens over 7
    EXPECT_EQ(b[p + 7], 0.0);

    int raised = 0;
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
        Rng r(seed);
        const auto brows = browTrack(75, 25.0, {20, 40}, r);
        for (const auto& v : brows) {
            EXPECT_GE(v[0], 0.0);
            EXPECT_LE(v[0], 1.0);
        }
        raised += brows[26][0] > 0.4 || brows[46][0] > 0.4;
    }
    EXPECT_GT(raised, 5);
}

TEST(SyntheticDrive, PoseStaysWithinLimitsAndIsSmooth)
{
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
        Rng rng(seed);
        const auto poses = poseWalk(2500, 25.0, rng);
        double maxT = 0, maxR = 0;
        for (size_t k = 0; k < poses.size(); ++k) {
            const FacePose& p = poses[k];
            ASSERT_LT(std::abs(p.tx), 5.0);
            ASSERT_LT(std::abs(p.ty), 5.0);
            ASSERT_LT(std::abs(p.rotDeg), 3.0);
            maxT = std::max(maxT, std::abs(p.tx));
            maxR = std::max(maxR, std::abs(p.rotDeg));
            if (k) {
                EXPECT_LT(std::abs(p.tx - poses[k - 1].tx), 0.8);
                EXPECT_LT(std::abs(p.rotDeg - poses[k - 1].rotDeg), 0.5);
            }
        }
        EXPECT_GT(maxT, 2.0) << "the head should actually move";
        EXPECT_GT(maxR, 1.0);
    }
}

TEST(SyntheticSpeech, AlignmentIsExactAndMatchesTheId)
{
    REQUIRE_ESPEAK();
    SyntheticSpeaker s(2);
    Rng rng(3);
    const GridSentence g = randomSentence(rng);
    EXPECT_EQ(sentenceFromId(g.id()).words, g.words);
    const SyntheticClip c = s.makeClip(g, 44);
    EXPECT_EQ(c.id, g.id());
    ASSERT_EQ(c.audio.size(), 3u * 44100u);
    EXPECT_EQ(c.frames.size(), 75u);
    ASSERT_GE(c.align.size(), 8u);
    EXPECT_EQ(c.align.front().start, 0);
    EXPECT_EQ(c.align.front().word, "sil");
    EXPECT_EQ(c.align.back().end, 75000);
    EXPECT_EQ(c.align.back().word, "sil");
    std::vector<std::string> words;
    for (size_t i = 0; i < c.align.size(); ++i) {
        const AlignSegment& a = c.align[i];
        EXPECT_LT(a.start, a.end);
        if (i) {
            EXPECT_EQ(a.start, c.align[i - 1].end) << "gap before " << a.word;
        }
        const size_t s0 = static_cast<size_t>(a.start * 44100 / 25000), s1 = static_cast<size_t>(a.end * 44100 / 25000);
        EXPECT_EQ(s0 * 25000, static_cast<size_t>(a.start) * 44100) << "boundary off the sample grid";
        double e = 0;
        for (size_t k = s0; k < s1; ++k) e += static_cast<double>(c.audio[k]) * c.audio[k];
        const double rms = std::sqrt(e / (s1 - s0));
        if (a.word == "sil" || a.word == "sp") {
            EXPECT_LT(rms, 1e-6) << a.word << " at " << a.start;
        } else {
            words.push_back(a.word);
            EXPECT_GT(rms, 0.01) << a.word;
        }
    }
    EXPECT_EQ(words, std::vector<std::string>(g.words.begin(), g.words.end()));
    // Same seed, same speech.
    SyntheticSpeaker s2(2);
    const SyntheticClip c2 = s2.makeClip(g, 44);
    EXPECT_EQ(c2.audio, c.audio);
    EXPECT_EQ(formatAlign(c2.align), formatAlign(c.align));
}

TEST(SyntheticSpeech, IdsRejectNonGridSentences)
{
    EXPECT_THROW(sentenceFromId("xbaf2n"), InvalidArgument);
    EXPECT_THROW(sentenceFromId("bbaw2n"), InvalidArgument);
    EXPECT_THROW(sentenceFromId("bbaf2"), InvalidArgument);
    EXPECT_EQ(sentenceFromId("lrwz9s").text(), "lay red with z nine soon");
}

TEST(SyntheticCorpus, WritesGridLayoutWithTruthAndSplits)
{
    REQUIRE_ESPEAK();
    const std::string dir = test::scratchDir("synthetic_corpus");
    CorpusOptions o;
    o.clips = 10;
    o.seed = 9;
    int encoded = 0;
    // A stand-in encoder: the real one lives on the GStreamer side.
    const ClipEncoder enc = [&](const std::string& path, SyntheticSpeaker& sp, const SyntheticClip& clip) {
        cv::Mat f;
        sp.renderFrame(clip, static_cast<int>(clip.frames.size()) - 1, f);
        writeTextAtomically(path, "frames " + std::to_string(clip.frames.size()) + "\n");
        ++encoded;
    };
    long progressCalls = 0;
    const CorpusSummary s = writeCorpus(dir, o, enc, [&](long done, long total, const std::string&) {
        ++progressCalls;
        EXPECT_EQ(total, 10);
        EXPECT_EQ(done, progressCalls);
    });
    EXPECT_EQ(encoded, 10);
    EXPECT_EQ(progressCalls, 10);
    ASSERT_EQ(s.ids.size(), 10u);
    EXPECT_EQ(std::set<std::string>(s.ids.begin(), s.ids.end()).size(), 10u);
    std::vector<std::string> sorted = s.ids;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(readTextFile(dir + "/splits/test.txt"), sorted[9] + "\n");
    EXPECT_EQ(s.train, 9);
    for (const auto& id : s.ids) {
        EXPECT_TRUE(std::filesystem::exists(dir + "/video/" + id + ".mpg"));
        const LandmarkTrack t = readLandmarkFile(dir + "/truth/" + id + ".landmarks");
        ASSERT_EQ(t.frames.size(), 75u);
        EXPECT_EQ(t.frames[10].method, "truth");
        EXPECT_EQ(t.frames[10].confidence, 1.0);
        EXPECT_EQ(t.clip, id + ".mpg");
        const std::string align = readTextFile(dir + "/align/" + id + ".align");
        EXPECT_EQ(align.rfind("75000 sil\n"), align.size() - 10);
        const std::string csv = readTextFile(dir + "/truth/" + id + ".params.csv");
        EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 76);
        EXPECT_EQ(csv.rfind("frame,time,open,", 0), 0u);
    }
    const std::string readme = readTextFile(dir + "/README.md");
    EXPECT_NE(readme.find("seed 9"), std::string::npos);
    // Same seed again: identical truth.
    const std::string dir2 = test::scratchDir("synthetic_corpus2");
    CorpusOptions o2 = o;
    o2.clips = 2;
    writeCorpus(dir2, o2, enc);
    EXPECT_EQ(readTextFile(dir2 + "/truth/" + s.ids[1] + ".landmarks"), readTextFile(dir + "/truth/" + s.ids[1] + ".landmarks"));
    EXPECT_THROW(writeCorpus("/proc/hierface-not-writable", o2, enc), IoError);
}
