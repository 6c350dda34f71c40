// Training the speech-driven part (/synth) of a speaker model from its own
// training clips: the clips' speech through the model's speech PCA, paired
// with the appearance parameters the model stored for each training frame;
// and the /speech that training uses (shared by hierface build, synth and
// eval).
//
// The library reads no media itself: the caller hands in each clip's audio
// as a ClipAudio, since reading containers takes GStreamer (plugins/common),
// which lib/ never includes. The command line passes its reader
// (tools/audio_input.hpp), tests pass synthetic signals.
//
// Thread safety: free functions; reentrant when the callbacks are.
#pragma once

#include "hierface/audio/speech_pca.hpp"
#include "hierface/core/corpus.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/speech2face/synth_model.hpp"
#include "hierface/speech2face/training_set.hpp"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

namespace hf::model {
class SpeakerModel;
}

namespace hf::speech2face {

// Mono samples of `clip` at `sampleRate`; throws hf::Error when the clip
// cannot be read.
using ClipAudio = std::function<std::vector<float>(const ClipEntry& clip, int sampleRate)>;

// Reports while clips are read: progress(0, clips, "") before the first,
// then progress(i, clips, id) after the i-th. May be empty.
using ClipProgress = Progress;

// The model's training clips found among `clips` (by id), in the model's
// order. Throws hf::DataError naming the first training clip missing.
std::vector<ClipEntry> trainingClipsOf(const model::SpeakerModel& model, const std::vector<ClipEntry>& clips);

// Those of `clips` that are training clips of the model, in the order of
// `clips`. Throws hf::DataError when none is.
std::vector<ClipEntry> trainingClipsAmong(const model::SpeakerModel& model, const std::vector<ClipEntry>& clips);

// Speech features of one clip: T × D at the speech rate, computed as
// `speech` says (its MFCC, CMN and CVN) from the clip's audio.
Eigen::MatrixXf clipFeatures(const ClipEntry& clip, const audio::SpeechModel& speech, const ClipAudio& audio);

// One utterance per training clip `ids[i]`: speech = b_m of `features[i]`
// (no context) and appearance = the c of `nodes` (concatenated) resampled
// to the speech rate (1000 / frameShiftMs, resampleToSpeechRate: NaN rows
// where the model found no face), as many rows as features[i].
// Requires ids.size() == features.size() (hf::InvalidArgument) and every id
// one of the model's training clips (hf::DataError naming it otherwise).
std::vector<Utterance> trainingUtterances(const model::SpeakerModel& model, const std::vector<int>& nodes,
                                          const std::vector<std::string>& ids,
                                          const std::vector<Eigen::MatrixXf>& features,
                                          const audio::SpeechModel& speech);

// The same, reading each clip's features through `audio` (clipFeatures);
// `featuresOut` receives them when not null. Checks every clip is a
// training clip before reading any.
std::vector<Utterance> readTrainingUtterances(const model::SpeakerModel& model, const std::vector<int>& nodes,
                                              const std::vector<ClipEntry>& trainingClips,
                                              const audio::SpeechModel& speech, const ClipAudio& audio,
                                              const ClipProgress& progress = {},
                                              std::vector<Eigen::MatrixXf>* featuresOut = nullptr);

// /synth for the model's speech-driven nodes (speechDrivenNodes), trained
// in memory on `trainingClips` (each one of its training clips) with
// `speech` (trainSynthModel). `lines` receives the training's progress lines.
SynthModel trainSynthModelFor(const model::SpeakerModel& model, const std::vector<ClipEntry>& trainingClips,
                              const audio::SpeechModel& speech, const SynthTrainingOptions& options,
                              const ClipAudio& audio, const ClipProgress& progress = {},
                              const std::function<void(const std::string&)>& lines = {});

// The normalisation of a /speech fitted for synthesis. By default the
// variance is normalised like the mean (the measured choice,
// docs/method.md §7), as the mfcc element's cvn=auto does, so
// `mfcc ! hmcmsynth model=...` matches a default model.
struct SpeechNormalisation {
    audio::CmnMode cmn = audio::CmnMode::Utterance;
    audio::CvnMode cvn = audio::CvnMode::Utterance;
};

// The /speech build, synth and eval fit: a standardised PCA keeping 98 %
// of the variance of the default MFCCs (audio::MfccOptions{}) of `clips`,
// normalised as `norm` says (running CMN/CVN with the default window).
// Throws hf::DataError when the clips hold fewer than two frames.
audio::SpeechModel fitSpeechModel(const std::vector<ClipEntry>& clips, const SpeechNormalisation& norm,
                                  const ClipAudio& audio, const ClipProgress& progress = {});

// The /speech of the model file at `modelPath` when it has one (fitted =
// false, `norm` ignored and the audio never read); else fitSpeechModel on
// `clips`, written into the file (fitted = true). Throws what
// io::ModelReader / io::ModelWriter throw when the file cannot be read or
// written.
struct SpeechModelChoice {
    audio::SpeechModel speech;
    bool fitted = false;
};
SpeechModelChoice speechModelFor(const std::string& modelPath, const std::vector<ClipEntry>& clips,
                                 const SpeechNormalisation& norm, const ClipAudio& audio,
                                 const ClipProgress& progress = {});

}  // namespace hf::speech2face
