// Tests for the DSM tracker in lib/track (thesis §4.3): options, training,
// accuracy on the synthetic speaker, recovery from perturbed starts,
// confidence, save/load and the no-allocation search; dlib detection at
// every frame size and the long-footage decisions (footage_track.hpp:
// gap bridging, turn fades, cuts, the main face).
#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/synthetic/rng.hpp"
#include "hierface/synthetic/speaker.hpp"
#include "hierface/track/clip_tracking.hpp"
#include "hierface/track/dsm_tracker.hpp"
#include "hierface/track/footage_track.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include "synthetic_tracking.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include "alloc_counter.hpp"

namespace hf::track {
namespace {

namespace syn = hf::synthetic;

// Babble clips of the synthetic speaker (tests/common/synthetic_tracking).
using Clip = hf::test::TrackingClip;

double meanError(const Landmarks& a, const Landmarks& b, int first = 0, int last = kNumLandmarks - 1)
{
    double s = 0.0;
    for (int i = first; i <= last; ++i) s += (a.row(i) - b.row(i)).norm();
    return s / (last - first + 1);
}

// Two training clips (every third frame, 50 frames in all) and a third,
// held-out clip to track; the model is trained once with default options.
class DsmSynthetic : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        hf::test::TrackingSet set = hf::test::syntheticTrackingSet();
        trainGray_ = new std::vector<cv::Mat>(std::move(set.trainGray));
        trainTruth_ = new std::vector<Landmarks>(std::move(set.trainTruth));
        test_ = new Clip(std::move(set.test));
        model_ = new DsmModel(DsmModel::train(*trainGray_, *trainTruth_, DsmOptions{}));
    }
    static void TearDownTestSuite()
    {
        delete model_;
        delete test_;
        delete trainTruth_;
        delete trainGray_;
    }

    static std::vector<cv::Mat>* trainGray_;
    static std::vector<Landmarks>* trainTruth_;
    static Clip* test_;
    static DsmModel* model_;
};

std::vector<cv::Mat>* DsmSynthetic::trainGray_ = nullptr;
std::vector<Landmarks>* DsmSynthetic::trainTruth_ = nullptr;
Clip* DsmSynthetic::test_ = nullptr;
DsmModel* DsmSynthetic::model_ = nullptr;

TEST(DsmOptions, ValidateNamesTheBadField)
{
    DsmOptions o;
    EXPECT_NO_THROW(o.validate());
    o.patchSize = 10;
    EXPECT_THROW(o.validate(), InvalidArgument);
    o = DsmOptions{};
    o.starts = -1;
    EXPECT_THROW(o.validate(), InvalidArgument);
    o = DsmOptions{};
    o.regions = {"mouth", "jaw"};  // leaves brows, eyes and nose uncovered
    try {
        o.validate();
        FAIL() << "uncovered points accepted";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("cover"), std::string::npos) << e.what();
    }
    o = DsmOptions{};
    o.regions.push_back("forehead");
    EXPECT_THROW(o.validate(), InvalidArgument);
    o = DsmOptions{};
    o.regions.push_back("mouth");
    EXPECT_THROW(o.validate(), InvalidArgument);
}

TEST_F(DsmSynthetic, TrainRejectsBadInput)
{
    const std::vector<cv::Mat> few(trainGray_->begin(), trainGray_->begin() + 3);
    const std::vector<Landmarks> fewTruth(trainTruth_->begin(), trainTruth_->begin() + 3);
    EXPECT_THROW(DsmModel::train(few, fewTruth, DsmOptions{}), DataError);
    std::vector<Landmarks> shifted(trainTruth_->begin(), trainTruth_->begin() + 10);
    const std::vector<cv::Mat> ten(trainGray_->begin(), trainGray_->begin() + 10);
    shifted[4].col(0).array() += 1000.0;  // off the frame
    EXPECT_THROW(DsmModel::train(ten, shifted, DsmOptions{}), DataError);
    std::vector<cv::Mat> colour = ten;
    cv::cvtColor(ten[2], colour[2], cv::COLOR_GRAY2BGR);
    EXPECT_THROW(DsmModel::train(colour, std::vector<Landmarks>(trainTruth_->begin(), trainTruth_->begin() + 10),
                                 DsmOptions{}),
                 InvalidArgument);
    EXPECT_THROW(DsmTracker{DsmModel{}}, InvalidArgument);
}

