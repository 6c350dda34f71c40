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

int runSynth(int argc, char** argv)
{
    ArgParser p("synth", "MODEL CORPUS_DIR|CLIP... [options]",
                "Trains the speech-driven synthesis models (SAM and HMCM) of MODEL from its training clips,\n"
                "which must be among the clips given, and writes them as /synth (replacing any). When MODEL\n"
                "has no /speech, a standardised speech PCA of the same clips is fitted first.");
    addSynthOptions(p);
    p.positionals(2, -1);
    if (!p.parse(argc, argv)) return 0;
    const std::string path = p.args().front();
    const auto options = synthOptionsFrom(p);
    const auto model = loadAppearanceModel(path);
    const std::vector<std::string> rest(p.args().begin() + 1, p.args().end());
    trainSynthInto(path, *model, resolveClips(rest), options);
    return 0;
}

}  // namespace hf::cli
