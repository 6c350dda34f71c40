// The command line's side of training /synth (hierface build, synth and
// eval): its options, speech read with tools/audio_input (GStreamer for
// containers), progress on stderr, and the model file written. What is
// trained, from which clips and frames, is lib/speech2face's
// (hierface/speech2face/clip_training.hpp).
#pragma once

#include "cli.hpp"

#include "hierface/audio/speech_pca.hpp"
#include "hierface/core/corpus.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/speech2face/clip_training.hpp"
#include "hierface/speech2face/synth_model.hpp"
#include "hierface/speech2face/training_set.hpp"

#include <string>
#include <vector>

namespace hf::cli {

// Reads a clip's speech as `hierface <command>` does (its warnings name the
// command).
speech2face::ClipAudio clipAudio(const std::string& command);

// Speech features of one clip (T × D at 50 Hz, the model's MFCC + CMN).
Eigen::MatrixXf featuresOfClip(const ClipEntry& clip, const audio::SpeechModel& speech, const std::string& command);

// speech2face::readTrainingUtterances with a progress bar.
std::vector<speech2face::Utterance> trainingUtterances(const model::SpeakerModel& model, const std::vector<int>& nodes,
                                                       const std::vector<ClipEntry>& trainingClips,
                                                       const audio::SpeechModel& speech, const std::string& command,
                                                       std::vector<Eigen::MatrixXf>* featuresOut = nullptr);

// speech2face::speechModelFor with a progress bar. With `norm` (asked for
// on the command line) and an existing /speech normalised otherwise, warns
// that the existing one is kept.
audio::SpeechModel speechModelFor(const std::string& modelPath, const std::vector<ClipEntry>& clips, bool* fitted,
                                  const speech2face::SpeechNormalisation* norm = nullptr);

// The synthesis training options build, synth and eval share: bound to
// the lib's SynthTrainingOptions (its defaults), resolved after parsing.
struct SynthTrainingArgs {
    speech2face::SynthTrainingOptions options;
    int mlpHidden = options.mlp.net.hidden.front();
    std::string method = speech2face::methodName(options.defaults.method);
    std::string search = speech2face::searchName(options.defaults.hmcm.search);
    bool noSam = false, noMlp = false;
    // The options (one --restarts, --iterations, --synth-energy for HMCM
    // and SAM), validated; throws UsageError or hf::InvalidArgument.
    speech2face::SynthTrainingOptions resolve() const;
};
void addSynthOptions(CLI::App& app, SynthTrainingArgs& a);

// speech2face::trainSynthModelFor with progress lines on stderr.
speech2face::SynthModel trainSynthModelFor(const model::SpeakerModel& model, const std::vector<ClipEntry>& trainingClips,
                                           const audio::SpeechModel& speech,
                                           const speech2face::SynthTrainingOptions& options, const std::string& command);

// Trains /synth for `model` (loaded from `modelPath`) from the model's
// training clips found in `clips` (all of them must be there unless
// `subset`, which trains on just those of `clips` that are training clips)
// and writes it into the model file. Prints a summary line.
void trainSynthInto(const std::string& modelPath, const model::SpeakerModel& model, const std::vector<ClipEntry>& clips,
                    const speech2face::SynthTrainingOptions& options, bool subset = false,
                    const speech2face::SpeechNormalisation* norm = nullptr);

}  // namespace hf::cli
