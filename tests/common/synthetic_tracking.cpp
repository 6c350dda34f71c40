#include "synthetic_tracking.hpp"

#include "hierface/synthetic/rng.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace hf::test {

std::vector<float> babble(std::uint64_t seed, int rate, double seconds)
{
    synthetic::Rng rng(seed);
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

TrackingClip renderTrackingClip(synthetic::SyntheticSpeaker& speaker, std::uint64_t seed)
{
    const synthetic::SyntheticClip c = speaker.makeClipFromAudio("babble" + std::to_string(seed),
                                                                 babble(seed, 16000, 3.0), 16000, {{0, 75000, "sil"}}, seed);
    TrackingClip out;
    cv::Mat bgr;
    for (int k = 0; k < static_cast<int>(c.frames.size()); ++k) {
        speaker.renderFrame(c, k, bgr);
        cv::Mat g;
        cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
        out.gray.push_back(g);
        out.truth.push_back(c.frames[static_cast<size_t>(k)].landmarks);
        out.open.push_back(c.frames[static_cast<size_t>(k)].params.open);
    }
    return out;
}

TrackingSet syntheticTrackingSet()
{
    synthetic::SyntheticSpeaker speaker(7);
    TrackingSet set;
    for (std::uint64_t seed : {101u, 202u}) {
        const TrackingClip c = renderTrackingClip(speaker, seed);
        for (size_t k = 0; k < c.gray.size() && set.trainGray.size() < 50; k += 3) {
            set.trainGray.push_back(c.gray[k]);
            set.trainTruth.push_back(c.truth[k]);
        }
    }
    set.test = renderTrackingClip(speaker, 303);
    return set;
}

}  // namespace hf::test
