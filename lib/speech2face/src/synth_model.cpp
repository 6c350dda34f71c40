#include "hierface/speech2face/synth_model.hpp"

#include "hierface/core/enum_names.hpp"
#include "hierface/core/error.hpp"
#include "hierface/core/text.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"

#include <chrono>
#include <cstdio>
#include <numeric>

namespace hf::speech2face {

namespace {
constexpr EnumName<Method> kMethodNames[] = {
    {Method::Hmcm, "hmcm"}, {Method::Sam, "sam"}, {Method::Nn, "nn"}, {Method::Mlp, "mlp"}};
}  // namespace

const char* methodName(Method m)
{
    return enumName(kMethodNames, m);
}

Method parseMethod(const std::string& name)
{
    return parseEnum(kMethodNames, name, "synthesis method");
}

std::vector<int> speechDrivenNodes(const model::SpeakerModel& model)
{
    std::vector<int> out;
    for (int j = 0; j < static_cast<int>(model.nodes.size()); ++j) {
        const auto& n = model.nodes[static_cast<size_t>(j)];
        if (!n.animated) continue;
        for (const auto& m : n.meanings)
            if (m.feature == model::Feature::MouthOpen) {
                out.push_back(j);
                break;
            }
    }
    if (out.empty())
        throw DataError("The model has no animated node with a mouth-opening mode, so speech has nothing to drive.");
    return out;
}

int SynthModel::outputDims() const { return std::accumulate(nodeDims.begin(), nodeDims.end(), 0); }

int SynthModel::speechInputDims() const
{
    if (hmcm) return hmcm->speechDims();
    if (sam) return sam->speechDims();
    return 0;
}

double speechFingerprint(const audio::SpeechModel& speech)
{
    // Weighted sums so that a permutation or sign change also shows.
    const auto& p = speech.pca();
    double f = static_cast<double>(p.modes()) * 1e6 + static_cast<double>(p.dims()) * 1e3;
    for (Eigen::Index i = 0; i < p.basis().size(); ++i) f += (1.0 + 1e-3 * double(i)) * p.basis().data()[i];
    for (Eigen::Index i = 0; i < p.mean().size(); ++i) f += (2.0 + 1e-3 * double(i)) * p.mean()(i);
    for (Eigen::Index i = 0; i < speech.scale().size(); ++i) f += (3.0 + 1e-3 * double(i)) * speech.scale()(i);
    // The same PCA on differently normalised features is another model; 0
    // for cvn=none keeps the fingerprints of older files.
    f += 1e5 * double(static_cast<int>(speech.cvnMode()));
    return f;
}

namespace {

std::string join(const std::vector<std::string>& v)
{
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
    return s;
}

}  // namespace

void SynthModel::save(io::ModelWriter& w) const
{
    const std::string g = kSynthGroup;
    w.resetGroup(g);
    w.setAttribute(g, "version", std::int64_t(kSynthVersion));
    w.setAttribute(g, "nodes", join(nodes));
    w.writeIntVector(g + "/node_dims", nodeDims);
    w.setAttribute(g, "context_frames", std::int64_t(context.frames));
    w.setAttribute(g, "context_step", std::int64_t(context.step));
    w.setAttribute(g, "speech_fingerprint", speechFingerprint);
    w.setAttribute(g, "default_method", std::string(methodName(defaults.method)));
    w.setAttribute(g, "default_search", std::string(searchName(defaults.hmcm.search)));
    w.setAttribute(g, "default_join_weight", defaults.hmcm.viterbi.joinWeight);
    w.setAttribute(g, "default_beam", std::int64_t(defaults.hmcm.viterbi.beam));
    w.setAttribute(g, "default_post_filter", std::int64_t(defaults.postFilter ? 1 : 0));
    w.setAttribute(g, "default_neighbours", std::int64_t(defaults.neighbours));
    if (hmcm) hmcm->save(w, g + "/hmcm");
    if (sam) sam->save(w, g + "/sam");
    if (mlp) mlp->save(w, g + "/mlp");
}

SynthModel SynthModel::load(const io::ModelReader& r, const audio::SpeechModel& speech)
{
    const std::string g = kSynthGroup;
    if (!r.has(g))
        throw FormatError(withPath(r.path(), "this model has no /synth group (speech-driven synthesis): train it "
                                             "with `hierface build` or `hierface synth`."));
    auto fail = [&](const std::string& msg) { return FormatError(withPath(r.path(), "group /synth: " + msg)); };
    const std::int64_t version = r.intAttribute(g, "version");
    if (version != kSynthVersion)
        throw fail("unknown version " + std::to_string(version) + " (this build reads " + std::to_string(kSynthVersion) + ").");
    SynthModel m;
    m.nodes = splitCommas(r.stringAttribute(g, "nodes"), EmptyFields::Skip);
    m.nodeDims = r.readIntVector(g + "/node_dims");
    if (m.nodes.empty() || m.nodes.size() != m.nodeDims.size()) throw fail("its node list and node sizes disagree.");
    m.context.frames = static_cast<int>(r.intAttribute(g, "context_frames"));
    m.context.step = static_cast<int>(r.intAttribute(g, "context_step"));
    m.speechFingerprint = r.doubleAttribute(g, "speech_fingerprint");
    try {
        m.context.validate();
        m.defaults.method = parseMethod(r.stringAttribute(g, "default_method"));
        m.defaults.hmcm.search = parseSearch(r.stringAttribute(g, "default_search"));
    } catch (const InvalidArgument& e) {
        throw fail(e.what());
    }
    m.defaults.hmcm.viterbi.joinWeight = r.doubleAttribute(g, "default_join_weight");
    m.defaults.hmcm.viterbi.beam = static_cast<int>(r.intAttribute(g, "default_beam"));
    m.defaults.postFilter = r.intAttribute(g, "default_post_filter") != 0;
    // Optional: files written before method nn existed use the default k.
    if (r.hasAttribute(g, "default_neighbours"))
        m.defaults.neighbours = static_cast<int>(r.intAttribute(g, "default_neighbours"));
    if (m.defaults.neighbours < 1) throw fail("default_neighbours must be at least 1.");
    const double now = speech2face::speechFingerprint(speech);
    if (std::abs(now - m.speechFingerprint) > 1e-6 * (1.0 + std::abs(now)))
        throw fail("it was trained with another speech model than this file's /speech (refitted since?): retrain "
                   "it with `hierface synth`.");
    if (r.has(g + "/hmcm")) m.hmcm = HmcmModel::load(r, g + "/hmcm");
    if (r.has(g + "/sam")) m.sam = SamModel::load(r, g + "/sam");
    if (r.has(g + "/mlp")) m.mlp = MlpRegression::load(r, g + "/mlp");
    if (!m.hmcm && !m.sam && !m.mlp) throw fail("it holds no synthesis model (HMCM, SAM or MLP).");
    if (m.mlp) {
        const int want = speech.modes() * (2 * m.mlp->context().frames + 1);
        if (m.mlp->speechDims() != want || m.mlp->appearanceDims() != m.outputDims())
            throw fail("its MLP maps " + std::to_string(m.mlp->speechDims()) + " speech values to " +
                       std::to_string(m.mlp->appearanceDims()) + " appearance values where " + std::to_string(want) +
                       " and " + std::to_string(m.outputDims()) + " are expected.");
    }
    const int s = speech.modes() * (2 * m.context.frames + 1);
    for (const auto& [name, dims, want] :
         {std::tuple<const char*, int, int>{"HMCM", m.hmcm ? m.hmcm->appearanceDims() : m.outputDims(), m.outputDims()},
          {"SAM", m.sam ? m.sam->appearanceDims() : m.outputDims(), m.outputDims()},
          {"HMCM speech", m.hmcm ? m.hmcm->speechDims() : s, s},
          {"SAM speech", m.sam ? m.sam->speechDims() : s, s}})
        if (dims != want)
            throw fail(std::string("its ") + name + " part has " + std::to_string(dims) + " dimensions where " +
                       std::to_string(want) + " are expected.");
    return m;
}

SynthModel trainSynthModel(const std::vector<Utterance>& utterances, const std::vector<std::string>& nodes,
                           const std::vector<int>& nodeDims, const audio::SpeechModel& speech,
                           const SynthTrainingOptions& options, const std::function<void(const std::string&)>& progress)
{
    options.context.validate();
    auto say = [&](const std::string& s) {
        if (progress) progress(s);
    };
    std::vector<Utterance> withCtx = utterances;
    for (auto& u : withCtx) u.speech = withContext(u.speech, options.context);

    SynthModel m;
    m.nodes = nodes;
    m.nodeDims = nodeDims;
    m.context = options.context;
    m.speechFingerprint = speech2face::speechFingerprint(speech);
    m.defaults = options.defaults;
    const auto t0 = std::chrono::steady_clock::now();
    auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
    char line[200];
    m.hmcm = HmcmModel::train(withCtx, options.hmcm, [&](int restart, int it, double ll) {
        std::snprintf(line, sizeof line, "hmcm: restart %d iteration %d log-likelihood %.6g (%.0f s)", restart + 1, it, ll,
                      seconds());
        say(line);
    });
    if (options.trainSam) {
        m.sam = SamModel::train(withCtx, options.sam, [&](int restart, int it, double ll) {
            std::snprintf(line, sizeof line, "sam: restart %d iteration %d log-likelihood %.6g (%.0f s)", restart + 1, it,
                          ll, seconds());
            say(line);
        });
    }
    if (options.trainMlp) {
        m.mlp = MlpRegression::train(utterances, options.mlp, [&](int net, const stats::MlpEpoch& e) {
            std::snprintf(line, sizeof line, "mlp: network %d epoch %d training error %.4f held-out error %.4f (%.0f s)",
                          net + 1, e.epoch, e.trainLoss, e.validationLoss, seconds());
            say(line);
        });
    }
    return m;
}

}  // namespace hf::speech2face