TEST_F(DsmSynthetic, TracksHeldOutClipWithinTargets)
{
    ASSERT_LE(model_->trainingFrames(), 50);
    DsmTracker tracker(*model_);
    Landmarks current = test_->truth[0];
    double mouth = 0.0, all = 0.0, held = 0.0;
    double region[7] = {0, 0, 0, 0, 0, 0, 0};
    const int frames = static_cast<int>(test_->gray.size()) - 1;
    for (int f = 1; f <= frames; ++f) {
        const TrackResult r = tracker.track(test_->gray[static_cast<size_t>(f)], current);
        current = r.points;
        ASSERT_EQ(r.regions.size(), model_->options().regions.size());
        const Landmarks& t = test_->truth[static_cast<size_t>(f)];
        mouth += meanError(r.points, t, 48, 67);
        all += meanError(r.points, t);
        held += meanError(test_->truth[0], t, 48, 67);
        int g = 0;
        for (const LandmarkRegion& lr : ibug68Regions()) region[g++] += meanError(r.points, t, lr.first, lr.last);
    }
    mouth /= frames;
    all /= frames;
    held /= frames;
    int g = 0;
    for (const LandmarkRegion& lr : ibug68Regions()) RecordProperty(lr.name, std::to_string(region[g++] / frames));
    std::printf("mean error px: mouth %.3f, all %.3f (holding frame 0: mouth %.3f)\n", mouth, all, held);
    // The clip really moves: holding frame 0 would be far off.
    EXPECT_GT(held, 3.0);
    EXPECT_LE(mouth, 1.0);
    EXPECT_LE(all, 1.5);
}

TEST_F(DsmSynthetic, ConvergesBackFromPerturbedStarts)
{
    DsmTracker tracker(*model_);
    std::mt19937_64 rng(9);
    std::normal_distribution<double> pointNoise(0.0, 1.5);
    std::uniform_real_distribution<double> shift(-4.0, 4.0);
    double before = 0.0, after = 0.0;
    int n = 0;
    for (size_t f = 5; f < test_->gray.size(); f += 10) {
        Landmarks start = test_->truth[f];
        const Eigen::RowVector2d global(shift(rng), shift(rng));
        for (int i = 0; i < kNumLandmarks; ++i)
            start.row(i) += global + Eigen::RowVector2d(pointNoise(rng), pointNoise(rng));
        tracker.reset();
        const TrackResult r = tracker.track(test_->gray[f], start);
        before += meanError(start, test_->truth[f]);
        after += meanError(r.points, test_->truth[f]);
        EXPECT_LT(meanError(r.points, test_->truth[f], 48, 67), 1.5) << "frame " << f;
        ++n;
    }
    before /= n;
    after /= n;
    std::printf("perturbed start: mean error %.3f px -> %.3f px\n", before, after);
    EXPECT_GT(before, 3.0);
    EXPECT_LT(after, 1.0);
}

