// The speech-driven part of a speaker model, group /synth of the model file
// (docs/file-formats.md): which nodes speech drives, how speech vectors are
// made from the model's speech PCA (/speech), a SAM and an HMCM trained on
// the same frames, and the configuration synthesis uses by default.
//
// Speech vectors: b_m of the model's speech PCA with `context` neighbours
// (speech_context.hpp). The speech PCA a /synth was trained with is
// fingerprinted, so a /synth that no longer matches its /speech (refitted
// since) is refused on load rather than producing garbage.
//
// Thread safety: immutable after training/loading.
#pragma once

#include "hierface/audio/speech_pca.hpp"
#include "hierface/speech2face/hmcm.hpp"
#include "hierface/speech2face/mlp_regression.hpp"
#include "hierface/speech2face/sam.hpp"
#include "hierface/speech2face/speech_context.hpp"
#include "hierface/speech2face/training_set.hpp"

#include <optional>
#include <string>
#include <vector>

namespace hf::model {
class SpeakerModel;
}

namespace hf::speech2face {

constexpr const char* kSynthGroup = "/synth";
constexpr int kSynthVersion = 1;

// hmcm, sam: the thesis's models. nn: beyond the thesis, the mean c of the
// k training frames whose speech context is nearest the input's
// (standardised Euclidean distance over the HMCM's candidate frames), then
// the post-filter. mlp: beyond the thesis, a feed-forward network over its
// own, wider speech context (mlp_regression.hpp), then the post-filter.
enum class Method { Hmcm, Sam, Nn, Mlp };
const char* methodName(Method m);             // "hmcm" | "sam" | "nn" | "mlp"
Method parseMethod(const std::string& name);  // hf::InvalidArgument otherwise

// What synthesis does with speech unless told otherwise.
struct SynthesisOptions {
    Method method = Method::Hmcm;
    HmcmSearchOptions hmcm;
    bool postFilter = true;  // the inverse-s.d. filter of thesis §8.3 on the output
    int neighbours = 10;     // method nn: k
};

// Defaults = the best configuration measured on the GRID training split
// (held-out tuning sentences, docs/method.md §9): method mlp (three networks
// over ±300 ms of speech) with the post-filter; the HMCM, SAM and nn use ±4
// frames (±80 ms) of context. The thesis configuration is context 0,
// method hmcm, search thesis.
struct SynthTrainingOptions {
    SpeechContext context{4, 1};
    HmcmOptions hmcm;
    SamOptions sam;
    bool trainSam = true;
    MlpRegressionOptions mlp;
    bool trainMlp = true;
    SynthesisOptions defaults{Method::Mlp, {}, true, 10};  // stored as the model's default configuration
};

// The nodes speech drives: animated nodes with a measured mouth-opening
// mode (mode_meaning.hpp), in layout order. Throws hf::DataError when the
// model has none.
std::vector<int> speechDrivenNodes(const model::SpeakerModel& model);

struct SynthModel {
    std::vector<std::string> nodes;  // speech-driven node names
    std::vector<int> nodeDims;       // c length per node; the output is their concatenation
    SpeechContext context;
    double speechFingerprint = 0.0;  // of the /speech PCA it was trained with
    std::optional<HmcmModel> hmcm;
    std::optional<SamModel> sam;
    std::optional<MlpRegression> mlp;  // with its own speech context
    SynthesisOptions defaults;

    int outputDims() const;
    int speechInputDims() const;  // S = b_m dims × (2 context + 1)

    void save(io::ModelWriter& writer) const;  // replaces /synth
    // Throws hf::FormatError naming the file when /synth is missing ("this
    // model has no /synth: train it with hierface build or hierface synth"),
    // has an unknown version, or does not match the model's /speech.
    static SynthModel load(const io::ModelReader& reader, const audio::SpeechModel& speech);
};

// A number that changes when the speech PCA changes (its mean, basis and
// scale), to tie /synth to the /speech it was trained with.
double speechFingerprint(const audio::SpeechModel& speech);

// Trains SAM and HMCM on `utterances` (speech = b_m WITHOUT context: the
// context is added here). `progress` receives one line per stage/iteration.
SynthModel trainSynthModel(const std::vector<Utterance>& utterances, const std::vector<std::string>& nodes,
                           const std::vector<int>& nodeDims, const audio::SpeechModel& speech,
                           const SynthTrainingOptions& options,
                           const std::function<void(const std::string&)>& progress = {});

}  // namespace hf::speech2face
