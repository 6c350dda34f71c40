// DSM tracker benchmark: trains on ground-truth frames of synthetic speaker
// clips, tracks a held-out clip from its first frame's truth, and prints
// accuracy per region and tracking speed for a fast setting and for
// Table 4.1-like settings (thesis: r 21–51, k 1–8).
//
// Run from a release build pinned to one core:
//   taskset -c 0 build-release/bench/bench_track [r k iterations tolerance]...
// (with arguments, only those settings are run, given as quadruples).
#include "hierface/core/landmark_scheme.hpp"
#include "hierface/track/dsm_tracker.hpp"
#include "synthetic_tracking.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

using hf::Landmarks;

// Point errors of tracked frames: the sum and count per region, the sum
// over all points and the worst point.
struct RegionErrors {
    const std::vector<hf::LandmarkRegion>& regions;
    std::vector<double> sum;
    std::vector<int> count;
    double all = 0.0, worst = 0.0;

    explicit RegionErrors(const std::vector<hf::LandmarkRegion>& r) : regions(r), sum(r.size(), 0.0), count(r.size(), 0) {}
    void add(const Landmarks& got, const Landmarks& truth)
    {
        for (int p = 0; p < hf::kNumLandmarks; ++p) {
            const double e = (got.row(p) - truth.row(p)).norm();
            for (size_t g = 0; g < regions.size(); ++g)
                if (p >= regions[g].first && p <= regions[g].last) {
                    sum[g] += e;
                    count[g] += 1;
                }
            all += e;
            worst = std::max(worst, e);
        }
    }
    // The region means, then the mean over all points and the worst, of `frames` frames.
    void print(double frames) const
    {
        for (size_t g = 0; g < regions.size(); ++g) std::printf(" %6.3f", sum[g] / count[g]);
        std::printf(" | %6.3f %6.2f |", all / (frames * hf::kNumLandmarks), worst);
    }
};

struct Setting {
    int r, k, iterations;
    double tolerance;
};

}  // namespace

int main(int argc, char** argv)
{
    cv::setNumThreads(1);
    std::vector<Setting> settings;
    for (int a = 1; a + 3 < argc; a += 4)
        settings.push_back({std::atoi(argv[a]), std::atoi(argv[a + 1]), std::atoi(argv[a + 2]), std::atof(argv[a + 3])});
    if (settings.empty())
        // Fast settings, then Table 4.1's (r, k) pairs (model 1 and model 2).
        settings = {{9, 1, 200, 0.1},  {11, 1, 200, 0.1}, {11, 3, 200, 0.1}, {21, 1, 200, 0.1}, {21, 3, 200, 0.1},
                    {31, 4, 200, 0.1}, {41, 2, 200, 0.1}, {41, 5, 200, 0.1}, {41, 8, 200, 0.1}, {51, 3, 200, 0.1},
                    {51, 1, 200, 0.1}};

    // Training: 25 frames each of two clips (every third frame); test: a
    // third clip, tracked from frame 0's truth.
    const hf::test::TrackingSet set = hf::test::syntheticTrackingSet();
    const std::vector<cv::Mat>& trainGray = set.trainGray;
    const std::vector<Landmarks>& trainTruth = set.trainTruth;
    const hf::test::TrackingClip& test = set.test;
    const std::vector<hf::LandmarkRegion>& regions = hf::ibug68Regions();

    std::printf("DSM tracker, synthetic speaker 360x288, %zu training frames, %zu tracked frames\n",
                trainGray.size(), test.gray.size() - 1);
    std::printf("mean point error (px) per region; fps = tracked frames / tracking time\n\n");
    std::printf("%4s %3s %4s %4s | %6s %6s %6s %6s %6s %6s %6s | %6s %6s | %7s %8s %6s %7s\n", "r", "k", "iter", "tol", "jaw",
                "brow_l", "brow_r", "nose", "eye_l", "eye_r", "mouth", "all", "max", "fps", "evals/f", "us/ev", "train s");
    {
        // Baseline: frame 0's truth held for the whole clip (what the tracker must beat).
        RegionErrors held(regions);
        for (size_t f = 1; f < test.gray.size(); ++f) held.add(test.truth[0], test.truth[f]);
        std::printf("%-19s |", "hold frame 0");
        held.print(test.gray.size() - 1.0);
        std::printf("\n");
    }
    for (const Setting& s : settings) {
        hf::track::DsmOptions o;
        o.patchSize = s.r;
        o.starts = s.k;
        o.maxIterations = s.iterations;
        o.tolerance = s.tolerance;
        const auto t0 = std::chrono::steady_clock::now();
        hf::track::DsmModel model = hf::track::DsmModel::train(trainGray, trainTruth, o);
        const auto t1 = std::chrono::steady_clock::now();
        RegionErrors tracked(regions);
        long evals = 0;
        // The machine may be shared: the clip is tracked up to three times
        // (identical results) and the fastest pass gives the speed.
        double seconds = 1e300;
        for (int pass = 0; pass < 3 && (pass == 0 || seconds < 5.0); ++pass) {
            hf::track::DsmTracker tracker(model);
            Landmarks current = test.truth[0];
            double passSeconds = 0.0;
            for (size_t f = 1; f < test.gray.size(); ++f) {
                const auto a = std::chrono::steady_clock::now();
                const hf::track::TrackResult r = tracker.track(test.gray[f], current);
                passSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
                current = r.points;
                if (pass > 0) continue;
                for (const auto& rr : r.regions) evals += rr.evaluations;
                tracked.add(r.points, test.truth[f]);
            }
            seconds = std::min(seconds, passSeconds);
        }
        const double frames = static_cast<double>(test.gray.size() - 1);
        std::printf("%4d %3d %4d %4.2f |", s.r, s.k, s.iterations, s.tolerance);
        tracked.print(frames);
        std::printf(" %7.1f %8.0f %6.2f %7.1f\n", frames / seconds, evals / frames, 1e6 * seconds / evals,
                    std::chrono::duration<double>(t1 - t0).count());
        std::printf("%19s   modes (shape/profile):", "");
        for (const auto& ri : model.regionInfo()) std::printf(" %s %d/%d", ri.name.c_str(), ri.shapeModes, ri.profileModes);
        std::printf("\n");
        std::fflush(stdout);
    }
    return 0;
}
