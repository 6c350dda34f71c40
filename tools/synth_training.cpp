#include "synth_training.hpp"

#include "audio_input.hpp"
#include "cli.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/io/model_file.hpp"

#include <chrono>
#include <cstdio>
#include <memory>

namespace hf::cli {

namespace {

// A bar for the clips the lib reads (ClipProgress): made at its first
// report, so it times the reading only, and finished at the last clip.
class ClipBar {
public:
    ClipBar(std::string label, bool countInSummary) : label_(std::move(label)), countInSummary_(countInSummary) {}
    speech2face::ClipProgress callback()
    {
        return [this](long done, long total, const std::string& id) {
            if (!bar_) bar_ = std::make_unique<ProgressBar>(label_, total, "clips");
            if (done > 0) bar_->update(done, id);
            if (done == total) bar_->finish(countInSummary_ ? std::to_string(total) + " clips" : "");
        };
    }

private:
    std::string label_;
    bool countInSummary_;
    std::unique_ptr<ProgressBar> bar_;
};

}  // namespace

speech2face::ClipAudio clipAudio(const std::string& command)
{
    return [command](const ClipEntry& clip, int sampleRate) { return readSpeech(clip.videoPath, sampleRate, command); };
}

Eigen::MatrixXf featuresOfClip(const ClipEntry& clip, const audio::SpeechModel& speech, const std::string& command)
{
    return speech2face::clipFeatures(clip, speech, clipAudio(command));
}

std::vector<speech2face::Utterance> trainingUtterances(const model::SpeakerModel& model, const std::vector<int>& nodes,
                                                       const std::vector<ClipEntry>& trainingClips,
                                                       const audio::SpeechModel& speech, const std::string& command,
                                                       std::vector<Eigen::MatrixXf>* featuresOut)
{
    ClipBar bar(command + ": speech", true);
    return speech2face::readTrainingUtterances(model, nodes, trainingClips, speech, clipAudio(command), bar.callback(),
                                               featuresOut);
}

audio::SpeechModel speechModelFor(const std::string& modelPath, const std::vector<ClipEntry>& clips, bool* fitted,
                                  const speech2face::SpeechNormalisation* norm)
{
    ClipBar bar("speech model", false);
    const speech2face::SpeechNormalisation want = norm ? *norm : speech2face::SpeechNormalisation{};
    speech2face::SpeechModelChoice choice =
        speech2face::speechModelFor(modelPath, clips, want, clipAudio("speech"), bar.callback());
    if (fitted) *fitted = choice.fitted;
    const audio::SpeechModel& kept = choice.speech;
    if (norm && !choice.fitted && (kept.cmnMode() != want.cmn || kept.cvnMode() != want.cvn))
        std::fprintf(stderr, "warning: %s keeps its /speech (cmn=%s, cvn=%s); --cmn/--cvn only apply to a /speech "
                             "fitted now: refit it with `hierface speech`\n", modelPath.c_str(),
                     audio::cmnModeName(kept.cmnMode()), audio::cvnModeName(kept.cvnMode()));
    return std::move(choice.speech);
}

void addSynthOptions(ArgParser& p)
{
    const speech2face::SynthTrainingOptions d;
    p.option("states", "K", "HMCM states", std::to_string(d.hmcm.states));
    p.option("synth-energy", "E", "appearance variance the HMCM and SAM cluster on", std::to_string(d.hmcm.energy));
    p.option("restarts", "N", "EM / Baum-Welch restarts", std::to_string(d.hmcm.restarts));
    p.option("iterations", "N", "EM / Baum-Welch iterations per restart", std::to_string(d.hmcm.iterations));
    p.option("clusters", "K", "SAM clusters", std::to_string(d.sam.clusters));
    p.option("context", "N", "speech context: neighbour frames on each side", std::to_string(d.context.frames));
    p.option("context-step", "N", "speech context: frames between neighbours", std::to_string(d.context.step));
    p.option("neighbours", "K", "method nn: training frames averaged", std::to_string(d.defaults.neighbours));
    p.option("mlp-context", "N", "method mlp: neighbour frames on each side", std::to_string(d.mlp.context.frames));
    p.option("mlp-hidden", "H", "method mlp: units in each of its two hidden layers", std::to_string(d.mlp.net.hidden.front()));
    p.option("mlp-epochs", "N", "method mlp: training epochs at most", std::to_string(d.mlp.net.maxEpochs));
    p.option("mlp-ensemble", "N", "method mlp: networks averaged", std::to_string(d.mlp.ensemble));
    p.flag("no-mlp", "do not train the MLP");
    p.option("default-method", "M", "method synthesis uses by default: hmcm, sam, nn or mlp",
             speech2face::methodName(d.defaults.method));
    p.option("default-search", "S", "HMCM search used by default: thesis or viterbi",
             speech2face::searchName(d.defaults.hmcm.search));
    p.option("join-weight", "W", "Viterbi search: join cost weight", std::to_string(d.defaults.hmcm.viterbi.joinWeight));
    p.flag("no-sam", "train the HMCM only");
}

speech2face::SynthTrainingOptions synthOptionsFrom(const ArgParser& p)
{
    speech2face::SynthTrainingOptions o;
    o.hmcm.states = p.getInt("states");
    o.hmcm.energy = o.sam.energy = p.getDouble("synth-energy");
    o.hmcm.restarts = o.sam.restarts = p.getInt("restarts");
    o.hmcm.iterations = o.sam.iterations = p.getInt("iterations");
    o.sam.clusters = p.getInt("clusters");
    o.context.frames = p.getInt("context");
    o.context.step = p.getInt("context-step");
    o.defaults.method = speech2face::parseMethod(p.get("default-method"));
    o.defaults.hmcm.search = speech2face::parseSearch(p.get("default-search"));
    o.defaults.hmcm.viterbi.joinWeight = p.getDouble("join-weight");
    o.defaults.neighbours = p.getInt("neighbours");
    if (o.defaults.neighbours < 1) throw UsageError("--neighbours must be at least 1");
    o.trainSam = !p.has("no-sam");
    o.trainMlp = !p.has("no-mlp");
    o.mlp.context.frames = p.getInt("mlp-context");
    o.mlp.net.hidden.assign(2, p.getInt("mlp-hidden"));
    o.mlp.net.maxEpochs = p.getInt("mlp-epochs");
    o.mlp.ensemble = p.getInt("mlp-ensemble");
    if (o.defaults.method == speech2face::Method::Mlp && !o.trainMlp)
        throw UsageError("--default-method mlp needs the MLP: drop --no-mlp");
    o.mlp.validate();
    o.hmcm.validate();
    o.sam.validate();
    o.context.validate();
    return o;
}

speech2face::SynthModel trainSynthModelFor(const model::SpeakerModel& model, const std::vector<ClipEntry>& trainingClips,
                                           const audio::SpeechModel& speech,
                                           const speech2face::SynthTrainingOptions& options, const std::string& command)
{
    ClipBar bar(command + ": speech", true);
    return speech2face::trainSynthModelFor(model, trainingClips, speech, options, clipAudio(command), bar.callback(),
                                           [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
}

void trainSynthInto(const std::string& modelPath, const model::SpeakerModel& model, const std::vector<ClipEntry>& clips,
                    const speech2face::SynthTrainingOptions& options, bool subset,
                    const speech2face::SpeechNormalisation* norm)
{
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<ClipEntry> training =
        subset ? speech2face::trainingClipsAmong(model, clips) : speech2face::trainingClipsOf(model, clips);
    bool fitted = false;
    const audio::SpeechModel speech = speechModelFor(modelPath, training, &fitted, norm);
    if (fitted)
        std::fprintf(stderr, "synth: fitted /speech (cmn=%s, cvn=%s, standardised PCA: %d of %d dims, %.1f%% of the variance)\n",
                     audio::cmnModeName(speech.cmnMode()), audio::cvnModeName(speech.cvnMode()), speech.modes(),
                     speech.featureDims(), 100.0 * speech.pca().keptEnergy());
    const speech2face::SynthModel synth = trainSynthModelFor(model, training, speech, options, "synth");
    const std::string names = synth.nodes.front();
    auto w = io::ModelWriter::update(modelPath);
    synth.save(w);
    w.commit();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("synth: %zu clips, nodes %s (%d dims), HMCM %d states on %d appearance modes, %d candidates%s, in %.0f s -> %s\n",
                training.size(), names.c_str(), synth.outputDims(), synth.hmcm->states(),
                synth.hmcm->truncatedDims(), synth.hmcm->candidates(),
                synth.sam ? (", SAM " + std::to_string(synth.sam->clusters()) + " clusters").c_str() : "", s,
                modelPath.c_str());
}

}  // namespace hf::cli
