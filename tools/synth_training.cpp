#include "synth_training.hpp"

#include "audio_input.hpp"
#include "cli.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/io/model_file.hpp"

#include <chrono>
#include <cstdio>
#include <map>
#include <set>

namespace hf::cli {

std::vector<ClipEntry> trainingClipsOf(const model::SpeakerModel& model, const std::vector<ClipEntry>& clips)
{
    std::map<std::string, const ClipEntry*> byId;
    for (const auto& c : clips) byId[c.id] = &c;
    std::vector<ClipEntry> out;
    for (const auto& id : model.corpus.clipIds) {
        const auto it = byId.find(id);
        if (it == byId.end())
            throw DataError("The model was built on clip " + id + ", which is not among the clips given: pass the corpus "
                            "it was built from.");
        out.push_back(*it->second);
    }
    return out;
}

Eigen::MatrixXf featuresOfClip(const ClipEntry& clip, const audio::SpeechModel& speech, const std::string& command)
{
    return speech.features(readSpeech(clip.videoPath, speech.mfccOptions().sampleRate, command));
}

std::vector<speech2face::Utterance> trainingUtterances(const model::SpeakerModel& model, const std::vector<int>& nodes,
                                                       const std::vector<ClipEntry>& trainingClips,
                                                       const audio::SpeechModel& speech, const std::string& command,
                                                       std::vector<Eigen::MatrixXf>* featuresOut)
{
    const std::vector<Eigen::MatrixXd> c25 = speech2face::appearanceByClip(model, nodes);
    std::map<std::string, size_t> corpusIndex;
    for (size_t k = 0; k < model.corpus.clipIds.size(); ++k) corpusIndex[model.corpus.clipIds[k]] = k;
    const double rate = 1000.0 / speech.mfccOptions().frameShiftMs;
    std::vector<speech2face::Utterance> out;
    ProgressBar bar(command + ": speech", static_cast<long>(trainingClips.size()), "clips");
    for (size_t i = 0; i < trainingClips.size(); ++i) {
        speech2face::Utterance u;
        u.id = trainingClips[i].id;
        Eigen::MatrixXf f = featuresOfClip(trainingClips[i], speech, command);
        u.speech = speech.apply(f);
        if (featuresOut) featuresOut->push_back(std::move(f));
        const auto at = corpusIndex.find(u.id);
        if (at == corpusIndex.end()) throw DataError("Clip " + u.id + " is not one of the model's training clips.");
        u.appearance =
            speech2face::resampleToSpeechRate(c25[at->second], model.corpus.fps, static_cast<int>(u.speech.rows()), rate);
        out.push_back(std::move(u));
        bar.update(static_cast<long>(i + 1), trainingClips[i].id);
    }
    bar.finish(std::to_string(out.size()) + " clips");
    return out;
}

audio::SpeechModel speechModelFor(const std::string& modelPath, const std::vector<ClipEntry>& clips, bool* fitted,
                                  const SpeechNormalisation* norm)
{
    const SpeechNormalisation want = norm ? *norm : SpeechNormalisation{};
    {
        io::ModelReader r(modelPath);
        if (r.has(audio::kSpeechGroup)) {
            if (fitted) *fitted = false;
            audio::SpeechModel kept = audio::SpeechModel::load(r);
            if (norm && (kept.cmnMode() != want.cmn || kept.cvnMode() != want.cvn))
                std::fprintf(stderr, "warning: %s keeps its /speech (cmn=%s, cvn=%s); --cmn/--cvn only apply to a /speech "
                                     "fitted now: refit it with `hierface speech`\n", modelPath.c_str(),
                             audio::cmnModeName(kept.cmnMode()), audio::cvnModeName(kept.cvnMode()));
            return kept;
        }
    }
    audio::MfccOptions opt;
    std::vector<Eigen::MatrixXf> features;
    ProgressBar bar("speech model", static_cast<long>(clips.size()), "clips");
    for (size_t i = 0; i < clips.size(); ++i) {
        features.push_back(audio::speechFeatures(readSpeech(clips[i].videoPath, opt.sampleRate, "speech"), opt, want.cmn,
                                                 audio::RunningCmn::kDefaultWindowFrames, want.cvn));
        bar.update(static_cast<long>(i + 1), clips[i].id);
    }
    bar.finish("");
    auto speech = audio::SpeechModel::fit(features, opt, want.cmn, 0.98, audio::RunningCmn::kDefaultWindowFrames, true,
                                          want.cvn);
    auto w = io::ModelWriter::update(modelPath);
    speech.save(w);
    w.commit();
    if (fitted) *fitted = true;
    return speech;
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
    const std::vector<int> nodes = speech2face::speechDrivenNodes(model);
    std::vector<std::string> names;
    std::vector<int> dims;
    for (int j : nodes) {
        names.push_back(model.nodes[static_cast<size_t>(j)].name);
        dims.push_back(model.nodes[static_cast<size_t>(j)].appearance.modes());
    }
    const auto utterances = trainingUtterances(model, nodes, trainingClips, speech, command);
    return speech2face::trainSynthModel(utterances, names, dims, speech, options,
                                        [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
}

void trainSynthInto(const std::string& modelPath, const model::SpeakerModel& model, const std::vector<ClipEntry>& clips,
                    const speech2face::SynthTrainingOptions& options, bool subset, const SpeechNormalisation* norm)
{
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<ClipEntry> training;
    if (subset) {
        const std::set<std::string> ids(model.corpus.clipIds.begin(), model.corpus.clipIds.end());
        for (const auto& c : clips)
            if (ids.count(c.id)) training.push_back(c);
        if (training.empty()) throw DataError("None of the clips given is one of the model's training clips.");
    } else {
        training = trainingClipsOf(model, clips);
    }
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
