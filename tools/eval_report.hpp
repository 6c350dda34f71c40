// The report of `hierface eval`: per configuration and sentence the
// trajectory scores (lib/eval trajectory.hpp), their means and s.d.
// (stats::summarise),
// summary.json, index.html, and one PNG per sentence with the first modes
// and the mouth opening of the truth and the main configurations.
#pragma once

#include "hierface/eval/silence.hpp"
#include "hierface/eval/synthesis_eval.hpp"
#include "hierface/eval/trajectory.hpp"

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace hf::cli {

class EvalReport {
public:
    explicit EvalReport(std::string dir) : dir_(std::move(dir)) {}

    void addConfig(const std::string& name, const std::string& description,
                   const std::vector<eval::TrajectoryScores>& scores, const std::vector<Eigen::MatrixXd>& trajectories);
    // Judge figures of a rendered re-dub per sentence (r0, lag, LMD), for one configuration.
    void addJudge(const std::string& name, const std::vector<double>& r0, const std::vector<int>& lag,
                  const std::vector<double>& lmd);
    // The mouth in silence (GRID `sil`), pooled over sentences, for one configuration.
    void addSilence(const std::string& name, const eval::SilenceScores& silence);
    std::string summaryLine(const std::string& name) const;

    // Writes summary.json, index.html and plots/<id>.png.
    void write(const std::vector<std::string>& ids, const std::vector<Eigen::MatrixXd>& truth) const;

private:
    struct Config {
        std::string name, description;
        std::vector<eval::TrajectoryScores> scores;
        std::vector<Eigen::MatrixXd> trajectories;
        std::vector<double> judgeR0, judgeLmd;
        std::vector<int> judgeLag;
        eval::SilenceScores silence;
    };
    Config& config(const std::string& name);
    std::string dir_;
    std::vector<Config> configs_;
};

// The report of an evaluation (every configuration with its silence
// figures) written into `dir` (made if missing).
void writeEvalReport(const eval::EvalResult& result, const std::string& dir);
// One configuration's means on one line (EvalReport::summaryLine).
std::string summaryLine(const eval::ConfigResult& config);

}  // namespace hf::cli
