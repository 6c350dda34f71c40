#include "hierface/speech2face/clip_training.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"

#include <map>
#include <set>

namespace hf::speech2face {

namespace {

// Clips read one after the other, reported as ClipProgress says.
template <typename Read>
void forEachClip(const std::vector<ClipEntry>& clips, const ClipProgress& progress, Read read)
{
    const long total = static_cast<long>(clips.size());
    if (progress) progress(0, total, "");
    for (size_t i = 0; i < clips.size(); ++i) {
        read(clips[i]);
        if (progress) progress(static_cast<long>(i + 1), total, clips[i].id);
    }
}

}  // namespace

std::vector<ClipEntry> trainingClipsOf(const model::SpeakerModel& model, const std::vector<ClipEntry>& clips)
{
    std::map<std::string, const ClipEntry*> byId;
    for (const auto& c : clips) byId[c.id] = &c;
    std::vector<ClipEntry> out;
    for (const auto& id : model.corpus.clipIds) {
        const auto it = byId.find(id);
        if (it == byId.end())
            throw DataError("The model was built on clip " + id +
                            ", which is not among the clips given: pass the corpus it was built from.");
        out.push_back(*it->second);
    }
    return out;
}

std::vector<ClipEntry> trainingClipsAmong(const model::SpeakerModel& model, const std::vector<ClipEntry>& clips)
{
    const std::set<std::string> ids(model.corpus.clipIds.begin(), model.corpus.clipIds.end());
    std::vector<ClipEntry> out;
    for (const auto& c : clips)
        if (ids.count(c.id)) out.push_back(c);
    if (out.empty()) throw DataError("None of the clips given is one of the model's training clips.");
    return out;
}

Eigen::MatrixXf clipFeatures(const ClipEntry& clip, const audio::SpeechModel& speech, const ClipAudio& audio)
{
    return speech.features(audio(clip, speech.mfccOptions().sampleRate));
}

std::vector<Utterance> trainingUtterances(const model::SpeakerModel& model, const std::vector<int>& nodes,
                                          const std::vector<std::string>& ids,
                                          const std::vector<Eigen::MatrixXf>& features,
                                          const audio::SpeechModel& speech)
{
    if (ids.size() != features.size())
        throw InvalidArgument("Training utterances need one feature matrix per clip: " + std::to_string(ids.size()) +
                              " clips, " + std::to_string(features.size()) + " matrices.");
    const std::vector<Eigen::MatrixXd> c25 = appearanceByClip(model, nodes);
    std::map<std::string, size_t> corpusIndex;
    for (size_t k = 0; k < model.corpus.clipIds.size(); ++k) corpusIndex[model.corpus.clipIds[k]] = k;
    const double rate = 1000.0 / speech.mfccOptions().frameShiftMs;
    std::vector<Utterance> out;
    for (size_t i = 0; i < ids.size(); ++i) {
        const auto at = corpusIndex.find(ids[i]);
        if (at == corpusIndex.end()) throw DataError("Clip " + ids[i] + " is not one of the model's training clips.");
        Utterance u;
        u.id = ids[i];
        u.speech = speech.apply(features[i]);
        u.appearance = resampleToSpeechRate(c25[at->second], model.corpus.fps, static_cast<int>(u.speech.rows()), rate);
        out.push_back(std::move(u));
    }
    return out;
}

std::vector<Utterance> readTrainingUtterances(const model::SpeakerModel& model, const std::vector<int>& nodes,
                                              const std::vector<ClipEntry>& trainingClips,
                                              const audio::SpeechModel& speech, const ClipAudio& audio,
                                              const ClipProgress& progress, std::vector<Eigen::MatrixXf>* featuresOut)
{
    const std::set<std::string> known(model.corpus.clipIds.begin(), model.corpus.clipIds.end());
    std::vector<std::string> ids;
    for (const auto& c : trainingClips) {
        if (!known.count(c.id)) throw DataError("Clip " + c.id + " is not one of the model's training clips.");
        ids.push_back(c.id);
    }
    std::vector<Eigen::MatrixXf> features;
    forEachClip(trainingClips, progress,
                [&](const ClipEntry& c) { features.push_back(clipFeatures(c, speech, audio)); });
    std::vector<Utterance> out = trainingUtterances(model, nodes, ids, features, speech);
    if (featuresOut) *featuresOut = std::move(features);
    return out;
}

SynthModel trainSynthModelFor(const model::SpeakerModel& model, const std::vector<ClipEntry>& trainingClips,
                              const audio::SpeechModel& speech, const SynthTrainingOptions& options,
                              const ClipAudio& audio, const ClipProgress& progress,
                              const std::function<void(const std::string&)>& lines)
{
    const std::vector<int> nodes = speechDrivenNodes(model);
    std::vector<std::string> names;
    std::vector<int> dims;
    for (int j : nodes) {
        names.push_back(model.nodes[static_cast<size_t>(j)].name);
        dims.push_back(model.nodes[static_cast<size_t>(j)].appearance.modes());
    }
    const auto utterances = readTrainingUtterances(model, nodes, trainingClips, speech, audio, progress);
    return trainSynthModel(utterances, names, dims, speech, options, lines);
}

audio::SpeechModel fitSpeechModel(const std::vector<ClipEntry>& clips, const SpeechNormalisation& norm,
                                  const ClipAudio& audio, const ClipProgress& progress)
{
    const audio::MfccOptions opt;
    const int window = audio::RunningCmn::kDefaultWindowFrames;
    std::vector<Eigen::MatrixXf> features;
    forEachClip(clips, progress, [&](const ClipEntry& c) {
        features.push_back(audio::speechFeatures(audio(c, opt.sampleRate), opt, norm.cmn, window, norm.cvn));
    });
    return audio::SpeechModel::fit(features, opt, norm.cmn, 0.98, window, true, norm.cvn);
}

SpeechModelChoice speechModelFor(const std::string& modelPath, const std::vector<ClipEntry>& clips,
                                 const SpeechNormalisation& norm, const ClipAudio& audio, const ClipProgress& progress)
{
    {
        const io::ModelReader r(modelPath);
        if (r.has(audio::kSpeechGroup)) return {audio::SpeechModel::load(r), false};
    }
    SpeechModelChoice choice{fitSpeechModel(clips, norm, audio, progress), true};
    auto w = io::ModelWriter::update(modelPath);
    choice.speech.save(w);
    w.commit();
    return choice;
}

}  // namespace hf::speech2face
