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

void addSynthOptions(CLI::App& app, SynthTrainingArgs& a)
{
    speech2face::SynthTrainingOptions& o = a.options;
    option(app, "--states", o.hmcm.states, "K", "HMCM states");
    option(app, "--synth-energy", o.hmcm.energy, "E", "appearance variance the HMCM and SAM cluster on");
    option(app, "--restarts", o.hmcm.restarts, "N", "EM / Baum-Welch restarts");
    option(app, "--iterations", o.hmcm.iterations, "N", "EM / Baum-Welch iterations per restart");
    option(app, "--clusters", o.sam.clusters, "K", "SAM clusters");
    option(app, "--context", o.context.frames, "N", "speech context: neighbour frames on each side");
    option(app, "--context-step", o.context.step, "N", "speech context: frames between neighbours");
    option(app, "--neighbours", o.defaults.neighbours, "K", "method nn: training frames averaged")->check(atLeast(1));
    option(app, "--mlp-context", o.mlp.context.frames, "N", "method mlp: neighbour frames on each side");
    option(app, "--mlp-hidden", a.mlpHidden, "H", "method mlp: units in each of its two hidden layers");
    option(app, "--mlp-epochs", o.mlp.net.maxEpochs, "N", "method mlp: training epochs at most");
    option(app, "--mlp-ensemble", o.mlp.ensemble, "N", "method mlp: networks averaged");
    flag(app, "--no-mlp", a.noMlp, "do not train the MLP");
    option(app, "--default-method", a.method, "M", "method synthesis uses by default: hmcm, sam, nn or mlp")
        ->check(parsedBy(speech2face::parseMethod));
    option(app, "--default-search", a.search, "S", "HMCM search used by default: thesis or viterbi")
        ->check(parsedBy(speech2face::parseSearch));
    option(app, "--join-weight", o.defaults.hmcm.viterbi.joinWeight, "W", "Viterbi search: join cost weight");
    flag(app, "--no-sam", a.noSam, "train the HMCM only");
}

speech2face::SynthTrainingOptions SynthTrainingArgs::resolve() const
{
    speech2face::SynthTrainingOptions o = options;
    o.sam.energy = o.hmcm.energy;
    o.sam.restarts = o.hmcm.restarts;
    o.sam.iterations = o.hmcm.iterations;
    o.defaults.method = speech2face::parseMethod(method);
    o.defaults.hmcm.search = speech2face::parseSearch(search);
    o.trainSam = !noSam;
    o.trainMlp = !noMlp;
    o.mlp.net.hidden.assign(2, mlpHidden);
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