// The modified DSM of §4.3.2: when the previous frame's shape is far from
// the current one (closed mouth -> wide open), the k-means starts rescue
// the search where a single start from the previous frame gets stuck.
TEST_F(DsmSynthetic, KMeansStartsRescueLargeShapeChanges)
{
    size_t openest = 0, closest = 0;
    for (size_t f = 0; f < test_->open.size(); ++f) {
        if (test_->open[f] > test_->open[openest]) openest = f;
        if (test_->open[f] < test_->open[closest]) closest = f;
    }
    ASSERT_GT(test_->open[openest] - test_->open[closest], 0.5);
    DsmOptions single;
    single.starts = 0;
    const DsmModel noStarts = DsmModel::train(*trainGray_, *trainTruth_, single);
    DsmTracker withK(*model_), withoutK(noStarts);
    double errK = 0.0, err0 = 0.0;
    int winsByStart = 0;
    for (auto [from, to] : {std::pair<size_t, size_t>{closest, openest}, {openest, closest}}) {
        // The other frame's mouth, moved onto this frame's mouth position.
        Landmarks start = test_->truth[to];
        const Eigen::RowVector2d shift =
            test_->truth[to].middleRows(48, 20).colwise().mean() - test_->truth[from].middleRows(48, 20).colwise().mean();
        for (int i = 48; i < 68; ++i) start.row(i) = test_->truth[from].row(i) + shift;
        const TrackResult a = withK.track(test_->gray[to], start);
        const TrackResult b = withoutK.track(test_->gray[to], start);
        errK += meanError(a.points, test_->truth[to], 48, 67);
        err0 += meanError(b.points, test_->truth[to], 48, 67);
        winsByStart += a.regions[0].winningStart > 0;
        std::printf("mouth %zu -> %zu: error %.3f px with k-means starts, %.3f px without (start %.3f px)\n", from, to,
                    meanError(a.points, test_->truth[to], 48, 67), meanError(b.points, test_->truth[to], 48, 67),
                    meanError(start, test_->truth[to], 48, 67));
    }
    // A model without start shapes saves and loads too.
    const std::string path = hf::test::scratchDir("dsm-nostarts") + "/m.hface";
    {
        io::ModelWriter w = io::ModelWriter::create(path);
        noStarts.save(w);
        w.commit();
    }
    for (const DsmRegionInfo& ri : DsmModel::load(io::ModelReader(path)).regionInfo()) EXPECT_EQ(ri.starts, 0);
    for (const DsmRegionInfo& ri : model_->regionInfo()) EXPECT_EQ(ri.starts, 3) << ri.name;
    EXPECT_LT(errK, 2.0);
    EXPECT_GE(winsByStart, 1);
    EXPECT_LT(errK, err0);
}

TEST_F(DsmSynthetic, ConfidenceSeparatesFaceFromNoise)
{
    DsmTracker tracker(*model_);
    const TrackResult good = tracker.track(test_->gray[10], test_->truth[10]);
    EXPECT_GT(good.confidence, 0.7);
    for (const RegionTrackResult& r : good.regions) {
        EXPECT_GE(r.confidence, good.confidence);
        EXPECT_GT(r.evaluations, 0);
    }
    cv::Mat noise(test_->gray[10].size(), CV_8UC1);
    cv::randu(noise, 0, 255);
    tracker.reset();
    const TrackResult bad = tracker.track(noise, test_->truth[10]);
    EXPECT_LT(bad.confidence, 0.2);
    EXPECT_GT(bad.error, good.error * 5.0);
}

