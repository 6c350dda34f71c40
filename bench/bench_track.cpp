// DSM tracker benchmark: trains on ground-truth frames of synthetic speaker
// clips, tracks a held-out clip from its first frame's truth, and prints
// accuracy per region and tracking speed for a fast setting and for
// Table 4.1-like settings (thesis: r 21–51, k 1–8).
//
// Run from a release build pinned to one core:
//   taskset -c 0 build-release/bench/bench_track [r k iterations tolerance]...
// (with arguments, only those settings are run, given as quadruples).
#include "hierface/core/landmark_scheme.hpp"
#include "hierface/synthetic/rng.hpp"
#include "hierface/synthetic/speaker.hpp"
#include "hierface/track/dsm_tracker.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

using hf::Landmarks;
namespace syn = hf::synthetic;

// Seeded babble: bursts of two tones of random pitch and level between
// silences, so the synthetic mouth opens, rounds and spreads in many ways
// (no espeak-ng needed, identical everywhere).
std::vector<float> babble(std::uint64_t seed, int rate, double seconds)
{
    syn::Rng rng(seed);
    std::vector<float> a(static_cast<size_t>(rate * seconds), 0.0f);
    size_t i = static_cast<size_t>(rng.uniform(0.1, 0.4) * rate);
    while (i < a.size()) {
        const size_t len = static_cast<size_t>(rng.uniform(0.1, 0.35) * rate);
        const double f1 = rng.uniform(150.0, 900.0), f2 = rng.uniform(900.0, 4500.0);
        const double a1 = rng.uniform(0.0, 0.35), a2 = rng.uniform(0.0, 0.2);
        const size_t ramp = static_cast<size_t>(0.01 * rate);
        for (size_t j = 0; j < len && i + j < a.size(); ++j) {
            const double env = std::min(1.0, std::min(j, len - j) / static_cast<double>(ramp));
            const double t = static_cast<double>(i + j) / rate;
            a[i + j] = static_cast<float>(env * (a1 * std::sin(2 * M_PI * f1 * t) + a2 * std::sin(2 * M_PI * f2 * t)));
        }
        i += len;
        if (rng.chance(0.4)) i += static_cast<size_t>(rng.uniform(0.05, 0.3) * rate);
    }
    return a;
}

struct Clip {
    std::vector<cv::Mat> gray;
    std::vector<Landmarks> truth;
};

Clip renderClip(syn::SyntheticSpeaker& speaker, std::uint64_t seed)
{
    const syn::SyntheticClip c = speaker.makeClipFromAudio("babble" + std::to_string(seed), babble(seed, 16000, 3.0),
                                                           16000, {{0, 75000, "sil"}}, seed);
    Clip out;
    cv::Mat bgr;
    for (int k = 0; k < static_cast<int>(c.frames.size()); ++k) {
        speaker.renderFrame(c, k, bgr);
        cv::Mat g;
        cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
        out.gray.push_back(g);
        out.truth.push_back(c.frames[static_cast<size_t>(k)].landmarks);
    }
    return out;
}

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

    syn::SyntheticSpeaker speaker(7);
    // Training: 25 frames each of two clips (every third frame); test: a
    // third clip, tracked from frame 0's truth.
    std::vector<cv::Mat> trainGray;
    std::vector<Landmarks> trainTruth;
    for (std::uint64_t seed : {101u, 202u}) {
        const Clip c = renderClip(speaker, seed);
        for (size_t k = 0; k < c.gray.size() && trainGray.size() < 50; k += 3) {
            trainGray.push_back(c.gray[k]);
            trainTruth.push_back(c.truth[k]);
        }
    }
    const Clip test = renderClip(speaker, 303);
    const std::vector<hf::LandmarkRegion>& regions = hf::ibug68Regions();

    std::printf("DSM tracker, synthetic speaker 360x288, %zu training frames, %zu tracked frames\n",
                trainGray.size(), test.gray.size() - 1);
    std::printf("mean point error (px) per region; fps = tracked frames / tracking time\n\n");
    std::printf("%4s %3s %4s %4s | %6s %6s %6s %6s %6s %6s %6s | %6s %6s | %7s %8s %6s %7s\n", "r", "k", "iter", "tol", "jaw",
                "brow_l", "brow_r", "nose", "eye_l", "eye_r", "mouth", "all", "max", "fps", "evals/f", "us/ev", "train s");
    {
        // Baseline: frame 0's truth held for the whole clip (what the tracker must beat).
        std::vector<double> err(regions.size(), 0.0);
        std::vector<int> cnt(regions.size(), 0);
        double all = 0.0, worst = 0.0;
        for (size_t f = 1; f < test.gray.size(); ++f)
            for (int p = 0; p < hf::kNumLandmarks; ++p) {
                const double e = (test.truth[0].row(p) - test.truth[f].row(p)).norm();
                for (size_t g = 0; g < regions.size(); ++g)
                    if (p >= regions[g].first && p <= regions[g].last) {
                        err[g] += e;
                        cnt[g] += 1;
                    }
                all += e;
                worst = std::max(worst, e);
            }
        std::printf("%-19s |", "hold frame 0");
        for (size_t g = 0; g < regions.size(); ++g) std::printf(" %6.3f", err[g] / cnt[g]);
        std::printf(" | %6.3f %6.2f |\n", all / ((test.gray.size() - 1.0) * hf::kNumLandmarks), worst);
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
        std::vector<double> err(regions.size(), 0.0);
        std::vector<int> cnt(regions.size(), 0);
        double all = 0.0, worst = 0.0;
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
                for (int p = 0; p < hf::kNumLandmarks; ++p) {
                    const double e = (r.points.row(p) - test.truth[f].row(p)).norm();
                    for (size_t g = 0; g < regions.size(); ++g)
                        if (p >= regions[g].first && p <= regions[g].last) {
                            err[g] += e;
                            cnt[g] += 1;
                        }
                    all += e;
                    worst = std::max(worst, e);
                }
            }
            seconds = std::min(seconds, passSeconds);
        }
        const double frames = static_cast<double>(test.gray.size() - 1);
        std::printf("%4d %3d %4d %4.2f |", s.r, s.k, s.iterations, s.tolerance);
        for (size_t g = 0; g < regions.size(); ++g) std::printf(" %6.3f", err[g] / cnt[g]);
        std::printf(" | %6.3f %6.2f | %7.1f %8.0f %6.2f %7.1f\n", all / (frames * hf::kNumLandmarks), worst,
                    frames / seconds, evals / frames, 1e6 * seconds / evals,
                    std::chrono::duration<double>(t1 - t0).count());
        std::printf("%19s   modes (shape/profile):", "");
        for (const auto& ri : model.regionInfo()) std::printf(" %s %d/%d", ri.name.c_str(), ri.shapeModes, ri.profileModes);
        std::printf("\n");
        std::fflush(stdout);
    }
    return 0;
}
