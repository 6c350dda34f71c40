// DSM tracker vs dlib on the real GRID corpus (speaker s1).
//
// Bootstrap as in docs/method.md §1: dlib labels frames spread over training
// clips, the DSM models are trained on those labels, and both methods then
// run on other clips. dlib is the reference for accuracy (it is what the
// DSM tracker was trained on, so "distance to dlib" is agreement, not
// error); steadiness is measured where the face should not move: frames
// inside `sil` stretches of the .align files.
//
// Run from a release build pinned to one core:
//   taskset -c 0 build-release/bench/bench_track_grid [grid_dir] [eval_clips] [r k]...
// (defaults: /work/shared/data/grid/s1, 20 clips, settings 11 3 and 21 3).
#include "hierface/core/error.hpp"
#include "hierface/core/landmark_scheme.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/track/dlib_landmarker.hpp"
#include "hierface/track/dsm_tracker.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace {

using hf::Landmarks;
using Clock = std::chrono::steady_clock;

constexpr int kBootstrapClips = 10;
constexpr int kBootstrapFrames = 50;
constexpr long kUnitsPerFrame = 1000;  // .align units are 1/25000 s, video is 25 fps
constexpr int kStretchMargin = 2;      // frames dropped at each end of a silent stretch

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

std::vector<std::string> readIds(const std::string& path)
{
    std::ifstream in(path);
    if (!in) throw hf::IoError(path + " cannot be read.");
    std::vector<std::string> ids;
    for (std::string id; in >> id;) ids.push_back(id);
    return ids;
}

std::vector<cv::Mat> readGrayClip(const std::string& path)
{
    hf::gst::VideoReader reader(path);
    std::vector<cv::Mat> frames;
    cv::Mat bgr;
    double pts = 0.0;
    while (reader.next(bgr, pts)) {
        cv::Mat g;
        cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
        frames.push_back(g);
    }
    return frames;
}

// Per frame: true when the frame lies fully inside a `sil` interval and is
// at least kStretchMargin frames away from both ends of its silent run.
std::vector<bool> steadyFrames(const std::string& alignPath, int frames)
{
    std::ifstream in(alignPath);
    if (!in) throw hf::IoError(alignPath + " cannot be read.");
    std::vector<bool> silent(static_cast<size_t>(frames), false);
    long start = 0, end = 0;
    std::string word;
    std::vector<std::pair<int, int>> runs;
    while (in >> start >> end >> word) {
        if (word != "sil") continue;
        const int first = static_cast<int>((start + kUnitsPerFrame - 1) / kUnitsPerFrame);
        const int last = std::min(frames, static_cast<int>(end / kUnitsPerFrame)) - 1;
        if (last - first + 1 > 2 * kStretchMargin) runs.emplace_back(first + kStretchMargin, last - kStretchMargin);
    }
    for (const auto& r : runs)
        for (int k = std::max(1, r.first); k <= r.second; ++k) silent[static_cast<size_t>(k)] = true;
    return silent;
}

// Running per-region means of a per-point quantity.
struct RegionMeans {
    std::vector<double> sum = std::vector<double>(hf::ibug68Regions().size() + 1, 0.0);
    long frames = 0;
    // Adds one frame: the mean over each region's points of |a − b|.
    void add(const Landmarks& a, const Landmarks& b)
    {
        const auto& regions = hf::ibug68Regions();
        const Eigen::Matrix<double, hf::kNumLandmarks, 1> d = (a - b).rowwise().norm();
        for (size_t g = 0; g < regions.size(); ++g) {
            const int n = regions[g].last - regions[g].first + 1;
            sum[g] += d.segment(regions[g].first, n).mean();
        }
        sum.back() += d.mean();
        ++frames;
    }
    void print(const char* label) const
    {
        std::printf("  %-26s", label);
        for (double s : sum) std::printf(" %6.3f", frames ? s / frames : 0.0);
        std::printf(" %7ld\n", frames);
    }
};

void printHeader(const char* what)
{
    std::printf("%s\n  %-26s", what, "");
    for (const auto& r : hf::ibug68Regions()) std::printf(" %6s", r.name);
    std::printf(" %6s %7s\n", "all", "frames");
}

