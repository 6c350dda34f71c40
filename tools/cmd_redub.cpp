// hierface redub --model M --audio SPEECH --background VIDEO -o OUT.mp4:
// the speech-driven mouth of a model, driven by new speech, pasted into
// background footage, encoded with the new speech (hierface/gst/redub_job.hpp
// has the pipeline). --pairs FILE runs many jobs with one model.
#include "audio_input.hpp"
#include "commands.hpp"
#include "common_options.hpp"
#include "footage_landmarks.hpp"
#include "video_output.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/landmark_file.hpp"
#include "hierface/eval/face_fit.hpp"
#include "hierface/gst/redub_job.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

namespace hf::cli {

using namespace gst;

namespace {

Fit parseFit(const std::string& name)
{
    if (name == "hold") return Fit::Hold;
    if (name == "loop") return Fit::Loop;
    if (name == "trim") return Fit::Trim;
    throw UsageError("--fit must be hold, loop or trim, not '" + name + "'");
}

// The background's landmarks per frame (NaN rows: no face): the job's or the
// options' landmark file when set, else (the main face, or --face N) the
// cache of hierface track or dlib (footageLandmarks).
BackgroundTrack backgroundLandmarks(const RedubJob& job, const RedubOptions& o)
{
    const std::string file = job.landmarks.empty() ? o.landmarks : job.landmarks;
    if (file.empty()) {
        ClipEntry clip{std::filesystem::path(job.background).stem().string(), job.background, ""};
        return footageLandmarks(clip, o.predictor, o.face);
    }
    const LandmarkTrack track = readLandmarkFile(file);
    std::vector<Landmarks> out;
    for (const LandmarkFrame& f : track.frames) {
        if (f.index < 0) continue;
        if (size_t(f.index) >= out.size()) out.resize(size_t(f.index) + 1, Landmarks::Constant(std::nan("")));
        if (f.hasFace()) out[size_t(f.index)] = f.points;
    }
    return {out, "the face of " + file};
}

// The job's inputs the pipeline cannot read itself; the speech is read whole
// once for its length and the warnings of readSpeech.
RedubSources sourcesFor(const RedubModel& model, const RedubOptions& o)
{
    const int rate = model.speech.mfccOptions().sampleRate;
    return {[rate](const RedubJob& job) { return double(readSpeech(job.speech, rate, "redub").size()) / rate; },
            [o](const RedubJob& job) { return backgroundLandmarks(job, o); }};
}

struct PairRow {
    int line = 0;
    RedubJob job;
};

// "SPEECH BACKGROUND OUTPUT [LANDMARKS]" per line; blank lines and #
// comments skipped.
// A malformed line is kept with an empty job so it is reported in turn.
std::vector<PairRow> readPairs(const std::string& path)
{
    std::ifstream in(path);
    if (!in) throw IoError(withPath(path, "cannot be opened."));
    std::vector<PairRow> rows;
    std::string text;
    for (int line = 1; std::getline(in, text); ++line) {
        const size_t hash = text.find('#');
        if (hash != std::string::npos) text.erase(hash);
        std::istringstream fields(text);
        std::vector<std::string> f;
        for (std::string w; fields >> w;) f.push_back(w);
        if (f.empty()) continue;
        PairRow r;
        r.line = line;
        if (f.size() == 3 || f.size() == 4) r.job = {f[0], f[1], f[2], f.size() == 4 ? f[3] : ""};
        rows.push_back(r);
    }
    return rows;
}

void printResult(const RedubJob& job, const RedubResult& r)
{
    for (const auto& w : r.warnings) std::fprintf(stderr, "hierface redub: warning: %s\n", w.c_str());
    std::printf("redub: %s onto %s: %ld frames (%.2f s; speech %.2f s; %ld without a face (%ld of them faded out for a "
                "head turn, %ld more fading); %ld bridged; %s; face fit %.2f x the training residual; face %.2f x "
                "the model's size) in %.1f s (CPU %.1f s) -> %s\n",
                job.speech.c_str(), job.background.c_str(), r.frames, r.outSeconds, r.speechSeconds, r.passedThrough,
                r.turnedAway, r.fading, r.bridged, r.face.c_str(), r.residualRatio, r.faceScale, r.wallSeconds,
                r.cpuSeconds, job.out.c_str());
}

struct RedubCommandOptions {
    std::string model, audio, background, out, pairs, fit = "hold", region = "mouth";
    RedubOptions job;  // the pipeline's options, with their defaults
    bool noScaleFit = false, noColourMatch = false, printRegion = false, check = false;
    RedubCommandOptions() { job.predictor = track::kDefaultPredictorPath; }
};

void declare(CLI::App& app, RedubCommandOptions& o)
{
    RedubOptions& j = o.job;
    option(app, "--model", o.model, "MODEL", "speaker model with /speech and /synth (hierface build, hierface synth)")
        ->required();
    option(app, "--audio", o.audio, "SPEECH", "the new speech: any audio file or clip (any rate and channel count)");
    option(app, "--background", o.background, "VIDEO", "the footage to re-dub");
    addOut(app, o.out, "OUT.mp4", "output file (MP4)");
    option(app, "--pairs", o.pairs, "FILE", "many jobs: lines of SPEECH BACKGROUND OUTPUT [LANDMARKS FILE]");
    option(app, "--fit", o.fit, "MODE", "hold, loop or trim (see above)")->check(oneOf({"hold", "loop", "trim"}));
    option(app, "--region", o.region, "R", "mouth (the speech-driven nodes' region) or face")->check(oneOf({"mouth", "face"}));
    option(app, "--keyframes", j.keyframes, "FILE",
           "keyframe file animating eyes and brows (docs/file-formats.md), for --region face");
    flag(app, "--blink", j.blink, "blink automatically (for --region face)");
    option(app, "--landmarks", j.landmarks, "FILE", "landmark file of the background (single job)");
    option(app, "--face", j.face, "N",
           "which face of the background: 0 = the main one (largest and most frequent), 1 the next... "
           "(-1: the main one, unasked)")
        ->check(atLeast(-1));
    addPredictor(app, j.predictor);
    addQuality(app, j.quality);
    addFeather(app, j.feather, "blend width at the pasted region's border, pixels");
    flag(app, "--no-scale-fit", o.noScaleFit, "fit the face by rotation and translation only, drawn at the model's size (the "
                                              "thesis's paste; footage at the model's size only)");
    flag(app, "--no-colour-match", o.noColourMatch, "keep the model's colours: do not fit the face's light to the footage's "
                                                    "skin at the paste border");
    option(app, "--method", j.method, "M", "default (the model's), hmcm, sam, nn or mlp")
        ->check(oneOf({"default", "hmcm", "sam", "nn", "mlp"}));
    option(app, "--search", j.search, "S", "default (the model's), thesis or viterbi")
        ->check(oneOf({"default", "thesis", "viterbi"}));
    option(app, "--post-filter", j.postFilter, "F", "default (the model's), on or off")->check(oneOf({"default", "on", "off"}));
    option(app, "--join-weight", j.joinWeight, "W", "Viterbi join weight (-1: the model's)")
        ->check(CLI::Validator(
            [](std::string& v) {
                const double w = std::strtod(v.c_str(), nullptr);
                return w >= 0 || w == -1.0 ? "" : "must be >= 0 (or -1)";
            },
            ""));
    option(app, "--beam", j.beam, "N", "Viterbi beam (0: the model's)")->check(atLeast(0));
    option(app, "--max-segment", j.maxSegment, "N", "frames decoded at most at once (cut at a pause)")->check(atLeast(8));
    flag(app, "--print-region", o.printRegion, "print the model's speech-driven region (bgcompose region=...) and exit");
    flag(app, "--check", o.check, "only measure how well each background's face fits the model, print it and exit");
}

}  // namespace

int runRedub(int argc, char** argv)
{
    RedubCommandOptions c;
    Parser p("redub", "--model MODEL --audio SPEECH --background VIDEO -o OUT.mp4 | --pairs FILE [options]",
             "Re-dubs footage with new speech: the model's speech-driven nodes (hmcmsynth) follow SPEECH, the\n"
             "rendered face (hierrecon) is pasted into VIDEO at its tracked landmarks (bgcompose), and OUT.mp4\n"
             "holds that video (H.264) with SPEECH as its sound (AAC). By default only the region of the\n"
             "speech-driven nodes is pasted (model 2: the mouth, jaw and nose base), so the footage keeps its own\n"
             "eyes, blinks and brows; --region face replaces the whole face (animate its eyes with --keyframes\n"
             "or --blink).\n"
             "Footage of any size and light: the face is fitted with its scale and drawn at the size it is pasted\n"
             "at (the median over the background's frames), and its light is fitted to the footage's skin along\n"
             "the paste border (--no-scale-fit, --no-colour-match turn these off).\n"
             "Lengths (--fit): hold (default) lasts as long as the speech, holding the background's last frame\n"
             "when the speech is longer; loop lasts as long as the speech, starting the background again; trim\n"
             "lasts as long as the shorter of the two (the sound is cut with it).\n"
             "The background's landmarks come from --landmarks FILE, else the cache of hierface track, else dlib\n"
             "(then cached). Warnings: a background without a face (it passes through unchanged), a face that\n"
             "fits the model badly (its mouth-node residual above " +
                    std::to_string(int(eval::kBadFitRatio)) +
                    " times the model's training residual), silent or clipped speech.\n"
                "--pairs FILE runs one job per line \"SPEECH BACKGROUND OUTPUT [LANDMARKS]\" (# comments) with one model;\n"
                "a bad line is reported by its number, the other lines are still done, and the exit status is 1.\n"
                "Each output is written to a temporary file and renamed when complete.");
    if (!p.parse(argc, argv, c)) return 0;

    RedubOptions o = c.job;
    o.fit = parseFit(c.fit);
    o.wholeFace = c.region == "face";
    o.scaleFit = !c.noScaleFit;
    o.colourMatch = !c.noColourMatch;

    std::vector<PairRow> rows;
    if (!c.pairs.empty()) {
        if (!c.audio.empty() || !c.background.empty() || !c.out.empty() || !o.landmarks.empty())
            throw UsageError("--pairs replaces --audio, --background, -o and --landmarks");
        rows = readPairs(c.pairs);
        if (rows.empty()) throw UsageError("--pairs " + c.pairs + " lists no jobs");
    } else if (c.check) {
        if (c.background.empty()) throw UsageError("--check needs --background VIDEO (or --pairs FILE)");
        rows.push_back({0, {"", c.background, "", ""}});
    } else if (!c.printRegion) {
        if (c.audio.empty() || c.background.empty() || c.out.empty())
            throw UsageError("--audio SPEECH, --background VIDEO and -o OUT.mp4 are required (or --pairs FILE)");
        rows.push_back({0, {c.audio, c.background, c.out, ""}});
    }

    const RedubModel model = loadRedubModel(c.model);
    if (c.printRegion) {
        std::printf("%s\n", model.mouthRegion.c_str());
        return 0;
    }
    if (c.check) {
        int bad = 0;
        for (const PairRow& r : rows) {
            if (r.job.background.empty()) continue;
            const std::vector<Landmarks> lm = backgroundLandmarks(r.job, o).landmarks;
            const long faces = long(std::count_if(lm.begin(), lm.end(), [](const Landmarks& l) { return l.allFinite(); }));
            const double ratio = backgroundResidualRatio(model, r.job.background, lm);
            const bool poor = faces == 0 || !(ratio <= eval::kBadFitRatio);
            bad += poor;
            std::printf("check: %s: face in %ld of %zu frames, %s residual %.2f x the model's training residual%s\n",
                        r.job.background.c_str(), faces, lm.size(), model.synth.nodes.front().c_str(), ratio,
                        poor ? " (poor fit)" : "");
        }
        return bad ? 1 : 0;
    }
    if (c.pairs.empty()) {
        printResult(rows.front().job, redub(model, rows.front().job, sourcesFor(model, o), o));
        return 0;
    }
    int failed = 0;
    for (const PairRow& r : rows) {
        const std::string where = c.pairs + ":" + std::to_string(r.line);
        if (r.job.out.empty()) {
            std::fprintf(stderr, "hierface redub: %s: expected SPEECH BACKGROUND OUTPUT [LANDMARKS].\n", where.c_str());
            ++failed;
            continue;
        }
        try {
            printResult(r.job, redub(model, r.job, sourcesFor(model, o), o));
        } catch (const std::exception& e) {
            std::fprintf(stderr, "hierface redub: %s: %s\n", where.c_str(), e.what());
            ++failed;
        }
    }
    if (failed) std::fprintf(stderr, "hierface redub: %d of %zu jobs failed.\n", failed, rows.size());
    return failed ? 1 : 0;
}

}  // namespace hf::cli
