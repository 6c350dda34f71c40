// `hierface`: the command line. Dispatches to a subcommand and turns every
// error into one sentence on stderr and a non-zero exit status.
#include "cli.hpp"
#include "commands.hpp"

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

namespace {

struct Command {
    const char* name;
    const char* summary;
    int (*run)(int, char**);
};

const Command kCommands[] = {
    {"features", "compute MFCC / speech-PCA features of an audio file or clip", hf::cli::runFeatures},
    {"speech", "fit the speech model (MFCC + speech PCA) of a corpus into a model file", hf::cli::runSpeech},
    {"track", "find the 68 landmarks in every frame of clips (cached landmark files)", hf::cli::runTrack},
    {"build", "train the hierarchical appearance model of a corpus into a model file", hf::cli::runBuild},
    {"detail", "add sample-based detail layers (training frames' fine texture) to a built model", hf::cli::runDetail},
    {"upgrade", "rewrite a model made before issue 12 in the current, faster-loading layout", hf::cli::runUpgrade},
    {"inspect", "print a model file: layout, dimensions, energies, corpus, groups", hf::cli::runInspect},
    {"modes", "write images of every node's first modes at -3..+3 s.d. and an index.html", hf::cli::runModes},
    {"analyse", "plot appearance-parameter trajectories over the training clips (PNG)", hf::cli::runAnalyse},
    {"render", "render a keyframed expression video from a model", hf::cli::runRender},
    {"resynth", "re-render a clip from its own appearance parameters (upper bound of re-dubbing)", hf::cli::runResynth},
    {"synth", "train the speech-driven synthesis part (SAM, HMCM) of a model from its training clips", hf::cli::runSynth},
    {"select", "model selection: NLL of the HMCM's HMM and SAM's GMM over k and retained energy (table + plot)", hf::cli::runSelect},
    {"eval", "evaluate speech-driven synthesis on held-out sentences against baselines (HTML report)", hf::cli::runEval},
    {"redub", "re-dub footage with new speech: the model's mouth driven by it, pasted in, encoded with it", hf::cli::runRedub},
    {"mcgurk", "the McGurk perceptual test: make its stimuli, serve them, analyse the answers", hf::cli::runMcgurk},
    {"judge", "lip-sync judge: mouth-opening correlation, lag and landmark distance of two videos", hf::cli::runJudge},
    {"synthetic", "generate a synthetic speaker corpus with exact landmarks", hf::cli::runSynthetic},
};

void printOverview()
{
    std::puts("usage: hierface COMMAND [ARGS...]   (hierface COMMAND --help for details)\n");
    std::puts("Hierarchical image-based talking heads: analyse a speaker's video, build a model,\n"
              "drive it from speech.\n\ncommands:");
    for (const auto& c : kCommands) std::printf("  %-12s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        printOverview();
        return argc < 2 ? 2 : 0;
    }
    const std::string name = argv[1];
    for (const auto& c : kCommands) {
        if (name != c.name) continue;
        try {
            return c.run(argc - 2, argv + 2);
        } catch (const hf::cli::UsageError& e) {
            std::fprintf(stderr, "hierface %s: %s (see hierface %s --help)\n", c.name, e.what(), c.name);
            return 2;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "hierface %s: %s\n", c.name, e.what());
            return 1;
        } catch (...) {
            std::fprintf(stderr, "hierface %s: unexpected internal error\n", c.name);
            return 1;
        }
    }
    std::fprintf(stderr, "hierface: unknown command '%s' (see hierface --help)\n", name.c_str());
    return 2;
}