void expectFormatError(const std::string& path, const std::string& needle)
{
    try {
        DsmModel::load(io::ModelReader(path));
        ADD_FAILURE() << "loading " << path << " should fail mentioning '" << needle << "'";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
}

TEST_F(DsmSynthetic, SaveLoadGivesIdenticalResults)
{
    const std::string path = hf::test::scratchDir("dsm") + "/speaker.hface";
    {
        io::ModelWriter w = io::ModelWriter::create(path);
        model_->save(w);
        w.commit();
    }
    const io::ModelReader reader(path);
    const DsmModel loaded = DsmModel::load(reader);
    EXPECT_EQ(loaded.trainingFrames(), model_->trainingFrames());
    EXPECT_EQ(loaded.options().regions, model_->options().regions);
    EXPECT_EQ(loaded.options().patchSize, model_->options().patchSize);
    DsmTracker a(*model_), b(loaded);
    Landmarks pa = test_->truth[0], pb = test_->truth[0];
    for (size_t f = 1; f < 15; ++f) {
        const TrackResult ra = a.track(test_->gray[f], pa);
        const TrackResult rb = b.track(test_->gray[f], pb);
        ASSERT_TRUE(ra.points == rb.points) << "frame " << f;
        ASSERT_EQ(ra.error, rb.error);
        ASSERT_EQ(ra.confidence, rb.confidence);
        pa = ra.points;
        pb = rb.points;
    }
    // Re-saving the loaded model loads to the same results again, and a
    // profile model of the wrong size is refused on load.
    {
        io::ModelWriter w = io::ModelWriter::update(path);
        w.writeVector("/tracker/regions/mouth/profile/mean", Eigen::VectorXd::Zero(17), true);
        w.commit();
    }
    expectFormatError(path, "profile/mean");
    {
        io::ModelWriter w = io::ModelWriter::update(path);
        loaded.save(w);
        w.commit();
    }
    const DsmModel again = DsmModel::load(io::ModelReader(path));
    DsmTracker c(again);
    EXPECT_TRUE(c.track(test_->gray[1], test_->truth[0]).points == DsmTracker(*model_).track(test_->gray[1], test_->truth[0]).points);
    {
        io::ModelWriter w = io::ModelWriter::update(path);
        w.setAttribute("/tracker", "format_version", static_cast<std::int64_t>(99));
        w.commit();
    }
    expectFormatError(path, "version 99");
}

#if HF_CAN_COUNT_ALLOCS
TEST_F(DsmSynthetic, SearchDoesNotAllocatePerEvaluation)
{
    DsmTracker tracker(*model_);
    TrackResult r = tracker.track(test_->gray[1], test_->truth[0]);  // sizes every buffer
    Landmarks current = r.points;
    long evaluations = 0;
    gAllocs = 0;
    gCountAllocs = true;
    for (size_t f = 2; f < 6; ++f) {
        r = tracker.track(test_->gray[f], current);
        current = r.points;
        for (const RegionTrackResult& rr : r.regions) evaluations += rr.evaluations;
    }
    gCountAllocs = false;
    // The result's region list is allocated per frame; nothing per evaluation.
    EXPECT_GT(evaluations, 1000);
    EXPECT_LT(gAllocs.load(), 4 * 40) << gAllocs.load() << " allocations for " << evaluations << " evaluations";
}
#endif

TEST_F(DsmSynthetic, RejectsBadFrames)
{
    DsmTracker tracker(*model_);
    cv::Mat colour;
    cv::cvtColor(test_->gray[1], colour, cv::COLOR_GRAY2BGR);
    EXPECT_THROW(tracker.track(colour, test_->truth[0]), InvalidArgument);
    Landmarks bad = test_->truth[0];
    bad(3, 1) = std::nan("");
    EXPECT_THROW(tracker.track(test_->gray[1], bad), InvalidArgument);
}

}  // namespace
}  // namespace hf::track

namespace hf::track {
namespace {

// Blank frames with chosen times and concealed (corrupted) frames; the last
// frame's decoding can be made to fail.
class ScriptedFrames : public FrameSource {
public:
    std::vector<double> pts;
    std::vector<bool> corrupted;
    int failAt = -1;
    bool next(cv::Mat& bgr, double& t, bool& bad) override
    {
        if (k_ == failAt) throw std::runtime_error("decoder gave up");
        if (k_ >= int(pts.size())) return false;
        bgr = cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 120, 150));
        t = pts[size_t(k_)];
        bad = corrupted[size_t(k_)];
        ++k_;
        return true;
    }

private:
    int k_ = 0;
};

}  // namespace

