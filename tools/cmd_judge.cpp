// `hierface judge TRUTH SYNTH...`: the lip-sync judge (lib/eval) on pairs of
// videos, dlib landmarks on both sides over hf::gst::VideoReader frames (or
// landmark files given instead), one JSON line per pair.
#include "commands.hpp"
#include "common_options.hpp"

#include "hierface/core/corpus.hpp"
#include "hierface/core/error.hpp"
#include "hierface/core/landmark_file.hpp"
#include "hierface/core/word_alignment.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/eval/detail_meter.hpp"
#include "hierface/eval/judge.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/track/dlib_landmarker.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace fsys = std::filesystem;

namespace hf::cli {

namespace {

using Series = std::vector<Landmarks>;

struct Pair {
    std::string truth, synth;  // as named in the output
    std::string truthSource, synthSource;  // where their landmarks come from
};

bool isLandmarkFile(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::string head(18, '\0');
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    return in.gcount() == static_cast<std::streamsize>(head.size()) && head == "hierface-landmarks";
}

// Frames are placed by their index; frames the file lacks or marks "none"
// have no face (NaN points), whatever numbers a hand edit left there.
Series seriesFromFile(const std::string& path)
{
    const LandmarkTrack t = readLandmarkFile(path);
    int n = 0;
    for (const auto& f : t.frames) n = std::max(n, f.index + 1);
    Series s(n, Landmarks::Constant(std::numeric_limits<double>::quiet_NaN()));
    for (const auto& f : t.frames)
        if (f.hasFace() && f.index >= 0) s[f.index] = f.points;
    return s;
}

Series seriesFromVideo(const std::string& path, track::DlibLandmarker& dlib)
{
    gst::VideoReader reader(path);
    dlib.reset();
    Series s;
    cv::Mat bgr, gray;
    double pts = 0;
    while (reader.next(bgr, pts)) {
        track::toGray(bgr, false, gray);
        const track::DlibResult d = dlib.process(gray);
        s.push_back(d.found ? d.points : Landmarks::Constant(std::numeric_limits<double>::quiet_NaN()));
    }
    for (const auto& w : reader.warnings()) std::fprintf(stderr, "hierface judge: warning: %s\n", w.c_str());
    return s;
}

// Landmarks of one side, read once per process even when the path is in
// several pairs (the baselines pair every clip twice).
class LandmarkSource {
public:
    explicit LandmarkSource(const track::DlibOptions& options) : options_(options) {}

