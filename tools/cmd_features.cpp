// hierface features AUDIO [-o FILE]: 50 Hz MFCC (or speech-PCA) features of
// one audio file or clip, the same analysis the mfcc element runs.
#include "audio_input.hpp"
#include "commands.hpp"
#include "common_options.hpp"
#include "feature_output.hpp"

#include "hierface/audio/mfcc.hpp"
#include "hierface/audio/speech_pca.hpp"
#include "hierface/io/model_file.hpp"

#include <cstdio>

namespace hf::cli {

namespace {

struct FeaturesOptions {
    std::string input, out = "-", model;
    audio::MfccOptions mfcc;
    SpeechNormalisationArgs norm;
};

void declare(CLI::App& app, FeaturesOptions& o)
{
    app.add_option("AUDIO", o.input)->required();
    addOut(app, o.out, "FILE", "output file (.csv or .npy); '-' = stdout");
    option(app, "--model", o.model, "MODEL", "speaker model (.hface) whose /speech PCA to apply");
    option(app, "--rate", o.mfcc.sampleRate, "HZ", "analysis sample rate");
    option(app, "--n-filters", o.mfcc.numFilters, "N", "mel filters");
    option(app, "--n-ceps", o.mfcc.numCeps, "N", "cepstra kept, c0 included");
    option(app, "--pre-emphasis", o.mfcc.preEmphasis, "K", "pre-emphasis coefficient (0 = off)");
    flag(app, "--deltas", o.mfcc.deltas, "append delta coefficients");
    flag(app, "--delta-deltas", o.mfcc.deltaDeltas, "append delta-delta coefficients too (implies --deltas)");
    addSpeechNormalisation(app, o.norm, true);
}

}  // namespace

int runFeatures(int argc, char** argv)
{
    FeaturesOptions o;
    Parser p("features", "AUDIO [-o FILE] [options]",
             "Computes speech features of AUDIO (a WAV/FLAC/... file or any clip with sound) at 50 Hz:\n"
             "20 ms Hamming windows, mel filterbank, log, DCT (docs/method.md §7). Writes CSV with a header\n"
             "row and one row per frame, or .npy when FILE ends in .npy; without -o, CSV to stdout.\n"
             "With --model, outputs the model's speech-PCA features using the model's own analysis\n"
             "options (the other analysis options are then ignored).");
    if (!p.parse(argc, argv, o)) return 0;
    const std::string& input = o.input;

    Eigen::MatrixXf features;
    std::vector<std::string> names;
    double frameSeconds = 0.02;
    if (!o.model.empty()) {
        const auto model = audio::SpeechModel::load(io::ModelReader(o.model));
        const auto& opt = model.mfccOptions();
        const auto samples = readSpeech(input, opt.sampleRate, "features");
        features = model.apply(model.features(samples)).cast<float>();
        names = featureColumnNames(static_cast<int>(features.cols()), opt.numCeps, true);
        frameSeconds = opt.frameShiftMs / 1000.0;
    } else {
        audio::MfccOptions opt = o.mfcc;
        opt.deltas = opt.deltas || opt.deltaDeltas;
        opt.validate();
        const auto norm = o.norm.resolve();
        const auto samples = readSpeech(input, opt.sampleRate, "features");
        features = audio::speechFeatures(samples, opt, norm.cmn, o.norm.window, norm.cvn);
        names = featureColumnNames(static_cast<int>(features.cols()), opt.numCeps, false);
        frameSeconds = opt.frameShiftMs / 1000.0;
    }
    writeFeatures(o.out, features, frameSeconds, names);
    if (o.out != "-")
        std::fprintf(stderr, "hierface features: %s: %ld frames x %ld dims -> %s\n", input.c_str(),
                     static_cast<long>(features.rows()), static_cast<long>(features.cols()), o.out.c_str());
    return 0;
}

}  // namespace hf::cli