TEST(ClipTracking, FramesWithoutATimeGoOnTheGridAndConcealedFramesHoldNoFace)
{
    LandmarkTracker tracker{TrackerOptions{}};
    ScriptedFrames src;
    src.pts = {-1.0, 0.04, 1e300, 0.12};  // two frames without a time
    src.corrupted = {true, false, false, false};
    std::vector<int> seen;
    const LandmarkTrack t = trackClip(src, {"c.mpg", "/d/c.mpg", 64, 48, 25.0}, tracker, nullptr,
                                      [&](cv::Mat& bgr, double pts, const LandmarkFrame& f) {
                                          EXPECT_EQ(bgr.cols, 64);
                                          EXPECT_NEAR(pts, f.time, 1e-12);
                                          seen.push_back(f.index);
                                      });
    EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3}));
    ASSERT_EQ(t.frames.size(), 4u);
    EXPECT_EQ(t.clip, "c.mpg");
    EXPECT_EQ(t.fpsNum, 25);
    EXPECT_EQ(t.fpsDen, 1);
    EXPECT_DOUBLE_EQ(t.frames[0].time, 0.0);
    EXPECT_DOUBLE_EQ(t.frames[2].time, 2 / 25.0);
    for (const auto& f : t.frames) EXPECT_FALSE(f.hasFace());  // blank frames, no face
}

TEST(ClipTracking, ACachedTrackIsTakenOverWithoutTracking)
{
    LandmarkTracker tracker{TrackerOptions{}};
    LandmarkTrack cached;
    cached.clip = "c.mpg";
    for (int i = 0; i < 3; ++i) {
        LandmarkFrame f;
        f.index = 10 + i;  // renumbered for the caller's view
        f.time = 0.04 * i;
        f.method = "manual";
        f.confidence = 1.0;
        f.points.setConstant(5.0 + i);  // a "face" on a blank frame: only a cache gives it
        cached.frames.push_back(f);
    }
    ScriptedFrames src;
    src.pts = {0.0, 0.04, 0.08};
    src.corrupted = {false, false, false};
    std::vector<LandmarkFrame> seen;
    const LandmarkTrack t = trackClip(src, {"c.mpg", "", 64, 48, 29.97}, tracker, &cached,
                                      [&](cv::Mat&, double, const LandmarkFrame& f) { seen.push_back(f); });
    ASSERT_EQ(seen.size(), 3u);
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(seen[size_t(i)].index, i);
        EXPECT_TRUE(seen[size_t(i)].hasFace());
        EXPECT_DOUBLE_EQ(seen[size_t(i)].points(0, 0), 5.0 + i);
    }
    EXPECT_EQ(t.frames.size(), 3u);
    EXPECT_EQ(t.frames[1].index, 11);  // the cached track itself comes back
    int num = 0, den = 0;
    frameRateFraction(29.97, num, den);
    EXPECT_EQ(num, 29970);
    EXPECT_EQ(den, 1000);
}

TEST(ClipTracking, AFailingFrameNamesTheClipAndTheFrame)
{
    LandmarkTracker tracker{TrackerOptions{}};
    ScriptedFrames src;
    src.pts = {0.0, 0.04, 0.08};
    src.corrupted = {false, false, false};
    src.failAt = 2;
    try {
        trackClip(src, {"c.mpg", "/data/c.mpg", 64, 48, 25.0}, tracker, nullptr, {});
        FAIL() << "no error";
    } catch (const DataError& e) {
        EXPECT_NE(std::string(e.what()).find("/data/c.mpg frame 2: decoder gave up"), std::string::npos) << e.what();
    }
}

