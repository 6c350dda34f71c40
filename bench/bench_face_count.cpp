// Frames the tracker reports without a face against frames where dlib's
// detector, run on the whole decoded frame at full resolution, finds one
// (issue 21). The tracker runs as `hierface track` and `hierface redub` run
// it (default TrackerOptions, every frame in order); the reference detector
// runs on every `stride`-th frame only (it is the slow part at 1080p).
//
//   bench_face_count VIDEO [STRIDE [MAX_FRAMES]]
//
// Prints the counts, the first missed frames and the time per frame of each.
#include "hierface/gst/media_reader.hpp"
#include "hierface/track/footage_track.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

int main(int argc, char** argv)
try {
    if (argc < 2) {
        std::fprintf(stderr, "usage: bench_face_count VIDEO [STRIDE [MAX_FRAMES]]\n");
        return 2;
    }
    const int stride = argc > 2 ? std::max(1, std::atoi(argv[2])) : 1;
    const long maxFrames = argc > 3 ? std::atol(argv[3]) : -1;
    // This thread's CPU time: on a shared machine the wall clock counts the
    // waits for a core (and the decoder's threads) as well.
    const auto cpu = [] {
        timespec t{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
        return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
    };
    hf::gst::VideoReader reader(argv[1]);
    // LandmarkTracker with method dlib is exactly this (fromDlib); the
    // landmarker also says which frames ran the detector.
    hf::track::DlibLandmarker tracker(hf::track::TrackerOptions{}.dlib);
    dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
    cv::Mat bgr, gray;
    double pts = 0, trackSeconds = 0, detectSeconds = 0;
    long detections = 0;
    double lowest = 1.0;  // lowest confidence of a followed frame
    long frames = 0, found = 0, checked = 0, dlibFound = 0, missed = 0, extra = 0;
    std::vector<long> missedAt;
    // The long-footage decisions on the same frames: cuts, and poses beyond
    // the default range from the median pose (footage_track.hpp).
    hf::track::CutDetector cutDetector;
    std::vector<long> cuts;
    std::vector<hf::Landmarks> track;
    while ((maxFrames < 0 || frames < maxFrames) && reader.next(bgr, pts)) {
        hf::track::toGray(bgr, false, gray);
        if (cutDetector.isCut(gray)) cuts.push_back(frames);
        double t0 = cpu();
        const hf::track::DlibResult r = tracker.process(gray);
        const bool tracked = r.found;
        detections += r.detected;
        if (r.found && !r.detected) lowest = std::min(lowest, r.confidence);
        trackSeconds += cpu() - t0;
        found += tracked;
        track.push_back(r.points);
        if (frames % stride == 0) {
            t0 = cpu();
            const bool reference = !detector(dlib::cv_image<unsigned char>(gray)).empty();
            detectSeconds += cpu() - t0;
            ++checked;
            dlibFound += reference;
            if (reference && !tracked) {
                ++missed;
                if (missedAt.size() < 20) missedAt.push_back(frames);
            }
            extra += tracked && !reference;
        }
        ++frames;
    }
    std::printf("%s: %dx%d, %ld frames: tracker found a face in %ld; of %ld frames checked, dlib (full frame) found "
                "one in %ld, the tracker missed %ld of those and found %ld more\n",
                argv[1], reader.width(), reader.height(), frames, found, checked, dlibFound, missed, extra);
    if (!missedAt.empty()) {
        std::printf("missed frames:");
        for (long k : missedAt) std::printf(" %ld", k);
        std::printf("\n");
    }
    std::vector<double> yaw, pitch;
    for (const auto& p : track)
        if (p.allFinite()) yaw.push_back(hf::track::headPose(p).yaw), pitch.push_back(hf::track::headPose(p).pitch);
    hf::track::HeadPose median;
    if (!yaw.empty()) {
        std::nth_element(yaw.begin(), yaw.begin() + long(yaw.size() / 2), yaw.end());
        std::nth_element(pitch.begin(), pitch.begin() + long(pitch.size() / 2), pitch.end());
        median = {yaw[yaw.size() / 2], pitch[pitch.size() / 2]};
    }
    const std::vector<bool> ok = hf::track::inModelRange(track, median);
    long beyond = 0, first = -1, last = -1;
    for (size_t k = 0; k < ok.size(); ++k)
        if (!ok[k]) {
            ++beyond;
            if (first < 0) first = long(k);
            last = long(k);
        }
    hf::track::bridgeGaps(track);
    long bridged = 0;
    for (const auto& p : track) bridged += p.allFinite();
    std::printf("cuts at frames:");
    for (long k : cuts) std::printf(" %ld", k);
    std::printf("\nposes beyond the range (median yaw %.1f, pitch %.1f): %ld frames, %ld..%ld; faces after bridging "
                "gaps: %ld\n", median.yaw, median.pitch, beyond, first, last, bridged);
    std::printf("the tracker ran the detector on %ld frames (lowest followed confidence %.2f)\n", detections, lowest);
    std::printf("CPU: tracker %.1f ms/frame, full-frame detector %.1f ms/frame\n", 1e3 * trackSeconds / std::max(1L, frames),
                1e3 * detectSeconds / std::max(1L, checked));
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "bench_face_count: %s\n", e.what());
    return 1;
}
