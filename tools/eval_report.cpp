#include "eval_report.hpp"

#include "report_runner.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/stats/summary.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace hf::cli {

namespace {

using stats::summarise;

template <class F>
std::vector<double> collect(const std::vector<eval::TrajectoryScores>& s, F f)
{
    std::vector<double> out;
    for (const auto& x : s) out.push_back(f(x));
    return out;
}

const std::vector<std::pair<const char*, double (*)(const eval::TrajectoryScores&)>>& metrics()
{
    static const std::vector<std::pair<const char*, double (*)(const eval::TrajectoryScores&)>> m = {
        {"luminance_rms", [](const eval::TrajectoryScores& s) { return s.luminanceRms; }},
        {"shape_rms_px", [](const eval::TrajectoryScores& s) { return s.shapeRmsPx; }},
        {"c_rms", [](const eval::TrajectoryScores& s) { return s.cRms; }},
        {"bx_rms", [](const eval::TrajectoryScores& s) { return s.bxRms; }},
        {"bl_rms", [](const eval::TrajectoryScores& s) { return s.blRms; }},
        {"opening_r0", [](const eval::TrajectoryScores& s) { return s.openingR0; }},
        {"opening_abs_lag", [](const eval::TrajectoryScores& s) { return double(std::abs(s.openingLag)); }},
    };
    return m;
}

std::string fmt(double v, int prec = 3)
{
    if (!std::isfinite(v)) return "–";
    char b[32];
    std::snprintf(b, sizeof b, "%.*f", prec, v);
    return b;
}

}  // namespace

void EvalReport::addConfig(const std::string& name, const std::string& description,
                           const std::vector<eval::TrajectoryScores>& scores, const std::vector<Eigen::MatrixXd>& trajectories)
{
    configs_.push_back({name, description, scores, trajectories, {}});
}

EvalReport::Config& EvalReport::config(const std::string& name)
{
    for (auto& c : configs_)
        if (c.name == name) return c;
    throw InvalidArgument("No configuration " + name + " in the report.");
}

void EvalReport::addSilence(const std::string& name, const eval::SilenceScores& silence) { config(name).silence = silence; }

void EvalReport::addArticulation(const std::string& name, const eval::ArticulationScores& articulation)
{
    config(name).articulation = articulation;
}

std::string EvalReport::summaryLine(const std::string& name) const
{
    for (const auto& c : configs_) {
        if (c.name != name) continue;
        std::ostringstream s;
        for (const auto& [m, f] : metrics()) {
            const stats::Summary st = summarise(collect(c.scores, f));
            s << m << " " << fmt(st.mean) << "  ";
        }
        if (c.silence.frames > 0)
            s << "silence sd_ratio " << fmt(c.silence.sdRatio(), 2) << " offset_sd " << fmt(c.silence.meanOffset(), 2);
        const eval::ArticulationScores& a = c.articulation;
        if (a.realClosures + a.openOnsets + a.widePeaks > 0)
            s << "  closures " << a.reproducedClosures << "/" << a.realClosures << " false " << a.falseClosures << "/"
              << a.openOnsets << " peaks " << a.peaksReached << "/" << a.widePeaks;
        return s.str();
    }
    return {};
}

