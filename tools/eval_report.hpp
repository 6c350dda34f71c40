// The data of `hierface eval`'s report: per configuration and sentence the
// trajectory scores (lib/eval trajectory.hpp), their means and s.d.
// (stats::summarise) in summary.json, and the first modes and the mouth
// opening of the truth and every configuration in trajectories.json;
// reports/eval.py makes index.html and the per-sentence figures from them
// (tools/report_runner.hpp).
#pragma once

#include "hierface/eval/silence.hpp"
#include "hierface/eval/synthesis_eval.hpp"
#include "hierface/eval/trajectory.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

namespace hf::cli {

class EvalReport {
public:
    explicit EvalReport(std::string dir) : dir_(std::move(dir)) {}

    void addConfig(const std::string& name, const std::string& description,
                   const std::vector<eval::TrajectoryScores>& scores, const std::vector<Eigen::MatrixXd>& trajectories);
    // The mouth in silence (GRID `sil`), pooled over sentences, for one configuration.
    void addSilence(const std::string& name, const eval::SilenceScores& silence);
    // Bilabial closures and wide openings (articulation.hpp), summed over sentences.
    void addArticulation(const std::string& name, const eval::ArticulationScores& articulation);
    std::string summaryLine(const std::string& name) const;

    // Writes summary.json and trajectories.json (the data of the page and
    // figures reports/eval.py makes).
    void write(const std::vector<std::string>& ids, const std::vector<Eigen::MatrixXd>& truth) const;

private:
    struct Config {
        std::string name, description;
        std::vector<eval::TrajectoryScores> scores;
        std::vector<Eigen::MatrixXd> trajectories;
        eval::SilenceScores silence;
        eval::ArticulationScores articulation;
    };
    Config& config(const std::string& name);
    nlohmann::json trajectoriesJson(const std::vector<std::string>& ids, const std::vector<Eigen::MatrixXd>& truth) const;
    std::string dir_;
    std::vector<Config> configs_;
};

// The report data of an evaluation (every configuration with its silence
// figures) written into `dir` (made if missing); makeReport("eval", dir)
// then writes the page.
void writeEvalReport(const eval::EvalResult& result, const std::string& dir);
// One configuration's means on one line (EvalReport::summaryLine).
std::string summaryLine(const eval::ConfigResult& config);

}  // namespace hf::cli
