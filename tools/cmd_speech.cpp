// hierface speech CORPUS|CLIP... -o MODEL: fits the speech PCA of docs/method.md
// §7 (one model for the whole hierarchy) and stores it as /speech of a
// speaker model, creating the model or updating the group in place.
#include "audio_input.hpp"
#include "commands.hpp"
#include "common_options.hpp"

#include "hierface/audio/speech_pca.hpp"
#include "hierface/core/corpus.hpp"
#include "hierface/core/error.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/stats/pca.hpp"

#include <cstdio>
#include <filesystem>

namespace hf::cli {

namespace {

struct SpeechOptions {
    ClipSelection clips;
    std::string out;
    double energy = stats::PcaOptions{}.energy;
    SpeechNormalisationArgs norm;
    audio::MfccOptions mfcc;
    bool standardise = false;
};

void declare(CLI::App& app, SpeechOptions& o)
{
    addClipSelection(app, o.clips);
    addOut(app, o.out, "MODEL", "speaker model to create or update (.hface)")->required();
    option(app, "--energy", o.energy, "FRACTION", "variance the PCA keeps")->check(fraction());
    addSpeechNormalisation(app, o.norm, true);
    option(app, "--n-ceps", o.mfcc.numCeps, "N", "cepstra kept, c0 included");
    flag(app, "--deltas", o.mfcc.deltas, "append delta coefficients");
    flag(app, "--standardise", o.standardise,
         "divide each coefficient by its s.d. before the PCA (else c0, the log energy, dominates)");
}

}  // namespace

int runSpeech(int argc, char** argv)
{
    SpeechOptions o;
    Parser p("speech", "CORPUS_DIR|CLIP... -o MODEL [options]",
             "Fits the speech model (MFCC analysis + speech PCA) of the clips and writes it as the\n"
             "/speech group of MODEL. An existing model keeps all its other groups.");
    if (!p.parse(argc, argv, o)) return 0;
    const std::string& out = o.out;
    audio::MfccOptions opt = o.mfcc;
    opt.validate();
    const auto norm = o.norm.resolve();
    const auto cmn = norm.cmn;
    const auto cvn = norm.cvn;
    const int window = o.norm.window;
    const double energy = o.energy;
    const auto clips = resolveClips(o.clips.inputs, o.clips.clips);
    std::vector<Eigen::MatrixXf> features;
    features.reserve(clips.size());
    ProgressBar bar("speech features", static_cast<long>(clips.size()), "clips");
    long frames = 0;
    for (size_t i = 0; i < clips.size(); ++i) {
        features.push_back(audio::speechFeatures(readSpeech(clips[i].videoPath, opt.sampleRate, "speech"), opt, cmn,
                                                 window, cvn));
        frames += features.back().rows();
        bar.update(static_cast<long>(i + 1), clips[i].id);
    }
    bar.finish(std::to_string(frames) + " frames");

    const auto model = audio::SpeechModel::fit(features, opt, cmn, energy, window, o.standardise, cvn);
    const bool exists = std::filesystem::exists(out);
    auto writer = exists ? io::ModelWriter::update(out) : io::ModelWriter::create(out);
    model.save(writer);
    writer.commit();
    std::printf("speech model: %zu clips, %ld frames, cmn=%s cvn=%s, %d dims -> %d modes (%.1f%% of the variance) in %s "
                "(%s)\n",
                clips.size(), frames, audio::cmnModeName(cmn), audio::cvnModeName(cvn), model.featureDims(), model.modes(),
                100.0 * model.pca().keptEnergy(), out.c_str(), exists ? "updated" : "created");
    return 0;
}

}  // namespace hf::cli