void EvalReport::write(const std::vector<std::string>& ids, const std::vector<Eigen::MatrixXd>& truth) const
{
    nlohmann::json j;
    j["sentences"] = ids;
    for (const auto& c : configs_) {
        auto& o = j["configs"][c.name];
        o["description"] = c.description;
        for (const auto& [m, f] : metrics()) {
            const auto v = collect(c.scores, f);
            const stats::Summary st = summarise(v);
            o["mean"][m] = jsonNumber(st.mean);
            o["sd"][m] = jsonNumber(st.sd);
            auto& per = o["per_sentence"][m];
            per = nlohmann::json::array();
            for (double x : v) per.push_back(jsonNumber(x));
        }
        if (c.silence.frames > 0) {
            const auto& sl = c.silence;
            o["silence"] = {{"frames", sl.frames},          {"synth_mean_px", sl.synthMean}, {"synth_sd_px", sl.synthSd},
                            {"truth_mean_px", sl.truthMean}, {"truth_sd_px", sl.truthSd},    {"sd_ratio", sl.sdRatio()},
                            {"mean_offset_sd", sl.meanOffset()}, {"calm", sl.calm()}};
        }
        const eval::ArticulationScores& a = c.articulation;
        if (a.realClosures + a.openOnsets + a.widePeaks > 0)
            o["articulation"] = {{"real_closures", a.realClosures},       {"reproduced_closures", a.reproducedClosures},
                                 {"closure_rate", jsonNumber(a.closureRate())}, {"open_onsets", a.openOnsets},
                                 {"false_closures", a.falseClosures},     {"false_closure_rate", jsonNumber(a.falseClosureRate())},
                                 {"wide_openings", a.widePeaks},          {"openings_reached", a.peaksReached},
                                 {"opening_rate", jsonNumber(a.peakRate())}};
    }
    writeTextAtomically(dir_ + "/summary.json", j.dump(1) + "\n");
    writeTextAtomically(dir_ + "/trajectories.json", trajectoriesJson(ids, truth).dump() + "\n");
}

// The series of the per-sentence figures (reports/eval.py): the first modes
// of the truth and of every configuration, and the mouth opening of each
// scored frame (docs/file-formats.md "Evaluation report").
nlohmann::json EvalReport::trajectoriesJson(const std::vector<std::string>& ids, const std::vector<Eigen::MatrixXd>& truth) const
{
    const auto columns = [](const Eigen::MatrixXd& t) {
        nlohmann::json out = nlohmann::json::array();
        for (Eigen::Index m = 0; m < std::min<Eigen::Index>(3, t.cols()); ++m) {
            std::vector<double> y(static_cast<size_t>(t.rows()));
            for (Eigen::Index k = 0; k < t.rows(); ++k) y[static_cast<size_t>(k)] = t(k, m);
            out.push_back(jsonSeries(y));
        }
        return out;
    };
    nlohmann::json j = {{"format", "hierface-eval-trajectories"}, {"version", 1}, {"configs", nlohmann::json::array()},
                        {"sentences", nlohmann::json::array()}};
    for (const auto& c : configs_) j["configs"].push_back(c.name);  // in the order evaluated
    for (size_t i = 0; i < ids.size(); ++i) {
        nlohmann::json s = {{"id", ids[i]}, {"truth_c", columns(truth[i])}, {"configs", nlohmann::json::array()}};
        for (const auto& c : configs_) {
            const eval::TrajectoryScores& sc = c.scores[i];
            s["configs"].push_back({{"name", c.name},
                                    {"c", columns(c.trajectories[i])},
                                    {"opening_frames", sc.openingFrames},
                                    {"opening_synth_px", jsonSeries(sc.openingSynth)},
                                    {"opening_truth_px", jsonSeries(sc.openingTruth)}});
        }
        j["sentences"].push_back(std::move(s));
    }
    return j;
}

void writeEvalReport(const eval::EvalResult& result, const std::string& dir)
{
    prepareReportDir(dir);
    EvalReport report(dir);
    for (const auto& c : result.configs) {
        report.addConfig(c.name, c.description, c.scores, c.trajectories);
        report.addSilence(c.name, c.silence.result());
        report.addArticulation(c.name, c.articulation);
    }
    report.write(result.ids, result.truths);
}

std::string summaryLine(const eval::ConfigResult& config)
{
    EvalReport report("");
    report.addConfig(config.name, config.description, config.scores, config.trajectories);
    report.addSilence(config.name, config.silence.result());
    report.addArticulation(config.name, config.articulation);
    return report.summaryLine(config.name);
}

}  // namespace hf::cli
