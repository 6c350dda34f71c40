// Tests for the DSM tracker in lib/track (thesis §4.3): options, training,
// accuracy on the synthetic speaker, recovery from perturbed starts,
// confidence, save/load and the no-allocation search.
#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/synthetic/rng.hpp"
#include "hierface/synthetic/speaker.hpp"
#include "hierface/track/clip_tracking.hpp"
#include "hierface/track/dsm_tracker.hpp"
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

}  // namespace hf::track
