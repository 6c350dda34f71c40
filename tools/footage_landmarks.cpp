#include "footage_landmarks.hpp"

#include "cli.hpp"
#include "clip_tracking.hpp"

#include "hierface/core/landmark_cache.hpp"
#include "hierface/track/clip_tracking.hpp"
#include "hierface/track/footage_track.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace hf::cli {

namespace {

std::vector<Landmarks> perFrame(const LandmarkTrack& track)
{
    int n = 0;
    for (const auto& f : track.frames) n = std::max(n, f.index + 1);
    std::vector<Landmarks> out(size_t(n), Landmarks::Constant(std::numeric_limits<double>::quiet_NaN()));
    for (const auto& f : track.frames)
        if (f.hasFace() && f.index >= 0 && f.points.allFinite()) out[size_t(f.index)] = f.points;
    return out;
}

// Whether the tracked landmarks stayed on `face` wherever the detector saw
// it: their centre inside its box.
bool follows(const std::vector<Landmarks>& lm, const track::FootageTracking& seen, const track::FaceIdentity& face)
{
    for (size_t k = 0; k < lm.size() && k < seen.faces.size(); ++k) {
        if (seen.faces[k].empty() || !lm[k].allFinite()) continue;
        const Eigen::RowVector2d c = lm[k].colwise().mean();
        if (!face.boxAt[k].contains(cv::Point2d(c(0), c(1)))) return false;
    }
    return true;
}

}  // namespace

gst::BackgroundTrack footageLandmarks(const ClipEntry& clip, const std::string& predictor, int face)
{
    if (face < 0)
        if (auto t = knownTrack(clip)) return {perFrame(*t), "the main face (cached track)"};
    track::TrackerOptions opt;
    opt.dlib.predictorPath = predictor;
    track::LandmarkTracker tracker(opt);
    std::fprintf(stderr, "landmarks: tracking %s with dlib\n", clip.videoPath.c_str());
    track::FootageTracking seen;
    LandmarkTrack track = processClip(clip, tracker, nullptr, "", [] {}, &seen);
    const std::vector<track::FaceIdentity> faces = track::rankFaces(seen.faces);
    const int want = std::max(face, 0);
    if (face >= int(faces.size()) && face > 0)
        throw UsageError("--face " + std::to_string(face) + ": " + clip.videoPath + " shows " +
                         std::to_string(faces.size()) + " face(s) (0 = the main one)");
    std::vector<Landmarks> lm = perFrame(track);
    std::string text = faces.empty() ? "no face" : "face " + std::to_string(want) + " of " + std::to_string(faces.size());
    if (!faces.empty() && want == 0) text += " (the main one: largest and most frequent)";
    // The tracker takes the largest face at each detection; when that was
    // not always the face asked for, follow that face in a second pass.
    if (!faces.empty() && !follows(lm, seen, faces[size_t(want)])) {
        std::fprintf(stderr, "landmarks: following %s of %s\n", text.c_str(), clip.videoPath.c_str());
        track::FootageTracking chosen;
        chosen.prefer = &faces[size_t(want)].boxAt;
        track = processClip(clip, tracker, nullptr, "", [] {}, &chosen);
        lm = perFrame(track);
    }
    if (face < 0) {
        const std::string path = landmarkPathFor(clip, {});
        writeLandmarkFile(path, track);
        std::fprintf(stderr, "landmarks: cached as %s\n", path.c_str());
    }
    return {lm, text};
}

}  // namespace hf::cli
