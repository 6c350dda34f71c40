// dlib bootstrap on the synthetic speaker: error against the exact ground
// truth (mean px per region) and speed on one core at 360×288.
//
//   taskset -c 0 build-release/bench/bench_dlib [clips=4] [detect-interval=10]
//
// Frames are rendered before timing, so the figure is tracking alone
// (grey conversion + detector/predictor), not rendering.
#include "hierface/core/landmark_scheme.hpp"
#include "hierface/synthetic/grid_speech.hpp"
#include "hierface/synthetic/speaker.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <opencv2/core.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <vector>

int main(int argc, char** argv)
{
    const int clips = argc > 1 ? std::atoi(argv[1]) : 4;
    const int interval = argc > 2 ? std::atoi(argv[2]) : 10;
    cv::setNumThreads(1);
    hf::synthetic::SyntheticSpeaker speaker(11);
    hf::synthetic::Rng rng(5);
    std::vector<cv::Mat> frames;
    std::vector<hf::Landmarks> truth;
    for (int c = 0; c < clips; ++c) {
        const auto clip = speaker.makeClip(hf::synthetic::randomSentence(rng), 100 + c);
        for (int k = 0; k < static_cast<int>(clip.frames.size()); ++k) {
            cv::Mat f;
            speaker.renderFrame(clip, k, f);
            frames.push_back(f);
            truth.push_back(clip.frames[k].landmarks);
        }
    }
    const auto t0 = std::chrono::steady_clock::now();
    hf::track::TrackerOptions o;
    o.dlib.detectInterval = interval;
    hf::track::LandmarkTracker tracker(o);
    const auto t1 = std::chrono::steady_clock::now();
    std::vector<hf::track::FrameResult> results(frames.size());
    cv::Mat gray;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        hf::track::toGray(frames[i], false, gray);
        results[i] = tracker.process(gray);
    }
    const auto t2 = std::chrono::steady_clock::now();
    // Again with detection on every frame, for the detector's share.
    hf::track::TrackerOptions every = o;
    every.dlib.detectInterval = 1;
    hf::track::LandmarkTracker slow(every);
    const auto t3 = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < frames.size(); ++i) {
        hf::track::toGray(frames[i], false, gray);
        slow.process(gray);
    }
    const auto t4 = std::chrono::steady_clock::now();
    const double secs = std::chrono::duration<double>(t2 - t1).count();
    const double secsEvery = std::chrono::duration<double>(t4 - t3).count();

    std::map<std::string, std::pair<double, int>> region;
    double all = 0, worst = 0, minConf = 1;
    int n = 0, found = 0;
    std::size_t worstFrame = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        if (!results[i].found) continue;
        ++found;
        minConf = std::min(minConf, results[i].confidence);
        for (int p = 0; p < hf::kNumLandmarks; ++p) {
            const double e = (results[i].points.row(p) - truth[i].row(p)).norm();
            auto& r = region[hf::regionOf(p)];
            r.first += e;
            ++r.second;
            all += e;
            ++n;
            if (e > worst) worst = e, worstFrame = i;
        }
    }
    std::printf("bench_dlib: %zu synthetic frames 360x288 (%d clips), found %d, min confidence %.3f\n", frames.size(),
                clips, found, minConf);
    std::printf("  predictor load %.2f s\n", std::chrono::duration<double>(t1 - t0).count());
    std::printf("  detect-interval %d: %.1f fps (%.2f ms/frame)\n", interval, frames.size() / secs,
                1e3 * secs / frames.size());
    std::printf("  detect-interval 1:  %.1f fps (%.2f ms/frame)\n", frames.size() / secsEvery,
                1e3 * secsEvery / frames.size());
    std::printf("  mean error %.2f px overall, worst point %.2f px (frame %zu, confidence %.3f)\n", n ? all / n : 0.0,
                worst, worstFrame, results[worstFrame].confidence);
    for (const auto& [name, r] : region) std::printf("    %-7s %.2f px\n", name.c_str(), r.first / r.second);
    return found > 0 ? 0 : 1;
}