// One method's output for every evaluation clip.
struct Run {
    std::string name;
    std::vector<std::vector<Landmarks>> points;  // per clip, per frame (NaN = no face)
    double trackSeconds = 0.0;
    long frames = 0;
    long restarts = 0;  // DSM only: frames re-started from dlib after a confidence drop
};

// The thesis tracker, started from dlib on a clip's first face and re-started
// from a fresh dlib detection when its confidence falls below the
// threshold LandmarkTracker uses (so the figures match the production path,
// with restarts counted).
Run runDsm(const std::string& name, const hf::track::DsmModel& model, const std::vector<std::vector<cv::Mat>>& clips)
{
    const double minConfidence = hf::track::TrackerOptions{}.minDsmConfidence;
    hf::track::DlibOptions dopt;
    dopt.detectInterval = 1;
    hf::track::DlibLandmarker dlib(dopt);
    hf::track::DsmTracker dsm(model);
    Run run;
    run.name = name;
    Landmarks nan = Landmarks::Constant(std::numeric_limits<double>::quiet_NaN());
    for (const auto& clip : clips) {
        dsm.reset();
        bool following = false;
        Landmarks previous;
        std::vector<Landmarks> out;
        const auto t0 = Clock::now();
        for (const cv::Mat& gray : clip) {
            if (following) {
                const hf::track::TrackResult t = dsm.track(gray, previous);
                if (t.confidence >= minConfidence) {
                    previous = t.points;
                    out.push_back(t.points);
                    continue;
                }
                ++run.restarts;
            }
            dlib.reset();
            dsm.reset();
            const hf::track::DlibResult d = dlib.process(gray);
            following = d.found;
            if (!d.found) {
                out.push_back(nan);
                continue;
            }
            previous = dsm.track(gray, d.points).points;
            out.push_back(previous);
        }
        run.trackSeconds += seconds(t0, Clock::now());
        run.frames += static_cast<long>(clip.size());
        run.points.push_back(std::move(out));
    }
    return run;
}

Run runDlib(const std::vector<std::vector<cv::Mat>>& clips)
{
    hf::track::TrackerOptions opt;
    opt.method = hf::track::TrackMethod::Dlib;
    opt.dlib.detectInterval = 1;
    hf::track::LandmarkTracker tracker(opt);
    Run run;
    run.name = "dlib (detect every frame)";
    for (const auto& clip : clips) {
        tracker.reset();
        std::vector<Landmarks> out;
        const auto t0 = Clock::now();
        for (const cv::Mat& gray : clip) out.push_back(tracker.process(gray).points);
        run.trackSeconds += seconds(t0, Clock::now());
        run.frames += static_cast<long>(clip.size());
        run.points.push_back(std::move(out));
    }
    return run;
}

}  // namespace