namespace {

// ---- dlib at every frame size (issue 21) --------------------------------

// One synthetic-speaker frame (360×288) and its landmarks.
struct SpeakerFrame {
    cv::Mat bgr;
    Landmarks truth;
    SpeakerFrame()
    {
        syn::SpeakerOptions o;
        o.render.width = 360;
        o.render.height = 288;
        syn::SyntheticSpeaker speaker(21, o);
        std::vector<float> audio(16000, 0.0f);
        const syn::SyntheticClip clip = speaker.makeClipFromAudio("still", audio, 16000, {{0, 25000, "sil"}}, 4);
        speaker.renderFrame(clip, 3, bgr);
        truth = clip.frames[3].landmarks;
    }
};

// The frame scaled by `s` and placed at `at` on a grey canvas of `size`;
// the truth moved with it (pixel centres: x' = s (x + 0.5) - 0.5 + at).
void scaled(const SpeakerFrame& f, double s, cv::Size size, cv::Point at, cv::Mat& gray, Landmarks& truth)
{
    cv::Mat g, big;
    cv::cvtColor(f.bgr, g, cv::COLOR_BGR2GRAY);
    cv::resize(g, big, cv::Size(int(std::lround(g.cols * s)), int(std::lround(g.rows * s))), 0, 0,
               s > 1 ? cv::INTER_CUBIC : cv::INTER_AREA);
    gray = cv::Mat(size, CV_8UC1, cv::Scalar(90));
    const cv::Rect r = cv::Rect(at, big.size()) & cv::Rect(cv::Point(), size);
    big(cv::Rect(r.tl() - at, r.size())).copyTo(gray(r));
    truth = (s * (f.truth.array() + 0.5) - 0.5).matrix();
    truth.col(0).array() += at.x;
    truth.col(1).array() += at.y;
}

double interocularOf(const Landmarks& p) { return (p.row(45) - p.row(36)).norm(); }

struct SizeCase {
    const char* name;
    double scale;
    cv::Size size;
    cv::Point at;
};

class DlibAtEverySize : public ::testing::TestWithParam<SizeCase> {};

// The face is found and its inner points placed (at full resolution) about
// as well, relative to the face's size, as at the speaker's own size.
TEST_P(DlibAtEverySize, FindsAndFitsTheFace)
{
    static const SpeakerFrame f;
    const SizeCase& c = GetParam();
    cv::Mat gray;
    Landmarks truth;
    scaled(f, c.scale, c.size, c.at, gray, truth);
    DlibLandmarker dlib;
    const DlibResult r = dlib.process(gray);
    ASSERT_TRUE(r.found) << c.name;
    EXPECT_TRUE(r.detected);
    ASSERT_EQ(r.faces.size(), 1u);
    const double unit = interocularOf(truth);  // about 0.4 of the face's width
    EXPECT_LT(meanError(r.points, truth, 27, 67) / unit, 0.12) << c.name;
    EXPECT_GT(r.confidence, 0.7);
}

INSTANTIATE_TEST_SUITE_P(
    Sizes, DlibAtEverySize,
    ::testing::Values(SizeCase{"native", 1.0, {360, 288}, {0, 0}},
                      // 1080p, face about 400 px: found on the reduced frame.
                      SizeCase{"hd1080", 3.75, {1920, 1080}, {285, 0}},
                      // 1080p with a face too small for the reduced frame (about
                      // 110 px): found by the full-resolution retry.
                      SizeCase{"hd1080SmallFace", 1.0, {1920, 1080}, {1200, 600}},
                      // 180×144: a face of about 55 px, found doubled.
                      SizeCase{"small", 0.5, {180, 144}, {0, 0}}),
    [](const ::testing::TestParamInfo<SizeCase>& i) { return std::string(i.param.name); });

TEST(DlibDetection, OptionsAreValidated)
{
    DlibOptions o;
    o.detectSize = 100;
    EXPECT_THROW(o.validate(), InvalidArgument);
    o.detectSize = 0;
    EXPECT_NO_THROW(o.validate());
    o.smallFrameSize = -1;
    EXPECT_THROW(o.validate(), InvalidArgument);
}

// Two faces: the larger by default, the other when it is preferred, none
// when the preferred box is empty of faces.
TEST(DlibDetection, PreferredFaceIsFollowed)
{
    static const SpeakerFrame f;
    cv::Mat a, b;
    Landmarks ta, tb;
    scaled(f, 2.5, {1280, 720}, {0, 0}, a, ta);
    scaled(f, 1.0, {1280, 720}, {950, 400}, b, tb);
    cv::Mat both = a.clone();
    b(cv::Rect(950, 400, 330, 288)).copyTo(both(cv::Rect(950, 400, 330, 288)));
    DlibLandmarker dlib;
    DlibResult r = dlib.process(both);
    ASSERT_TRUE(r.found);
    EXPECT_EQ(r.faces.size(), 2u);
    EXPECT_LT(meanError(r.points, ta, 27, 67), 0.12 * interocularOf(ta));
    dlib.reset();
    dlib.setPreferredFace(cv::Rect2d(1050, 450, 150, 150));
    r = dlib.process(both);
    ASSERT_TRUE(r.found);
    EXPECT_LT(meanError(r.points, tb, 27, 67), 0.12 * interocularOf(tb));
    dlib.reset();
    dlib.setPreferredFace(cv::Rect2d(0, 650, 60, 60));
    EXPECT_FALSE(dlib.process(both).found);
}

// ---- footage decisions (footage_track.hpp) ------------------------------

Landmarks movedFace(double dx, double dy, double s = 1.0)
{
    static const SpeakerFrame f;
    Landmarks p = f.truth * s;
    p.col(0).array() += dx;
    p.col(1).array() += dy;
    return p;
}

TEST(BridgeGaps, InterpolatesALinearMotionExactly)
{
    std::vector<Landmarks> track, truth;
    for (int k = 0; k < 12; ++k) truth.push_back(movedFace(2.0 * k, -1.0 * k, 1.0 + 0.01 * k));
    track = truth;
    const Landmarks none = Landmarks::Constant(std::nan(""));
    for (int k : {3, 4, 5, 6, 7}) track[size_t(k)] = none;  // 5 frames: the limit
    track[10] = none;
    const BridgeCount n = bridgeGaps(track);
    EXPECT_EQ(n.gaps, 2);
    EXPECT_EQ(n.frames, 6);
    EXPECT_EQ(n.refused, 0);
    for (int k = 0; k < 12; ++k) EXPECT_LT((track[size_t(k)] - truth[size_t(k)]).cwiseAbs().maxCoeff(), 1e-9) << k;
}

TEST(BridgeGaps, RefusesLongGapsJumpsAndTheEnds)
{
    const Landmarks none = Landmarks::Constant(std::nan(""));
    std::vector<Landmarks> track(14, none);
    track[1] = movedFace(0, 0);
    track[8] = movedFace(1, 0);  // 6 frames between: one too many
    track[9] = movedFace(1, 0);
    track[11] = movedFace(400, 0);  // one frame, but the face jumped: another shot
    const BridgeCount n = bridgeGaps(track);
    EXPECT_EQ(n.gaps, 0);
    EXPECT_EQ(n.refused, 2);
    for (int k : {0, 2, 7, 10, 12, 13}) EXPECT_FALSE(track[size_t(k)].allFinite()) << k;
    GapOptions longer;
    longer.maxGap = 6;
    EXPECT_EQ(bridgeGaps(track, longer).frames, 6);
}

TEST(HeadPose, FrontalTurnedAndRolled)
{
    const Landmarks p = movedFace(0, 0);
    const HeadPose h = headPose(p);
    // Push the nose tip sideways by half the half-width: atan(0.5) = 26.6°.
    Landmarks turned = p;
    const double half = 0.5 * (p(16, 0) - p(0, 0));
    turned(30, 0) += 0.5 * half;
    EXPECT_NEAR(headPose(turned).yaw - h.yaw, std::atan(0.5 + std::tan(h.yaw * M_PI / 180)) * 180 / M_PI - h.yaw, 0.1);
    EXPECT_GT(headPose(turned).yaw - h.yaw, 20.0);
    // A rolled (rotated) face has the same pose.
    Eigen::Matrix2d rot;
    const double a = 0.4;
    rot << std::cos(a), std::sin(a), -std::sin(a), std::cos(a);
    const HeadPose r = headPose(p * rot);
    EXPECT_NEAR(r.yaw, h.yaw, 1e-9);
    EXPECT_NEAR(r.pitch, h.pitch, 1e-9);
    EXPECT_TRUE(std::isnan(headPose(Landmarks::Constant(std::nan(""))).yaw));
}

TEST(TurnFades, WeightsRampOutAndBackIn)
{
    std::vector<bool> ok(20, true);
    for (int k = 8; k < 11; ++k) ok[size_t(k)] = false;
    const std::vector<double> w = fadeWeights(ok, 4);
    const std::vector<double> expected = {1, 1, 1, 1, 1, 0.75, 0.5, 0.25, 0, 0, 0, 0.25, 0.5, 0.75, 1, 1, 1, 1, 1, 1};
    ASSERT_EQ(w.size(), expected.size());
    for (size_t k = 0; k < w.size(); ++k) EXPECT_DOUBLE_EQ(w[k], expected[k]) << k;
    EXPECT_EQ(fadeWeights(std::vector<bool>(5, true), 4), std::vector<double>(5, 1.0));
    // Frames beyond the range are found from the landmarks; no face stays in range.
    const Landmarks p = movedFace(0, 0);
    Landmarks away = p;
    away(30, 0) += 0.8 * 0.5 * (p(16, 0) - p(0, 0));
    const std::vector<bool> in = inModelRange({p, away, Landmarks::Constant(std::nan(""))}, headPose(p));
    EXPECT_EQ(in, (std::vector<bool>{true, false, true}));
}

TEST(Cuts, AJumpInTheFrameDifferenceIsACut)
{
    // A slowly changing synthetic shot, a cut to another, then a slow fade.
    static const SpeakerFrame f;
    cv::Mat g;
    cv::cvtColor(f.bgr, g, cv::COLOR_BGR2GRAY);
    std::vector<cv::Mat> frames;
    for (int k = 0; k < 20; ++k) {
        cv::Mat m;
        const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 0.5 * k, 0, 1, 0);
        cv::warpAffine(g, m, shift, g.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
        frames.push_back(m);
    }
    cv::Mat other;
    cv::flip(g, other, 1);
    cv::resize(other(cv::Rect(60, 40, 240, 192)), other, g.size());
    for (int k = 0; k < 20; ++k) frames.push_back(other * (1.0 - 0.02 * k));
    std::vector<double> diffs{0.0};
    for (size_t k = 1; k < frames.size(); ++k)
        diffs.push_back(signatureDistance(frameSignature(frames[k - 1]), frameSignature(frames[k])));
    EXPECT_EQ(detectCuts(diffs), std::vector<int>{20});
    CutDetector online;
    std::vector<int> seen;
    for (size_t k = 0; k < frames.size(); ++k)
        if (online.isCut(frames[k])) seen.push_back(int(k));
    EXPECT_EQ(seen, std::vector<int>{20});
}

TEST(MainFace, LargestAndMostFrequentComesFirst)
{
    FaceBoxes boxes(30);
    for (int k = 0; k < 30; ++k) {
        if (k % 10 == 0) boxes[size_t(k)].push_back({100.0 + k, 100, 300, 300});  // big, every 10th frame
        if (k % 2 == 0) boxes[size_t(k)].push_back({900, 50, 100, 100});          // small, every 2nd
        if (k == 15) boxes[size_t(k)].push_back({500, 500, 320, 320});            // big, once
    }
    const std::vector<FaceIdentity> faces = rankFaces(boxes);
    ASSERT_EQ(faces.size(), 3u);
    EXPECT_EQ(faces[0].frames, 3);
    EXPECT_DOUBLE_EQ(faces[0].medianArea, 90000.0);
    EXPECT_EQ(faces[1].frames, 15);
    EXPECT_EQ(faces[2].frames, 1);
    // Between sightings, the nearest one.
    EXPECT_DOUBLE_EQ(faces[0].boxAt[4].x, 100.0);
    EXPECT_DOUBLE_EQ(faces[0].boxAt[6].x, 110.0);
    EXPECT_DOUBLE_EQ(faces[2].boxAt[0].x, 500.0);
    EXPECT_TRUE(rankFaces({}).empty());
}

}  // namespace
}  // namespace hf::track
