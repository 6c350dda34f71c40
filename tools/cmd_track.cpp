// `hierface track CLIP|DIR...`: landmark files for clips (lib/track's
// LandmarkTracker over hf::gst::VideoReader frames), cached and skipped when
// up to date, with a progress bar, a summary and an optional overlay video.
#include "commands.hpp"
#include "common_options.hpp"
#include "clip_tracking.hpp"

#include "hierface/core/corpus.hpp"
#include "hierface/core/error.hpp"
#include "hierface/core/landmark_file.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/gst/media_writer.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/track/dsm_tracker.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

namespace fsys = std::filesystem;

namespace hf::cli {

namespace {

constexpr int kWorstFramesShown = 5;

struct WorstFrame {
    std::string clip;
    int frame;
    double confidence;
};

struct Summary {
    long frames = 0, faces = 0;
    int clips = 0, cached = 0, failed = 0;
    double confidenceSum = 0;
    std::vector<WorstFrame> worst;  // every frame, trimmed at the end

    void add(const std::string& id, const LandmarkTrack& t)
    {
        ++clips;
        for (const auto& f : t.frames) {
            ++frames;
            if (f.hasFace()) {
                ++faces;
                confidenceSum += f.confidence;
            }
            worst.push_back({id, f.index, f.hasFace() ? f.confidence : 0.0});
        }
    }
};

// --bootstrap N: dlib labels N frames spread evenly over the clips, the
// thesis tracker is trained on them and saved into the model's /tracker.
track::DsmModel bootstrapModel(const std::vector<ClipEntry>& clips, int n, const track::TrackerOptions& opt,
                               const std::string& modelPath)
{
    std::vector<long> counts;
    long total = 0;
    for (const auto& c : clips) {
        gst::VideoReader r(c.videoPath);
        const long fc = r.frameCount() > 0 ? r.frameCount() : 75;
        counts.push_back(fc);
        total += fc;
    }
    std::vector<long> picks;
    for (int i = 0; i < n; ++i) picks.push_back(static_cast<long>((i + 0.5) * total / n));
    track::DlibOptions every = opt.dlib;
    every.detectInterval = 1;
    track::DlibLandmarker dlib(every);
    std::vector<cv::Mat> grays;
    std::vector<Landmarks> shapes;
    ProgressBar bar("bootstrap", n, "frames");
    long base = 0;
    std::size_t next = 0;
    for (std::size_t c = 0; c < clips.size() && next < picks.size(); ++c) {
        if (picks[next] >= base + counts[c]) {
            base += counts[c];
            continue;
        }
        gst::VideoReader r(clips[c].videoPath);
        cv::Mat bgr, gray;
        double pts;
        for (long k = 0; next < picks.size() && picks[next] < base + counts[c] && r.next(bgr, pts); ++k) {
            if (base + k != picks[next]) continue;
            ++next;
            track::toGray(bgr, false, gray);
            dlib.reset();
            const track::DlibResult d = dlib.process(gray);
            if (d.found) {
                grays.push_back(gray.clone());
                shapes.push_back(d.points);
            }
            bar.update(static_cast<long>(next), clips[c].id);
        }
        base += counts[c];
    }
    bar.finish(std::to_string(grays.size()) + " labelled by dlib");
    track::DsmModel model = track::DsmModel::train(grays, shapes, track::DsmOptions{});
    io::ModelWriter w = fsys::exists(modelPath) ? io::ModelWriter::update(modelPath) : io::ModelWriter::create(modelPath);
    model.save(w);
    w.commit();
    std::fprintf(stderr, "bootstrap: DSM tracker trained on %zu frames written to %s:/tracker\n", grays.size(),
                 modelPath.c_str());
    return model;
}

}  // namespace

namespace {

struct TrackOptions {
    std::vector<std::string> inputs;
    std::string method, out, ids;
    bool besideClips = false, overlay = false, force = false;
    track::TrackerOptions tracker;
    std::optional<int> bootstrap;
};

void declare(CLI::App& app, TrackOptions& o)
{
    app.add_option("CLIP|DIR", o.inputs)->required();
    o.method = track::methodName(o.tracker.method);
    option(app, "--method", o.method, "METHOD", "dlib (bootstrap), dsm (thesis tracker) or hybrid")
        ->check(parsedBy(track::parseTrackMethod));
    addOut(app, o.out, "DIR", "folder for the landmark files (and overlays)");
    flag(app, "--beside-clips", o.besideClips, "write each landmark file beside its clip (<clip folder>/<id>.landmarks)");
    option(app, "--model", o.tracker.modelPath, "M", "speaker model with a /tracker group (dsm, hybrid; written by --bootstrap)");
    addPredictor(app, o.tracker.dlib.predictorPath);
    option(app, "--detect-interval", o.tracker.dlib.detectInterval, "N", "run the face detector every N frames")
        ->check(atLeast(1));
    option(app, "--bootstrap", o.bootstrap, "N", "dsm/hybrid: label N frames with dlib, train the tracker into --model, then track")
        ->check(atLeast(1));
    option(app, "--ids", o.ids, "LIST", "id list selecting the clips of corpus folders");
    flag(app, "--overlay", o.overlay, "also write overlay/<id>.mp4 beside the landmark files, with the landmarks drawn");
    flag(app, "--force", o.force, "track again even when the landmark file is up to date");
}

}  // namespace

int runTrack(int argc, char** argv)
{
    TrackOptions o;
    Parser p("track",
             "CLIP|DIR... [--method dlib|dsm|hybrid] [--out DIR | --beside-clips] [--model M] [--overlay] "
             "[--detect-interval N] [--bootstrap N]",
             "Finds the 68 iBUG landmarks in every frame of the clips and writes one landmark file per clip\n"
             "(docs/file-formats.md): into --out DIR when given, beside each clip with --beside-clips, else\n"
             "into the user cache folder (~/.cache/hierface/landmarks or $XDG_CACHE_HOME/hierface/landmarks,\n"
             "where `hierface build` finds them). Up-to-date files (newer than the clip, same method or corrected by hand) are kept.\n"
             "Prints a summary with the least confident frames and the folder of the files.");
    if (!p.parse(argc, argv, o)) return 0;

    track::TrackerOptions opt = o.tracker;
    opt.method = track::parseTrackMethod(o.method);
    const std::string method = track::methodName(opt.method);
    if (opt.method != track::TrackMethod::Dlib && opt.modelPath.empty())
        throw UsageError("--method " + method + " needs --model (a model with a /tracker group, or --bootstrap N)");
    if (o.bootstrap && opt.method == track::TrackMethod::Dlib)
        throw UsageError("--bootstrap trains the dsm tracker; use it with --method dsm or hybrid");

    const LandmarkPlace place{o.out, o.besideClips};
    if (!place.outDir.empty() && place.besideClips) throw UsageError("--out and --beside-clips exclude each other");

    const std::vector<ClipEntry> clips = resolveClips(o.inputs, o.ids);
    std::optional<track::LandmarkTracker> tracker;
    if (o.bootstrap) {
        tracker.emplace(opt, bootstrapModel(clips, *o.bootstrap, opt, opt.modelPath));
    } else {
        tracker.emplace(opt);
    }

    // Decide per clip first, so the bar's total counts only frames to read.
    struct Job {
        const ClipEntry* clip;
        std::string lmPath;
        std::optional<LandmarkTrack> cached;
        long frames;
    };
    std::vector<Job> jobs;
    long total = 0, known = 0;
    const bool force = o.force, overlay = o.overlay;
    for (const auto& c : clips) {
        Job j{&c, landmarkPathFor(c, place), std::nullopt, 0};
        if (!force && !o.bootstrap) j.cached = cachedTrack(j.lmPath, c, method);
        if (!j.cached || overlay) {
            // MPEG-PS durations are often unknown before decoding: those
            // clips count as the mean of the known ones, corrected as each
            // clip finishes.
            const gst::ClipInfo info = gst::probeClip(c.videoPath);
            j.frames = std::lround(info.duration * (info.fps > 0 ? info.fps : 25.0));
            if (j.frames > 0) {
                total += j.frames;
                ++known;
            } else {
                j.frames = -1;
            }
        }
        jobs.push_back(std::move(j));
    }
    const long typical = known ? total / known : 0;
    for (auto& j : jobs) {
        if (j.frames >= 0) continue;
        j.frames = typical;
        total += typical;
    }

    Summary sum;
    ProgressBar bar("track", total, "frames");
    const Progress progress = bar.callback();
    long done = 0;
    for (auto& j : jobs) {
        // Overlays go to a subfolder so corpus scans do not take them for clips.
        std::string overlayPath;
        if (overlay) {
            const fsys::path dir = fsys::path(j.lmPath).parent_path() / "overlay";
            fsys::create_directories(dir);
            overlayPath = (dir / (j.clip->id + ".mp4")).string();
        }
        try {
            if (j.cached && !overlay) {
                ++sum.cached;
                sum.add(j.clip->id, *j.cached);
                continue;
            }
            long read = 0;
            const LandmarkTrack t = processClip(*j.clip, *tracker, j.cached ? &*j.cached : nullptr, overlayPath,
                                                [&] {
                                                    ++read;
                                                    progress(++done, total, j.clip->id);
                                                });
            total += read - j.frames;
            if (j.cached) {
                ++sum.cached;
            } else {
                writeLandmarkFile(j.lmPath, t);
            }
            sum.add(j.clip->id, t);
        } catch (const Error& e) {
            // One bad clip (truncated, undecodable) must not lose the others.
            ++sum.failed;
            std::fprintf(stderr, "\nhierface track: %s\n", e.what());
        }
    }
    bar.finish(std::to_string(sum.clips) + " clips");

    std::sort(sum.worst.begin(), sum.worst.end(),
              [](const WorstFrame& a, const WorstFrame& b) { return a.confidence < b.confidence; });
    std::printf("method %s: %d clips (%d up to date, %d failed), %ld frames, %ld faces found (%.1f %%)\n",
                method.c_str(), sum.clips, sum.cached, sum.failed, sum.frames, sum.faces,
                sum.frames ? 100.0 * sum.faces / sum.frames : 0.0);
    if (sum.faces) {
        std::printf("confidence: mean %.3f, worst %.3f\n", sum.confidenceSum / sum.faces, sum.worst.front().confidence);
        std::printf("worst frames:");
        for (int i = 0; i < kWorstFramesShown && i < static_cast<int>(sum.worst.size()); ++i)
            std::printf(" %s:%d (%.3f)", sum.worst[i].clip.c_str(), sum.worst[i].frame, sum.worst[i].confidence);
        std::printf("\n");
    }
    if (!jobs.empty()) std::printf("landmark files: %s\n", fsys::path(jobs.front().lmPath).parent_path().c_str());
    return sum.failed ? 1 : 0;
}

}  // namespace hf::cli
