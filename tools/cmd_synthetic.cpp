// `hierface synthetic OUT_DIR`: generates a GRID-like corpus of a synthetic
// speaker with exact ground truth (lib/synthetic), encoding the clips as
// MPEG-1 program streams through hf::gst::MediaWriter.
#include "cli.hpp"
#include "commands.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/gst/media_writer.hpp"
#include "hierface/synthetic/corpus.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <vector>

namespace hf::cli {

namespace {

// Streams one clip into the writer frame by frame, each frame followed by
// its own 40 ms of audio so the muxer's queues stay short.
void encodeClip(const std::string& path, synthetic::SyntheticSpeaker& speaker, const synthetic::SyntheticClip& clip)
{
    const auto& ro = speaker.options().render;
    gst::MediaWriterOptions o;
    o.width = ro.width;
    o.height = ro.height;
    o.fpsNum = static_cast<int>(speaker.options().fps + 0.5);
    o.fpsDen = 1;
    o.sampleRate = clip.sampleRate;
    o.channels = 2;  // GRID's audio is stereo; both channels carry the voice
    o.container = gst::Container::MpegPs;
    gst::MediaWriter writer(path, o);
    cv::Mat frame;
    std::vector<float> stereo;
    const size_t n = clip.audio.size();
    size_t done = 0;
    const int frames = static_cast<int>(clip.frames.size());
    for (int k = 0; k < frames; ++k) {
        speaker.renderFrame(clip, k, frame);
        writer.writeVideo(frame);
        const size_t until = k + 1 == frames ? n
                                             : std::min(n, static_cast<size_t>((k + 1) * static_cast<double>(clip.sampleRate) /
                                                                               speaker.options().fps + 0.5));
        stereo.resize(2 * (until - done));
        for (size_t i = done; i < until; ++i) stereo[2 * (i - done)] = stereo[2 * (i - done) + 1] = clip.audio[i];
        writer.writeAudio(stereo.data(), until - done);
        done = until;
    }
    writer.finish();
}

}  // namespace

namespace {

struct SyntheticOptions {
    std::string out;
    synthetic::CorpusOptions corpus;
    bool framesOnly = false;
};

void declare(CLI::App& app, SyntheticOptions& o)
{
    app.add_option("OUT_DIR", o.out)->required();
    option(app, "--clips", o.corpus.clips, "N", "number of clips")->check(atLeast(1));
    option(app, "--seed", o.corpus.seed, "S", "random seed; the same seed gives the same corpus")->check(atLeast(0));
    flag(app, "--frames-only", o.framesOnly, "write PNG frames (frames/<id>/NNN.png) and WAV audio instead of encoded video");
}

}  // namespace

int runSynthetic(int argc, char** argv)
{
    SyntheticOptions so;
    Parser p("synthetic", "OUT_DIR [--clips N] [--seed S] [--frames-only]",
             "Generates a GRID-like corpus of a synthetic speaker (espeak-ng speech, a drawn face driven by it)\n"
             "with exact ground truth: video/<id>.mpg, align/<id>.align, truth/<id>.landmarks and\n"
             "truth/<id>.params.csv, splits/train.txt and test.txt, README.md.");
    if (!p.parse(argc, argv, so)) return 0;
    const std::string& out = so.out;
    const int clips = so.corpus.clips;
    const long long seed = static_cast<long long>(so.corpus.seed);

    if (synthetic::Espeak::findExecutable().empty())
        throw IoError("espeak-ng was not found on PATH; install it (Debian package espeak-ng, see "
                      "scripts/install-deps.sh) to generate synthetic speech.");
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec || !isWritableDir(out))
        throw IoError(out + ": cannot create or write the output folder" + (ec ? " (" + ec.message() + ")" : "") + ".");

    synthetic::CorpusOptions o = so.corpus;
    o.generator = "`hierface synthetic " + out + " --clips " + std::to_string(clips) + " --seed " + std::to_string(seed) +
                  (so.framesOnly ? " --frames-only`" : "`");
    ProgressBar bar("synthetic", clips, "clips");
    synthetic::ClipEncoder enc;
    if (!so.framesOnly) enc = encodeClip;
    const synthetic::CorpusSummary s = synthetic::writeCorpus(out, o, enc, bar.callback());
    bar.finish();
    std::printf("wrote %zu clips (%ld frames, %.1f s of audio) to %s in %.1f s (%.2f clips/s)\n", s.ids.size(), s.frames,
                s.audioSeconds, out.c_str(), s.elapsedSeconds, s.ids.size() / std::max(1e-9, s.elapsedSeconds));
    std::printf("splits: %d train, %d test; seed %lld; ground truth in %s/truth\n", s.train, s.test, seed, out.c_str());
    return 0;
}

}  // namespace hf::cli
