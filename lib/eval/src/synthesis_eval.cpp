#include "hierface/eval/synthesis_eval.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace hf::eval {

Eigen::MatrixXd truthParameters(const std::vector<TruthFrame>& truth, int dims)
{
    Eigen::MatrixXd c = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(truth.size()), dims, std::nan(""));
    for (size_t k = 0; k < truth.size(); ++k) {
        if (!truth[k].valid) continue;
        if (truth[k].analysis.c.size() != dims)
            throw InvalidArgument("Truth frame " + std::to_string(k) + " has " + std::to_string(truth[k].analysis.c.size()) +
                                  " parameters, not " + std::to_string(dims) + ".");
        c.row(static_cast<Eigen::Index>(k)) = truth[k].analysis.c.transpose();
    }
    return c;
}

const ConfigResult* EvalResult::find(const std::string& name) const
{
    const auto it = std::find_if(configs.begin(), configs.end(), [&](const ConfigResult& c) { return c.name == name; });
    return it == configs.end() ? nullptr : &*it;
}

void EvalResult::pool(const EvalResult& other)
{
    for (const auto& c : other.configs) {
        auto it = std::find_if(configs.begin(), configs.end(), [&](const ConfigResult& x) { return x.name == c.name; });
        if (it == configs.end()) {
            configs.push_back({c.name, c.description, {}, {}, {}, {}});
            it = configs.end() - 1;
        }
        it->scores.insert(it->scores.end(), c.scores.begin(), c.scores.end());
        it->trajectories.insert(it->trajectories.end(), c.trajectories.begin(), c.trajectories.end());
        it->silence.merge(c.silence);
        it->articulation += c.articulation;
    }
    ids.insert(ids.end(), other.ids.begin(), other.ids.end());
    truths.insert(truths.end(), other.truths.begin(), other.truths.end());
}

EvalResult evaluate(const model::NodeModel& node, const std::vector<Configuration>& configurations,
                    const std::vector<EvalSentence>& sentences, const std::function<void(const ConfigResult&)>& done)
{
    EvalResult result;
    for (const auto& cfg : configurations) {
        ConfigResult r{cfg.name, cfg.description, {}, {}, {}, {}};
        for (size_t i = 0; i < sentences.size(); ++i) {
            r.trajectories.push_back(cfg.run(sentences, i));
            r.scores.push_back(scoreTrajectory(node, sentences[i].truth, r.trajectories.back()));
            const auto& sc = r.scores.back();
            r.silence.add(sc.openingSynth, sc.openingTruth, sc.openingFrames, sentences[i].stillFrames);
            if (!sentences[i].words.empty())
                r.articulation += scoreArticulation(sentences[i].words, sentences[i].fps, sc,
                                                    static_cast<int>(sentences[i].truth.size()));
        }
        result.configs.push_back(std::move(r));
        if (done) done(result.configs.back());
    }
    for (const auto& s : sentences) {
        result.ids.push_back(s.id);
        result.truths.push_back(s.truthC);
    }
    return result;
}

}  // namespace hf::eval
