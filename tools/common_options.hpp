// Option groups several hierface commands share, declared once: the
// output (-o/--out), corpus and clip lists, where landmarks come from
// (--landmarks, --predictor), video quality and feathering, the speech
// normalisation (--cmn, --cvn, --cmn-window) and model nodes and modes.
// Each group's defaults are the lib's (one place per fact).
#pragma once

#include "cli.hpp"

#include "hierface/audio/cvn.hpp"
#include "hierface/audio/mfcc.hpp"
#include "hierface/speech2face/clip_training.hpp"
#include "hierface/track/dlib_landmarker.hpp"

#include <string>
#include <vector>

namespace hf::cli {

// -o/--out METAVAR.
CLI::Option* addOut(CLI::App& app, std::string& out, const std::string& metavar, const std::string& help);

// CORPUS_DIR|CLIP... (at least one) and --clips LIST selecting the clips of a corpus folder.
struct ClipSelection {
    std::vector<std::string> inputs;
    std::string clips;
};
void addClipSelection(CLI::App& app, ClipSelection& s, const std::string& listOption = "--clips");

// --landmarks DIR|FILE and --predictor FILE (dlib, for clips without landmarks).
struct LandmarkInput {
    std::string landmarks;
    std::string predictor = track::kDefaultPredictorPath;
};
void addLandmarkInput(CLI::App& app, LandmarkInput& s, const std::string& metavar, const std::string& help,
                       const std::string& predictorHelp = "dlib 68-point shape predictor for a clip without landmarks");
CLI::Option* addPredictor(CLI::App& app, std::string& predictor,
                          const std::string& help = "dlib 68-point shape predictor");

// --quality Q: x264's constant quantiser, 0-50.
CLI::Option* addQuality(CLI::App& app, int& quality, const std::string& help = "x264 constant quantiser, 0-50, lower = better");
// --feather N: blend width in pixels, >= 0.
CLI::Option* addFeather(CLI::App& app, int& feather, const std::string& help);

// --cmn MODE, --cvn MODE (auto: the kind of --cmn) and, with a window,
// --cmn-window FRAMES.
struct SpeechNormalisationArgs {
    std::string cmn = audio::cmnModeName(speech2face::SpeechNormalisation{}.cmn);
    std::string cvn = "auto";
    int window = audio::RunningCmn::kDefaultWindowFrames;
    // The modes; throws hf::InvalidArgument for a CVN the CMN does not allow.
    speech2face::SpeechNormalisation resolve() const;
};
void addSpeechNormalisation(CLI::App& app, SpeechNormalisationArgs& s, bool window, const std::string& of = "");

// --node N (only this node) and --modes K (modes per node, >= 1).
CLI::Option* addNode(CLI::App& app, std::string& node);
CLI::Option* addModes(CLI::App& app, int& modes, const std::string& help = "modes per node");

}  // namespace hf::cli
