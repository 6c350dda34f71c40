// hierface synth MODEL CORPUS|CLIPS: (re)trains the speech-driven part of a
// model (/synth: SAM and HMCM, docs/method.md §8–§9) from the model's own
// training clips, keeping every other group. `hierface build` does the same
// after building the appearance model unless told --no-synth.
#include "cli.hpp"
#include "commands.hpp"
#include "model_input.hpp"
#include "synth_training.hpp"

#include "hierface/core/corpus.hpp"

namespace hf::cli {

namespace {

struct SynthOptions {
    std::string model;
    std::vector<std::string> clips;
    SynthTrainingArgs synth;
};

void declare(CLI::App& app, SynthOptions& o)
{
    app.add_option("MODEL", o.model)->required();
    app.add_option("CORPUS_DIR|CLIP", o.clips)->required();
    addSynthOptions(app, o.synth);
}

}  // namespace

int runSynth(int argc, char** argv)
{
    SynthOptions o;
    Parser p("synth", "MODEL CORPUS_DIR|CLIP... [options]",
             "Trains the speech-driven synthesis models (SAM and HMCM) of MODEL from its training clips,\n"
             "which must be among the clips given, and writes them as /synth (replacing any). When MODEL\n"
             "has no /speech, a standardised speech PCA of the same clips is fitted first.");
    if (!p.parse(argc, argv, o)) return 0;
    const auto options = o.synth.resolve();
    const auto model = loadAppearanceModel(o.model);
    trainSynthInto(o.model, *model, resolveClips(o.clips), options);
    return 0;
}

}  // namespace hf::cli
