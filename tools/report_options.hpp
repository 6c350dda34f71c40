// The options of the commands that write reports (eval, analyse, modes,
// select, resynth): one struct each, with its defaults, and the function
// that declares it. Their bodies read the parsed values by name through
// cli::ParsedArgs for now (cli.hpp).
#pragma once

#include "common_options.hpp"
#include "synth_training.hpp"
#include "video_output.hpp"

#include "hierface/render/compositor.hpp"
#include "hierface/render/reconstructor.hpp"
#include "hierface/speech2face/model_selection.hpp"

#include <optional>
#include <string>

namespace hf::cli {

struct EvalOptions {
    std::string corpus, train, test, report, model, landmarks;
    std::optional<int> folds;
    int knn = 10;
    bool keepSynth = false, tuning = false;
    SynthTrainingArgs synth;
};
void declare(CLI::App& app, EvalOptions& o);

struct AnalyseOptions {
    std::string model, out, node, clips;
    int modes = 3;
    double blinkSd = 2;
};
void declare(CLI::App& app, AnalyseOptions& o);

struct ModesOptions {
    std::string model, out, node, steps = "-3,-2,-1,0,1,2,3";
    int modes = 3, scale = 2;
};
void declare(CLI::App& app, ModesOptions& o);

struct SelectOptions {
    std::string model, out, states = "10,20,40,80,120,160", energies = "0.5,0.65,0.8,0.95", models = "hmm,gmm";
    speech2face::SelectionGrid grid;
    int holdoutEvery = 5;
};
void declare(CLI::App& app, SelectOptions& o);

struct ResynthOptions {
    std::string model, clip, out, photometric = "lut", psnr, compare, strip;
    LandmarkInput landmarks;
    int quality = kDefaultVideoQuantizer;
    render::CompositorOptions compositor;
    render::ReconstructOptions recon;
    bool noParent = false, noFilter = false, noColourMatch = false, noScaleFit = false, unsharp = false,
         noDetail = false, bilinear = false, bilinearPaste = false, meanFace = false;
};
void declare(CLI::App& app, ResynthOptions& o);

}  // namespace hf::cli
