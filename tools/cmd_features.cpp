// hierface features AUDIO [-o FILE]: 50 Hz MFCC (or speech-PCA) features of
// one audio file or clip, the same analysis the mfcc element runs.
#include "audio_input.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "feature_output.hpp"

#include "hierface/audio/mfcc.hpp"
#include "hierface/audio/speech_pca.hpp"
#include "hierface/io/model_file.hpp"

#include <cstdio>

namespace hf::cli {

int runFeatures(int argc, char** argv)
{
    const audio::MfccOptions defaults;
    ArgParser p("features", "AUDIO [-o FILE] [options]",
                "Computes speech features of AUDIO (a WAV/FLAC/... file or any clip with sound) at 50 Hz:\n"
                "20 ms Hamming windows, mel filterbank, log, DCT (docs/method.md §7). Writes CSV with a header\n"
                "row and one row per frame, or .npy when FILE ends in .npy; without -o, CSV to stdout.\n"
                "With --model, outputs the model's speech-PCA features using the model's own analysis\n"
                "options (the other analysis options are then ignored).");
    p.option("out", "FILE", "output file (.csv or .npy); '-' = stdout", "-");
    p.option("model", "MODEL", "speaker model (.hface) whose /speech PCA to apply");
    p.option("rate", "HZ", "analysis sample rate", std::to_string(defaults.sampleRate));
    p.option("n-filters", "N", "mel filters", std::to_string(defaults.numFilters));
    p.option("n-ceps", "N", "cepstra kept, c0 included", std::to_string(defaults.numCeps));
    p.option("pre-emphasis", "K", "pre-emphasis coefficient (0 = off)", "0");
    p.flag("deltas", "append delta coefficients");
    p.flag("delta-deltas", "append delta-delta coefficients too (implies --deltas)");
    p.option("cmn", "MODE", "cepstral mean normalisation: none, utterance or running", "utterance");
    p.option("cmn-window", "FRAMES", "window of running CMN and CVN", "150");
    p.option("cvn", "MODE", "variance normalisation per coefficient: auto (the kind of --cmn), none, utterance or running",
             "auto");
    p.positionals(1, 1);
    if (!p.parse(argc, argv)) return 0;
    const std::string input = p.args()[0];

    Eigen::MatrixXf features;
    std::vector<std::string> names;
    double frameSeconds = 0.02;
    if (p.has("model")) {
        const auto model = audio::SpeechModel::load(io::ModelReader(p.get("model")));
        const auto& opt = model.mfccOptions();
        const auto samples = readSpeech(input, opt.sampleRate, "features");
        features = model.apply(model.features(samples)).cast<float>();
        names = featureColumnNames(static_cast<int>(features.cols()), opt.numCeps, true);
        frameSeconds = opt.frameShiftMs / 1000.0;
    } else {
        audio::MfccOptions opt;
        opt.sampleRate = p.getInt("rate");
        opt.numFilters = p.getInt("n-filters");
        opt.numCeps = p.getInt("n-ceps");
        opt.preEmphasis = p.getDouble("pre-emphasis");
        opt.deltaDeltas = p.has("delta-deltas");
        opt.deltas = p.has("deltas") || opt.deltaDeltas;
        opt.validate();
        const auto cmn = audio::parseCmnMode(p.get("cmn"));
        const auto cvn = audio::resolveCvnMode(p.get("cvn"), cmn);
        const int window = p.getInt("cmn-window");
        const auto samples = readSpeech(input, opt.sampleRate, "features");
        features = audio::speechFeatures(samples, opt, cmn, window, cvn);
        names = featureColumnNames(static_cast<int>(features.cols()), opt.numCeps, false);
        frameSeconds = opt.frameShiftMs / 1000.0;
    }
    writeFeatures(p.get("out"), features, frameSeconds, names);
    if (p.get("out") != "-")
        std::fprintf(stderr, "hierface features: %s: %ld frames x %ld dims -> %s\n", input.c_str(),
                     static_cast<long>(features.rows()), static_cast<long>(features.cols()), p.get("out").c_str());
    return 0;
}

}  // namespace hf::cli
