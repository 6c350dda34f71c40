// hierface speech CORPUS|CLIP... -o MODEL: fits the speech PCA of docs/method.md
// §7 (one model for the whole hierarchy) and stores it as /speech of a
// speaker model, creating the model or updating the group in place.
#include "audio_input.hpp"
#include "cli.hpp"
#include "commands.hpp"

#include "hierface/audio/speech_pca.hpp"
#include "hierface/core/corpus.hpp"
#include "hierface/core/error.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/io/model_file.hpp"

#include <cstdio>
#include <filesystem>

namespace hf::cli {

int runSpeech(int argc, char** argv)
{
    ArgParser p("speech", "CORPUS_DIR|CLIP... -o MODEL [options]",
                "Fits the speech model (MFCC analysis + speech PCA) of the clips and writes it as the\n"
                "/speech group of MODEL. An existing model keeps all its other groups.");
    p.option("out", "MODEL", "speaker model to create or update (.hface)");
    p.option("clips", "LIST", "id list selecting clips of a corpus folder (e.g. splits/train.txt)");
    p.option("energy", "FRACTION", "variance the PCA keeps", "0.98");
    p.option("cmn", "MODE", "cepstral mean normalisation: none, utterance or running", "utterance");
    p.option("cmn-window", "FRAMES", "window of running CMN and CVN", std::to_string(audio::RunningCmn::kDefaultWindowFrames));
    p.option("cvn", "MODE", "variance normalisation per coefficient: auto (the kind of --cmn), none, utterance or running",
             "auto");
    p.option("n-ceps", "N", "cepstra kept, c0 included", "13");
    p.flag("deltas", "append delta coefficients");
    p.flag("standardise", "divide each coefficient by its s.d. before the PCA (else c0, the log energy, dominates)");
    p.positionals(1, -1);
    if (!p.parse(argc, argv)) return 0;
    if (!p.has("out")) throw UsageError("-o MODEL is required");
    const std::string out = p.get("out");

    audio::MfccOptions opt;
    opt.numCeps = p.getInt("n-ceps");
    opt.deltas = p.has("deltas");
    opt.validate();
    const auto cmn = audio::parseCmnMode(p.get("cmn"));
    const auto cvn = audio::resolveCvnMode(p.get("cvn"), cmn);
    const int window = p.getInt("cmn-window");
    if (window < 1) throw UsageError("--cmn-window must be at least 1");
    const double energy = p.getDouble("energy");
    if (!(energy > 0.0 && energy <= 1.0)) throw UsageError("--energy must be within (0, 1]");

    const auto clips = resolveClips(p.args(), p.get("clips"));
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

    const auto model = audio::SpeechModel::fit(features, opt, cmn, energy, window, p.has("standardise"), cvn);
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
