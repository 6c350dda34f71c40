#include "hierface/eval/synthesis_configs.hpp"

#include "hierface/core/error.hpp"
#include "hierface/speech2face/synthesiser.hpp"

#include <algorithm>
#include <memory>

namespace hf::eval {

namespace {

using speech2face::Method;
using speech2face::SynthesisOptions;
using speech2face::TrellisSearch;

speech2face::KnnRegression trainKnn(std::vector<speech2face::Utterance> train, int d, int k)
{
    for (auto& u : train) {
        u.speech = speech2face::withContext(u.speech, SpeechBaselines::kKnnContext);
        u.appearance = u.appearance.leftCols(d).eval();
    }
    return speech2face::KnnRegression(train, k);
}

LoudnessBaseline trainLoudness(const std::vector<speech2face::Utterance>& train,
                               const std::vector<Eigen::MatrixXf>& trainFeatures, int d, int mode)
{
    if (train.size() != trainFeatures.size())
        throw InvalidArgument("The baselines need the features of every training utterance: " +
                              std::to_string(trainFeatures.size()) + " for " + std::to_string(train.size()) + ".");
    std::vector<Eigen::VectorXd> energy, openValue;
    for (size_t i = 0; i < train.size(); ++i) {
        energy.push_back(trainFeatures[i].col(0).cast<double>());
        openValue.push_back(train[i].appearance.col(mode));
    }
    return LoudnessBaseline(energy, openValue, mode, d);
}

std::string describeDefault(const SynthesisOptions& o)
{
    return std::string("default: ") + speech2face::methodName(o.method) +
           (o.method == Method::Hmcm ? std::string(", search ") + speech2face::searchName(o.hmcm.search) : "") +
           (o.postFilter ? ", post-filter" : "");
}

}  // namespace

int openingMode(const model::NodeModel& node)
{
    int mode = 0;
    for (const auto& m : node.meanings)
        if (m.feature == model::Feature::MouthOpen) mode = m.mode;
    return mode;
}

std::optional<int> ModelSynthesis::mlpContextFrames() const
{
    if (!synth_.mlp) return std::nullopt;
    return synth_.mlp->context().frames;
}

SynthesisRun ModelSynthesis::make(const SynthesisOptions& options) const
{
    auto syn = std::make_shared<const speech2face::Synthesiser>(synth_, speech_, options);
    return [syn](const Eigen::MatrixXf& features) { return syn->fromFeatures(features); };
}

SpeechBaselines::SpeechBaselines(const std::vector<speech2face::Utterance>& train,
                                 const std::vector<Eigen::MatrixXf>& trainFeatures, int d, int openMode,
                                 int knnNeighbours)
    : knn_(trainKnn(train, d, knnNeighbours)), loudness_(trainLoudness(train, trainFeatures, d, openMode))
{
}

Eigen::MatrixXd SpeechBaselines::knn(const Eigen::MatrixXd& speech) const
{
    return knn_.predict(speech2face::withContext(speech, kKnnContext));
}

Eigen::MatrixXd SpeechBaselines::loudness(const Eigen::MatrixXf& features) const
{
    return loudness_.predict(features.col(0).cast<double>());
}

std::vector<Configuration> standardConfigurations(const SynthesisMethods& methods, const SpeechBaselines& baselines,
                                                  const std::vector<EvalSentence>& sentences, int d, double rate, double fps)
{
    // A 50 Hz trajectory cut to the node's modes, at the sentence's video frames.
    const auto atVideoFrames = [d, rate, fps](const Eigen::MatrixXd& c, const EvalSentence& s) {
        return sampleAtVideoFrames(c.leftCols(d), rate, fps, static_cast<int>(s.truth.size()));
    };
    const auto fromSynth = [&](const SynthesisOptions& o) {
        const SynthesisRun run = methods.make(o);
        return [run, atVideoFrames](const std::vector<EvalSentence>& all, size_t i) {
            return atVideoFrames(run(all[i].features), all[i]);
        };
    };
    std::vector<Configuration> configs;
    const SynthesisOptions def = methods.defaults();
    configs.push_back({"default", describeDefault(def), fromSynth(def)});
    SynthesisOptions thesis;
    thesis.method = Method::Hmcm;
    thesis.hmcm.search = TrellisSearch::Thesis;
    configs.push_back({"hmcm-thesis", "HMCM, thesis trellis choice, post-filter", fromSynth(thesis)});
    SynthesisOptions vit = thesis;
    vit.hmcm.search = TrellisSearch::Viterbi;
    vit.hmcm.viterbi = def.hmcm.viterbi;
    configs.push_back({"hmcm-viterbi", "HMCM, Viterbi over the trellis, post-filter", fromSynth(vit)});
    SynthesisOptions nn;
    nn.method = Method::Nn;
    nn.neighbours = def.neighbours;
    configs.push_back({"nn", "nearest speech context over the HMCM candidates, mean of k, post-filter", fromSynth(nn)});
    if (const std::optional<int> frames = methods.mlpContextFrames()) {
        SynthesisOptions mlp;
        mlp.method = Method::Mlp;
        configs.push_back({"mlp", "feed-forward networks over +-" + std::to_string(*frames * 20) +
                                      " ms of speech, averaged, post-filter",
                           fromSynth(mlp)});
        mlp.postFilter = false;
        configs.push_back({"mlp-raw", "the same networks without the post-filter", fromSynth(mlp)});
    }
    if (methods.hasSam()) {
        SynthesisOptions sam;
        sam.method = Method::Sam;
        sam.postFilter = false;
        configs.push_back({"sam", "SAM, median filter (thesis)", fromSynth(sam)});
    }
    configs.push_back({"mean", "baseline: mean mouth (c = 0)", [d](const std::vector<EvalSentence>& all, size_t i) {
                           return Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(all[i].truth.size()), d).eval();
                       }});
    // (Needs a second test sentence; a one-sentence test list skips it.)
    if (sentences.size() > 1) {
        configs.push_back({"other-sentence", "baseline: another test sentence's real trajectory",
                           [d](const std::vector<EvalSentence>& all, size_t i) {
                               const EvalSentence& o = all[(i + 1) % all.size()];
                               Eigen::MatrixXd c(static_cast<Eigen::Index>(all[i].truth.size()), d);
                               for (Eigen::Index k = 0; k < c.rows(); ++k)
                                   c.row(k) = o.truthC.row(std::min(k, o.truthC.rows() - 1));
                               return c;
                           }});
    }
    configs.push_back({"loudness", "baseline: mouth opening follows loudness (linear in c0)",
                       [&baselines, atVideoFrames](const std::vector<EvalSentence>& all, size_t i) {
                           return atVideoFrames(baselines.loudness(all[i].features), all[i]);
                       }});
    configs.push_back({"knn", "baseline: k-NN regression from +-80 ms of standardised speech",
                       [&baselines, atVideoFrames](const std::vector<EvalSentence>& all, size_t i) {
                           return atVideoFrames(baselines.knn(all[i].speech), all[i]);
                       }});
    return configs;
}

}  // namespace hf::eval