int main(int argc, char** argv)
{
    cv::setNumThreads(1);
    const std::string grid = argc > 1 ? argv[1] : "/work/shared/data/grid/s1";
    const int evalClips = argc > 2 ? std::atoi(argv[2]) : 20;
    std::vector<std::pair<int, int>> settings;
    for (int a = 3; a + 1 < argc; a += 2) settings.emplace_back(std::atoi(argv[a]), std::atoi(argv[a + 1]));
    if (settings.empty()) settings = {{11, 3}, {21, 3}};
    hf::gst::ensureInit();

    const std::vector<std::string> train = readIds(grid + "/splits/train.txt");
    const std::vector<std::string> test = readIds(grid + "/splits/test.txt");
    if (static_cast<int>(train.size()) < kBootstrapClips) throw hf::DataError(grid + "/splits/train.txt lists too few clips.");
    const std::vector<std::string> bootIds(train.begin(), train.begin() + kBootstrapClips);
    std::vector<std::string> evalIds;
    const std::set<std::string> used(bootIds.begin(), bootIds.end());
    for (const auto* list : {&test, &train})
        for (const std::string& id : *list)
            if (static_cast<int>(evalIds.size()) < evalClips && !used.count(id) &&
                std::find(evalIds.begin(), evalIds.end(), id) == evalIds.end())
                evalIds.push_back(id);

    // Bootstrap: 5 frames per clip, evenly spread, labelled by dlib with a
    // fresh detection each.
    std::vector<cv::Mat> bootGray;
    std::vector<Landmarks> bootShapes;
    {
        hf::track::DlibOptions dopt;
        dopt.detectInterval = 1;
        hf::track::DlibLandmarker dlib(dopt);
        const int perClip = kBootstrapFrames / kBootstrapClips;
        for (const std::string& id : bootIds) {
            const std::vector<cv::Mat> clip = readGrayClip(grid + "/video/" + id + ".mpg");
            for (int j = 0; j < perClip; ++j) {
                const size_t k = (clip.size() * (2 * j + 1)) / (2 * perClip);
                dlib.reset();
                const hf::track::DlibResult d = dlib.process(clip[k]);
                if (!d.found) continue;
                bootGray.push_back(clip[k]);
                bootShapes.push_back(d.points);
            }
        }
    }

    std::vector<std::vector<cv::Mat>> clips;
    std::vector<std::vector<bool>> steady;
    long steadyCount = 0, totalFrames = 0;
    for (const std::string& id : evalIds) {
        clips.push_back(readGrayClip(grid + "/video/" + id + ".mpg"));
        steady.push_back(steadyFrames(grid + "/align/" + id + ".align", static_cast<int>(clips.back().size())));
        steadyCount += std::count(steady.back().begin(), steady.back().end(), true);
        totalFrames += static_cast<long>(clips.back().size());
    }
    std::printf("GRID s1: bootstrap %zu dlib-labelled frames from %d training clips (%s..%s); evaluation %zu clips, "
                "%ld frames, %ld steady silent frames\n",
                bootGray.size(), kBootstrapClips, bootIds.front().c_str(), bootIds.back().c_str(), clips.size(),
                totalFrames, steadyCount);
    std::printf("frame size %dx%d; all figures in px\n\n", clips.front().front().cols, clips.front().front().rows);

    std::vector<Run> runs;
    runs.push_back(runDlib(clips));
    std::vector<double> trainSeconds;
    for (const auto& s : settings) {
        hf::track::DsmOptions o;
        o.patchSize = s.first;
        o.starts = s.second;
        const auto t0 = Clock::now();
        const hf::track::DsmModel model = hf::track::DsmModel::train(bootGray, bootShapes, o);
        trainSeconds.push_back(seconds(t0, Clock::now()));
        runs.push_back(runDsm("DSM r=" + std::to_string(s.first) + " k=" + std::to_string(s.second), model, clips));
        std::fprintf(stderr, "%s done\n", runs.back().name.c_str());
    }

    printHeader("Mean distance DSM vs dlib, per region (frames where both found a face)");
    for (size_t m = 1; m < runs.size(); ++m) {
        RegionMeans d;
        for (size_t c = 0; c < clips.size(); ++c)
            for (size_t f = 0; f < clips[c].size(); ++f)
                if (runs[0].points[c][f].allFinite() && runs[m].points[c][f].allFinite())
                    d.add(runs[m].points[c][f], runs[0].points[c][f]);
        d.print(runs[m].name.c_str());
    }
    std::printf("\n");
    printHeader("Jitter in silent stretches: mean point displacement between consecutive frames");
    for (const Run& run : runs) {
        RegionMeans j;
        for (size_t c = 0; c < clips.size(); ++c)
            for (size_t f = 1; f < clips[c].size(); ++f)
                if (steady[c][f] && run.points[c][f].allFinite() && run.points[c][f - 1].allFinite())
                    j.add(run.points[c][f], run.points[c][f - 1]);
        j.print(run.name.c_str());
    }
    std::printf("\nSpeed (wall time of tracking only, frames already decoded)\n");
    for (size_t m = 0; m < runs.size(); ++m) {
        long found = 0;
        for (const auto& clip : runs[m].points)
            for (const Landmarks& p : clip) found += p.allFinite() ? 1 : 0;
        std::printf("  %-26s %7.1f fps   face in %ld/%ld frames", runs[m].name.c_str(), runs[m].frames / runs[m].trackSeconds,
                    found, runs[m].frames);
        if (m > 0)
            std::printf(", restarts after low confidence %ld, training %.1f s", runs[m].restarts, trainSeconds[m - 1]);
        std::printf("\n");
    }
    return 0;
}
