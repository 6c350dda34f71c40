#include "report_options.hpp"

namespace hf::cli {

void declare(CLI::App& app, EvalOptions& o)
{
    option(app, "--corpus", o.corpus, "DIR", "corpus folder (GRID layout)")->required();
    option(app, "--train", o.train, "LIST", "id list of the training sentences")->required();
    option(app, "--test", o.test, "LIST", "id list of the test sentences");
    option(app, "--folds", o.folds, "N", "cross-validate in N sentence-disjoint folds of the training list instead of --test")
        ->check(atLeast(2));
    option(app, "--report", o.report, "DIR", "folder for index.html, summary.json and plots")->required();
    option(app, "--model", o.model, "M", "model built on the training list (appearance part; /synth trained if missing)")
        ->required();
    option(app, "--landmarks", o.landmarks, "DIR", "landmark files <id>.landmarks of the test clips")->required();
    option(app, "--knn", o.knn, "K", "neighbours of the k-NN baseline")->check(atLeast(1));
    flag(app, "--keep-synth", o.keepSynth,
         "evaluate the model's /synth as it is instead of retraining it on the training list (not with --folds)");
    flag(app, "--tuning", o.tuning,
         "tuning run: the test sentences may be among the appearance model's training clips (never\n"
         "use for reported figures); /synth and the baselines still learn from the training list only");
    addSynthOptions(app, o.synth);
}

void declare(CLI::App& app, AnalyseOptions& o)
{
    app.add_option("MODEL", o.model)->required();
    addOut(app, o.out, "DIR", "output folder (created when missing)")->required();
    addNode(app, o.node);
    option(app, "--clips", o.clips, "ID,ID,...", "clips to plot (default: the first 4; for blink plots the 4 with most blinks)");
    addModes(app, o.modes);
    option(app, "--blink-sd", o.blinkSd, "S", "a blink dips below the eye-open mean minus S standard deviations")
        ->check(CLI::Validator(
            [](std::string& v) {
                const double s = std::strtod(v.c_str(), nullptr);
                return s > 0 && s < 10 ? "" : "must be between 0 and 10";
            },
            ""));
}

void declare(CLI::App& app, ModesOptions& o)
{
    app.add_option("MODEL", o.model)->required();
    addOut(app, o.out, "DIR", "output folder (created when missing)")->required();
    addNode(app, o.node);
    addModes(app, o.modes);
    option(app, "--steps", o.steps, "S,S,...", "steps in s.d.");
    option(app, "--scale", o.scale, "F", "pixel upscaling factor of the cells (nearest neighbour)")->check(between(1, 8));
}

void declare(CLI::App& app, SelectOptions& o)
{
    app.add_option("MODEL", o.model)->required();
    addOut(app, o.out, "DIR", "folder for select.csv, select.md and select.png")->required();
    option(app, "--states", o.states, "LIST", "k values (HMM states and GMM clusters)");
    option(app, "--energies", o.energies, "LIST", "retained appearance energies");
    option(app, "--models", o.models, "LIST", "which to fit: hmm, gmm or both");
    option(app, "--restarts", o.grid.restarts, "N", "EM / Baum-Welch restarts per fit (thesis: 20)")->check(atLeast(1));
    option(app, "--iterations", o.grid.iterations, "N", "EM / Baum-Welch iterations per restart")->check(atLeast(1));
    option(app, "--holdout-every", o.holdoutEvery, "N", "hold out every Nth training clip for the held-out NLL (>= 2)")
        ->check(atLeast(2));
}

void declare(CLI::App& app, ResynthOptions& o)
{
    option(app, "--model", o.model, "MODEL", "speaker model with an appearance part (hierface build)")->required();
    app.add_option("CLIP", o.clip)->required();
    addOut(app, o.out, "FILE", "MP4 to write (atomically)")->required();
    addLandmarkInput(app, o.landmarks, "DIR", "landmarks from DIR/<id>.landmarks (default: the track cache, else dlib)");
    addQuality(app, o.quality);
    addFeather(app, o.compositor.feather, "blend width at the face border, pixels");
    option(app, "--photometric", o.photometric, "P",
           "luminance de-normalisation: lut (the chosen LUT row's alpha, beta), mean (training means) or own "
           "(the frame's own alpha, beta from the analysis)")
        ->check(oneOf({"lut", "mean", "own"}));
    flag(app, "--no-parent", o.noParent, "skip the parent approximation (docs/method.md section 11)");
    option(app, "--parent-detail", o.recon.parentDetailSigma, "SIGMA",
           "keep the fine luminance the parent approximation drops (its high-pass of this sigma, px), away from the "
           "children's borders; 0 = the thesis's plain projection")
        ->check(atLeast(0));
    flag(app, "--no-filter", o.noFilter, "do not smooth the colour trajectories");
    flag(app, "--no-colour-match", o.noColourMatch,
         "keep the LUT's colour: do not fit the face's light to the footage's skin at the border");
    flag(app, "--no-scale-fit", o.noScaleFit, "fit the face by rotation and translation only (the thesis's fit), at the model's size");
    flag(app, "--unsharp", o.unsharp, "apply the unsharp mask of thesis eq 9.7");
    flag(app, "--no-detail", o.noDetail, "leave out the model's detail layers (hierface detail)");
    flag(app, "--bilinear", o.bilinear, "warp the textures bilinearly (before issue 12) instead of with cubic interpolation");
    flag(app, "--bilinear-paste", o.bilinearPaste,
         "paste the face into the frame with a bilinear read (before issue 12) instead of a cubic one");
    option(app, "--detail-gain", o.recon.detailGain, "G", "scale of every detail layer's own gain");
    option(app, "--detail-near", o.recon.detailNear, "D", "c distance (RMS, s.d.) up to which detail has full weight");
    option(app, "--detail-far", o.recon.detailFar, "D", "c distance from which detail has none");
    option(app, "--detail-hysteresis", o.recon.detailHysteresis, "F",
           "keep the last frame's stored detail while within this factor of the nearest");
    flag(app, "--mean-face", o.meanFace, "render every node's mean (c = 0) instead of the analysed parameters: the baseline to beat");
    option(app, "--psnr", o.psnr, "FILE", "append one JSON line for the clip (frames, face PSNR mean/min in dB) to FILE");
    option(app, "--compare", o.compare, "V[,V...]",
           "also measure these videos of the same clip (e.g. a re-encode) against it over the same face masks");
    option(app, "--strip", o.strip, "FILE.png", "before/after strip: 6 evenly spaced frames, original row over resynthesised row");
}

}  // namespace hf::cli
