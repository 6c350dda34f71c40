// Training the speech-driven part (/synth) of a speaker model from its own
// training clips: the clips' speech through the model's speech PCA, paired
// with the appearance parameters the model stored for each training frame.
// Shared by `hierface synth`, `hierface build` and `hierface eval`.
#pragma once

#include "hierface/audio/speech_pca.hpp"
#include "hierface/core/corpus.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/speech2face/synth_model.hpp"
#include "hierface/speech2face/training_set.hpp"

#include <string>
#include <vector>

namespace hf::cli {

// The model's training clips found among `clips` (by id). Throws
// hf::DataError naming the first training clip that is missing.
std::vector<ClipEntry> trainingClipsOf(const model::SpeakerModel& model, const std::vector<ClipEntry>& clips);

// Speech features of one clip (T × D at 50 Hz, the model's MFCC + CMN).
Eigen::MatrixXf featuresOfClip(const ClipEntry& clip, const audio::SpeechModel& speech, const std::string& command);

// One utterance per clip of `trainingClips` (each one of the model's
// training clips): b_m (no context) and the speech-driven nodes' c
// resampled to 50 Hz. Shows progress.
std::vector<speech2face::Utterance> trainingUtterances(const model::SpeakerModel& model, const std::vector<int>& nodes,
                                                       const std::vector<ClipEntry>& trainingClips,
                                                       const audio::SpeechModel& speech, const std::string& command,
                                                       std::vector<Eigen::MatrixXf>* featuresOut = nullptr);

// The normalisation a /speech fitted by build, synth or eval uses (build's
// --cmn, --cvn). By default the variance is normalised like the mean (the
// measured choice, docs/method.md §7), as the mfcc element's cvn=auto does,
// so `mfcc ! hmcmsynth model=...` matches a default model.
struct SpeechNormalisation {
    audio::CmnMode cmn = audio::CmnMode::Utterance;
    audio::CvnMode cvn = audio::CvnMode::Utterance;
};

// Fits /speech (standardised PCA, normalised as `norm` says or by default)
// on the clips when the model has none. With `norm` and an existing /speech
// normalised otherwise, warns that the existing one is kept.
audio::SpeechModel speechModelFor(const std::string& modelPath, const std::vector<ClipEntry>& clips, bool* fitted,
                                  const SpeechNormalisation* norm = nullptr);

// Options of the synthesis training shared by build and synth.
void addSynthOptions(class ArgParser& p);
speech2face::SynthTrainingOptions synthOptionsFrom(const class ArgParser& p);

// /synth for `model` trained on `trainingClips` (each one of its training
// clips) with `speech`, in memory; progress lines on stderr.
speech2face::SynthModel trainSynthModelFor(const model::SpeakerModel& model, const std::vector<ClipEntry>& trainingClips,
                                           const audio::SpeechModel& speech,
                                           const speech2face::SynthTrainingOptions& options, const std::string& command);

// Trains /synth for `model` (loaded from `modelPath`) from the model's
// training clips found in `clips` (all of them must be there unless
// `subset`, which trains on just those of `clips` that are training clips)
// and writes it into the model file. Prints a summary line.
void trainSynthInto(const std::string& modelPath, const model::SpeakerModel& model, const std::vector<ClipEntry>& clips,
                    const speech2face::SynthTrainingOptions& options, bool subset = false,
                    const SpeechNormalisation* norm = nullptr);

}  // namespace hf::cli
