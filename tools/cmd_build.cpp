// `hierface build CORPUS|CLIPS -o MODEL`: landmarks for every clip (cached
// files, tracked with dlib when missing), then every node of the layout
// (lib/model's buildSpeakerModel), written into the model file; then, unless
// --no-synth, the speech model (/speech, when the file has none) and the
// speech-driven synthesis models (/synth, as `hierface synth` trains them),
// so that one command makes a complete model. Groups of other stages
// (/speech, /tracker) in an existing model are kept; /synth is retrained
// (it pairs speech with the appearance parameters just rebuilt).
#include "commands.hpp"
#include "common_options.hpp"
#include "detail_stage.hpp"
#include "clip_tracking.hpp"
#include "synth_training.hpp"

#include "hierface/core/corpus.hpp"
#include "hierface/core/error.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/model/model_builder.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace fsys = std::filesystem;

namespace hf::cli {

namespace {

// The training clips' frames through the project's one media reader.
class ClipFrames : public model::FrameSource {
public:
    explicit ClipFrames(const std::vector<ClipEntry>& clips) : clips_(clips) {}
    void open(int index) override { reader_ = std::make_unique<gst::VideoReader>(clips_[index].videoPath); }
    bool next(cv::Mat& bgr) override
    {
        double pts;
        return reader_ && reader_->next(bgr, pts);
    }

private:
    const std::vector<ClipEntry>& clips_;
    std::unique_ptr<gst::VideoReader> reader_;
};

// Frames at the start of a clip that cannot be decoded (grey before the
// first key frame, GRID bbizzn) are no training frames, whatever a landmark
// file says about them: their landmarks are cleared and the clip named.
void leaveOutUndecodable(const std::vector<ClipEntry>& clips, std::vector<model::TrainingClip>& tracks)
{
    for (size_t i = 0; i < clips.size(); ++i) {
        const long n = gst::leadingCorruptedFrames(clips[i].videoPath);
        if (n == 0) continue;
        auto& frames = tracks[i].track.frames;
        for (long k = 0; k < n && k < static_cast<long>(frames.size()); ++k) {
            const LandmarkFrame blank;
            frames[static_cast<size_t>(k)].method = blank.method;
            frames[static_cast<size_t>(k)].confidence = 0.0;
            frames[static_cast<size_t>(k)].points = blank.points;
        }
        std::fprintf(stderr, "build: %s: the first %ld frames cannot be decoded (grey before the first key frame); "
                             "left out of training\n", clips[i].id.c_str(), n);
    }
}

// Landmarks of every clip: --landmarks DIR, else an up-to-date file of
// `hierface track` (any method; the user cache, then beside the clip), else
// dlib now, written to `place` for next time.
std::vector<model::TrainingClip> landmarksFor(const std::vector<ClipEntry>& clips, const std::string& dir,
                                              const LandmarkPlace& place, const std::string& predictor, int& tracked)
{
    std::vector<model::TrainingClip> out;
    std::vector<size_t> todo;  // indices into clips/out still to track
    std::vector<std::string> todoPath;
    for (const auto& c : clips) {
        if (!dir.empty()) {
            const std::string path = (fsys::path(dir) / (c.id + ".landmarks")).string();
            if (!fsys::exists(path)) throw IoError("no landmark file " + path + " for clip " + c.videoPath + ".");
            out.push_back({c.id, readLandmarkFile(path)});
            continue;
        }
        if (auto known = knownTrack(c)) {
            out.push_back({c.id, std::move(*known)});
        } else {
            todo.push_back(out.size());
            todoPath.push_back(landmarkPathFor(c, place));
            out.push_back({c.id, {}});
        }
    }
    tracked = static_cast<int>(todo.size());
    leaveOutUndecodable(clips, out);
    if (todo.empty()) return out;
    track::TrackerOptions opt;
    opt.dlib.predictorPath = predictor;
    track::LandmarkTracker tracker(opt);
    ProgressBar bar("track", static_cast<long>(todo.size()), "clips");
    for (size_t k = 0; k < todo.size(); ++k) {
        const size_t i = todo[k];
        out[i].track = processClip(clips[i], tracker, nullptr, {}, [] {});
        writeLandmarkFile(todoPath[k], out[i].track);
        bar.update(static_cast<long>(k + 1), clips[i].id);
    }
    bar.finish(std::to_string(todo.size()) + " clips tracked");
    return out;
}

double peakMemoryMiB()
{
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss / 1024.0;
}

}  // namespace

namespace {

struct BuildOptions {
    ClipSelection clips;
    std::string out;
    model::BuildOptions build;
    std::string sampling = shape::interpolationName(build.sampling);
    LandmarkInput landmarks;
    bool besideClips = false, noDetail = false, noSynth = false;
    std::string lut = "float16";
    std::string detail = kDefaultDetailNodes;
    SpeechNormalisationArgs norm;
    SynthTrainingArgs synth;
};

void declare(CLI::App& app, BuildOptions& o)
{
    addClipSelection(app, o.clips);
    addOut(app, o.out, "MODEL", "model file to write (.hface)")->required();
    option(app, "--layout", o.build.layout, "L", "node layout: model1, model2 or a layout file");
    option(app, "--energy", o.build.energy, "E", "variance kept by every model")->check(fraction());
    addLandmarkInput(app, o.landmarks, "DIR", "folder of <id>.landmarks files to use (e.g. a synthetic corpus' truth/)",
                      "dlib 68-point shape predictor for clips without landmarks");
    flag(app, "--beside-clips", o.besideClips,
         "write the landmark files of clips tracked now beside the clips, not in the user cache");
    option(app, "--threads", o.build.threads, "N", "worker threads")->check(atLeast(1));
    option(app, "--scratch", o.build.scratchDir, "DIR", "folder for the temporary texture files (default $TMPDIR or /tmp)");
    option(app, "--min-confidence", o.build.minConfidence, "C", "skip frames tracked with less confidence");
    option(app, "--max-modes", o.build.maxWorkingModes, "N",
           "cap on the modes of each texture PCA while it is built (time, memory and file size)");
    option(app, "--lut", o.lut, "PRECISION",
           "colour look-up tables stored as float16 (half the bytes, no measured loss) or float32")
        ->check(oneOf({"float16", "float32"}));
    option(app, "--sampling", o.sampling, "KIND",
           "how training frames are read into the shape-free frames: cubic (keeps the fine detail) or bilinear "
           "(models before issue 12)")
        ->check(oneOf({"cubic", "bilinear"}));
    option(app, "--detail", o.detail, "LIST",
           "detail layers added from the training frames, as `hierface detail --nodes` (NAME[:STRIDE[:GAIN]],...)");
    flag(app, "--no-detail", o.noDetail, "add no detail layers (hierface detail can add them later)");
    flag(app, "--no-synth", o.noSynth,
         "build the appearance model only: no /speech or /synth training (hierface synth does it later)");
    addSpeechNormalisation(app, o.norm, false, " of a /speech fitted now");
    addSynthOptions(app, o.synth);
}

}  // namespace

int runBuild(int argc, char** argv)
{
    BuildOptions bo;
    Parser p("build", "CORPUS_DIR|CLIP... -o MODEL [--layout model1|model2|FILE] [--energy E] [--clips LIST]",
             "Builds the hierarchical appearance model (every node of the layout: PDM, appearance, Y/I/Q\n"
             "models, colour look-up table) from the clips. Landmarks come from --landmarks DIR, else from\n"
             "up-to-date landmark files of `hierface track` (in the user cache, or beside the clip), else dlib\n"
             "tracks the clip now and writes the result into the user cache (beside the clip with\n"
             "--beside-clips). Then the speech-driven synthesis models (SAM, HMCM) are trained from the same\n"
             "clips, as `hierface synth` does (with a standardised speech PCA, normalised as --cmn/--cvn say,\n"
             "fitted first when the file has no /speech), unless --no-synth. An existing model file keeps its /speech and /tracker groups;\n"
             "its /synth is retrained (or kept untouched with --no-synth). Detail layers (--detail, as\n"
             "`hierface detail` adds them) come from the training frames' own patches unless --no-detail.\n"
             "Synthesis options: see below.");
    if (!p.parse(argc, argv, bo)) return 0;
    const std::string& out = bo.out;
    model::BuildOptions o = bo.build;
    o.workingEnergy = std::max(o.workingEnergy, o.energy);
    shape::parseInterpolation(bo.sampling, o.sampling);
    o.validate();
    const std::string& lut = bo.lut;
    const bool withSynth = !bo.noSynth;
    if (!bo.noDetail) o.detail = parseDetailNodes(bo.detail, model::DetailOptions{});
    const speech2face::SynthTrainingOptions synthOptions = bo.synth.resolve();  // fail before any work
    const speech2face::SpeechNormalisation norm = bo.norm.resolve();
    const texture::Layout layout = texture::resolveLayout(o.layout);  // fail before any tracking
    // The default list keeps the nodes this layout has; a list given is checked now, before any work.
    const auto inLayout = [&](const model::DetailRequest& s) {
        return std::any_of(layout.nodes.begin(), layout.nodes.end(), [&](const auto& n) { return n.name == s.node; });
    };
    auto& detail = o.detail;
    if (p.app.count("--detail") == 0)
        detail.erase(std::remove_if(detail.begin(), detail.end(), [&](const auto& s) { return !inLayout(s); }), detail.end());
    for (const auto& s : detail)
        if (!inLayout(s)) throw UsageError("--detail names node " + s.node + ", which layout " + o.layout + " lacks");

    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<ClipEntry> clips = resolveClips(bo.clips.inputs, bo.clips.clips);
    int tracked = 0;
    const std::vector<model::TrainingClip> training = landmarksFor(clips, bo.landmarks.landmarks, LandmarkPlace{{}, bo.besideClips},
                                                                 bo.landmarks.predictor, tracked);
    std::fprintf(stderr, "build: %zu clips (%d tracked now), layout %s (%zu nodes)\n", clips.size(), tracked,
                 o.layout.c_str(), layout.nodes.size());

    ClipFrames frames(clips);
    std::unique_ptr<ProgressBar> bar;
    std::string stage;
    const Progress progress = [&](long done, long total, const std::string& detail) {
        if (detail != stage) {
            if (bar) bar->finish();
            stage = detail;
            bar = std::make_unique<ProgressBar>(detail, total, "frames");
        }
        bar->update(done);
    };
    model::BuildReport report;
    model::SpeakerModel m = model::buildSpeakerModel(training, frames, o, progress, &report);
    if (bar) bar->finish();
    for (const auto& n : m.nodes)
        if (n.detail.rows() > 0) printDetailLayer(n.name, n.detail, 0);
    // float16 tables: GRID model 2 261 -> 185 MB, face PSNR of the test
    // split's resynthesis unchanged to 0.005 dB (docs/architecture.md).
    if (lut == "float16")
        for (auto& n : m.nodes)
            if (!n.lut.empty()) n.lut.setPrecision(model::LutPrecision::Float16);

    const bool exists = fsys::exists(out);
    bool staleSynth = false;
    if (exists) {
        const io::ModelReader check(out);  // refuse to overwrite a foreign file's groups blindly
        staleSynth = !withSynth && check.has(speech2face::kSynthGroup);
    }
    io::ModelWriter w = exists ? io::ModelWriter::update(out) : io::ModelWriter::create(out);
    m.save(w);
    w.commit();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    for (const auto& warn : report.warnings) std::fprintf(stderr, "warning: %s\n", warn.c_str());
    std::printf("frames: %lld used, %lld skipped, %lld without a face\n", static_cast<long long>(report.framesUsed),
                static_cast<long long>(report.framesSkipped), static_cast<long long>(report.framesNoFace));
    std::printf("%-12s %7s %6s %6s %6s %6s %6s %6s %8s\n", "node", "pixels", "pdm", "grey", "app", "Y", "I", "Q", "energy");
    for (const auto& n : m.nodes)
        std::printf("%-12s %7d %6d %6d %6d %6d %6d %6d %8.3f\n", n.name.c_str(), n.pixels(), n.pdm.modes(), n.grey.modes(),
                    n.appearance.modes(), n.y.modes(), n.i.modes(), n.q.modes(), n.appearance.combined().keptEnergy());
    std::printf("stages:");
    for (const auto& s : report.stages) std::printf(" %s %.1f s;", s.stage.c_str(), s.seconds);
    std::printf("\ntime %.1f s, peak memory %.0f MiB, model %s (%.1f MB)\n", seconds, peakMemoryMiB(), out.c_str(),
                fsys::file_size(out) / 1e6);
    std::fflush(stdout);
    if (staleSynth)
        std::fprintf(stderr, "warning: %s keeps its /synth, trained on the previous appearance model: retrain it with "
                             "`hierface synth`\n", out.c_str());
    if (!withSynth) return 0;
    try {
        trainSynthInto(out, m, clips, synthOptions, false, &norm);
    } catch (const std::exception& e) {
        throw DataError("the appearance model is written to " + out + ", but training its synthesis part failed: " +
                        e.what() + " (retry with `hierface synth` and other settings, or build with --no-synth)");
    }
    return 0;
}

}  // namespace hf::cli