    const Series& get(const std::string& path)
    {
        const auto it = cache_.find(path);
        if (it != cache_.end()) return it->second;
        std::error_code ec;
        if (!fsys::exists(path, ec)) throw IoError(withPath(path, "no such file."));
        Series s;
        if (isLandmarkFile(path)) {
            s = seriesFromFile(path);
        } else {
            if (!dlib_) dlib_ = std::make_unique<track::DlibLandmarker>(options_);
            s = seriesFromVideo(path, *dlib_);
        }
        if (s.empty()) throw DataError(withPath(path, "has no frames."));
        int faces = 0;
        for (const auto& p : s) faces += eval::hasFace(p);
        if (!faces)
            throw DataError(withPath(path, "no face was found in any of its " + std::to_string(s.size()) + " frames."));
        return cache_.emplace(path, std::move(s)).first->second;
    }

private:
    track::DlibOptions options_;
    std::unique_ptr<track::DlibLandmarker> dlib_;  // loaded on the first video
    std::map<std::string, Series> cache_;
};

// Sharpness and flicker of SYNTH against TRUTH (lib/eval detail_meter.hpp):
// both videos decoded side by side over their common prefix, boxes placed
// by TRUTH's landmarks. Still stretches come from TRUTH's GRID alignment
// (`align`, else <id>.align beside the clip or in a sibling align/); none
// found leaves flicker null.
eval::DetailResult measureDetail(const std::string& truth, const std::string& synth, const Series& truthPoints,
                                 const std::string& align)
{
    gst::VideoReader a(truth), b(synth);
    if (a.width() != b.width() || a.height() != b.height())
        throw DataError(truth + " vs " + synth + ": the videos differ in size, so their pictures cannot be compared.");
    std::string alignPath = align;
    if (alignPath.empty() && isClipFile(truth)) alignPath = resolveClips({truth}).front().alignPath;
    std::vector<bool> still;
    if (!alignPath.empty())
        still = eval::stillFrames(readWordAlignment(alignPath), a.fps(), static_cast<int>(truthPoints.size()));
    eval::DetailMeter meter(std::move(still));
    cv::Mat fa, fb;
    double pa = 0, pb = 0;
    for (size_t t = 0; t < truthPoints.size() && a.next(fa, pa) && b.next(fb, pb); ++t) meter.add(fa, fb, truthPoints[t]);
    return meter.result();
}

// "TRUTH SYNTH" per line, '#' comments; relative paths are taken relative
// to the pairs file's folder, so a list travels with its clips.
std::vector<Pair> readPairs(const std::string& path)
{
    std::istringstream in(readTextFile(path));
    const fsys::path base = fsys::path(path).parent_path();
    std::vector<Pair> pairs;
    std::string line;
    for (int no = 1; std::getline(in, line); ++no) {
        const auto hash = line.find('#');
        if (hash != std::string::npos) line.erase(hash);
        std::istringstream fields(line);
        std::vector<std::string> f;
        for (std::string w; fields >> w;) f.push_back(w);
        if (f.empty()) continue;
        if (f.size() != 2)
            throw FormatError(withPath(path, "line " + std::to_string(no) + " has " + std::to_string(f.size()) +
                                                 " fields; expected the two paths TRUTH SYNTH."));
        for (auto& p : f)
            if (fsys::path(p).is_relative()) p = (base / p).string();
        pairs.push_back({f[0], f[1], f[0], f[1]});
    }
    if (pairs.empty()) throw FormatError(withPath(path, "lists no TRUTH SYNTH pairs."));
    return pairs;
}

}  // namespace

namespace {

struct JudgeOptions {
    std::vector<std::string> videos;
    std::string pairs, out, landmarksTruth, landmarksSynth, align;
    int maxLag = 5;
    bool noDetail = false;
    track::DlibOptions dlib;
    JudgeOptions() { dlib.detectInterval = 1; }  // see runJudge
};

void declare(CLI::App& app, JudgeOptions& o)
{
    app.add_option("VIDEO", o.videos);
    option(app, "--pairs", o.pairs, "FILE", "more pairs, one 'TRUTH SYNTH' per line (relative to FILE's folder)");
    addOut(app, o.out, "FILE", "write the JSON lines to FILE (atomically) instead of stdout");
    option(app, "--max-lag", o.maxLag, "N", "largest shift searched, in frames")->check(atLeast(0));
    option(app, "--landmarks-truth", o.landmarksTruth, "F", "one pair only: TRUTH's landmarks from landmark file F");
    option(app, "--landmarks-synth", o.landmarksSynth, "F", "one pair only: SYNTH's landmarks from landmark file F");
    addPredictor(app, o.dlib.predictorPath);
    option(app, "--align", o.align, "F",
           "one pair only: TRUTH's GRID word alignment (default: <id>.align beside it or in ../align)");
    flag(app, "--no-detail", o.noDetail, "skip the picture comparison (sharpness, flicker)");
    option(app, "--detect-interval", o.dlib.detectInterval, "N", "run dlib's face detector every N frames (1 = every frame)")
        ->check(atLeast(1));
}

}  // namespace

int runJudge(int argc, char** argv)
{
    JudgeOptions o;
    Parser p("judge",
             "TRUTH SYNTH [TRUTH2 SYNTH2 ...] [--pairs FILE] [-o OUT.jsonl] [--max-lag 5] "
             "[--landmarks-truth F] [--landmarks-synth F] [--align F] [--no-detail]",
             "Lip-sync judge: finds the 68 dlib landmarks in every frame of both videos and prints one JSON\n"
             "line per pair: r0 (correlation of the inner-lip opening at zero lag), lag (the best shift in\n"
             "-max-lag..+max-lag frames, positive = SYNTH late) with its r_lag, and lmd (mean mouth landmark\n"
             "distance, centroids removed), both openings and lmd in units of TRUTH's median eye distance.\n"
             "Videos of unequal length are compared over the common prefix (truth_frames, synth_frames);\n"
             "frames without a face on either side are skipped (valid). When both sides are videos, the\n"
             "pictures are compared too: sharp_mouth and sharp_face (variance of the Laplacian of the grey\n"
             "mouth box 48-67 and inner face 17-67, padded 20 %, SYNTH over TRUTH) and flicker (mean\n"
             "frame-to-frame change of the mouth box in TRUTH's still stretches, GRID 'sil' 2 frames in from\n"
             "each edge, SYNTH over TRUTH). A landmark file (docs/file-formats.md) may stand in for either\n"
             "video.");
    if (!p.parse(argc, argv, o)) return 0;

    const auto& args = o.videos;
    if (args.size() % 2) throw UsageError("videos come in TRUTH SYNTH pairs, but an odd number (" + std::to_string(args.size()) + ") was given");
    std::vector<Pair> pairs;
    for (size_t i = 0; i < args.size(); i += 2) pairs.push_back({args[i], args[i + 1], args[i], args[i + 1]});
    if (!o.pairs.empty()) {
        const auto more = readPairs(o.pairs);
        pairs.insert(pairs.end(), more.begin(), more.end());
    }
    if (pairs.empty()) throw UsageError("give at least one TRUTH SYNTH pair (or --pairs FILE)");
    if (!o.landmarksTruth.empty() || !o.landmarksSynth.empty()) {
        if (pairs.size() != 1) throw UsageError("--landmarks-truth and --landmarks-synth apply to exactly one pair");
        if (!o.landmarksTruth.empty()) pairs[0].truthSource = o.landmarksTruth;
        if (!o.landmarksSynth.empty()) pairs[0].synthSource = o.landmarksSynth;
    }
    if (!o.align.empty() && pairs.size() != 1) throw UsageError("--align applies to exactly one pair");
    const int maxLag = o.maxLag;

    // Every frame is detected afresh by default: carrying the face box from
    // the previous frame's landmarks ties frame t to t-1 (the box follows
    // the jaw), which smears the very timing the judge measures, and would
    // treat TRUTH and SYNTH differently whenever one of them re-detects.
    track::DlibOptions dlibOptions = o.dlib;
    dlibOptions.validate();
    LandmarkSource source(dlibOptions);

    std::string out;
    int failed = 0, done = 0;
    const auto start = std::chrono::steady_clock::now();
    for (const auto& pair : pairs) {
        try {
            const Series& truth = source.get(pair.truthSource);
            const Series& synth = source.get(pair.synthSource);
            eval::JudgeResult r;
            try {
                r = eval::judge(truth, synth, maxLag);
            } catch (const DataError& e) {
                throw DataError(pair.truth + " vs " + pair.synth + ": " + e.what());
            }
            // The pictures need both videos; a landmark file on either side has none.
            std::optional<eval::DetailResult> detail;
            std::error_code ec;
            const bool videos = fsys::is_regular_file(pair.truth, ec) && fsys::is_regular_file(pair.synth, ec) &&
                                !isLandmarkFile(pair.truth) && !isLandmarkFile(pair.synth);
            if (!o.noDetail && videos)
                detail = measureDetail(pair.truth, pair.synth, truth, o.align);
            const std::string line = eval::toJsonLine(r, pair.truth, pair.synth, detail ? &*detail : nullptr) + "\n";
            if (!o.out.empty()) {
                out += line;
            } else {
                std::fputs(line.c_str(), stdout);
                std::fflush(stdout);
            }
            ++done;
        } catch (const Error& e) {
            // One unreadable clip must not lose the other pairs' figures.
            ++failed;
            std::fprintf(stderr, "hierface judge: %s\n", e.what());
        }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!o.out.empty() && done) writeTextAtomically(o.out, out);
    if (done)
        std::fprintf(stderr, "judge: %d pairs in %.1f s (%.2f s per pair)%s\n", done, seconds,
                     seconds / (done + failed), failed ? (", " + std::to_string(failed) + " failed").c_str() : "");
    return failed ? 1 : 0;
}

}  // namespace hf::cli
