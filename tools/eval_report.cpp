#include "eval_report.hpp"

#include "plot.hpp"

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
    configs_.push_back({name, description, scores, trajectories, {}, {}, {}, {}});
}

EvalReport::Config& EvalReport::config(const std::string& name)
{
    for (auto& c : configs_)
        if (c.name == name) return c;
    throw InvalidArgument("No configuration " + name + " in the report.");
}

void EvalReport::addJudge(const std::string& name, const std::vector<double>& r0, const std::vector<int>& lag,
                          const std::vector<double>& lmd)
{
    Config& c = config(name);
    c.judgeR0 = r0, c.judgeLag = lag, c.judgeLmd = lmd;
}

void EvalReport::addSilence(const std::string& name, const eval::SilenceScores& silence) { config(name).silence = silence; }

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
            o["mean"][m] = std::isfinite(st.mean) ? nlohmann::json(st.mean) : nlohmann::json(nullptr);
            o["sd"][m] = std::isfinite(st.sd) ? nlohmann::json(st.sd) : nlohmann::json(nullptr);
            auto& per = o["per_sentence"][m];
            per = nlohmann::json::array();
            for (double x : v) per.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
        }
        if (c.silence.frames > 0) {
            const auto& sl = c.silence;
            o["silence"] = {{"frames", sl.frames},          {"synth_mean_px", sl.synthMean}, {"synth_sd_px", sl.synthSd},
                            {"truth_mean_px", sl.truthMean}, {"truth_sd_px", sl.truthSd},    {"sd_ratio", sl.sdRatio()},
                            {"mean_offset_sd", sl.meanOffset()}, {"calm", sl.calm()}};
        }
        if (!c.judgeR0.empty()) {
            o["judge"]["r0"] = summarise(c.judgeR0).mean;
            o["judge"]["lmd"] = summarise(c.judgeLmd).mean;
            std::vector<double> lags;
            for (int l : c.judgeLag) lags.push_back(std::abs(l));
            o["judge"]["abs_lag"] = summarise(lags).mean;
            o["judge"]["per_sentence_r0"] = c.judgeR0;
            o["judge"]["per_sentence_lag"] = c.judgeLag;
            o["judge"]["per_sentence_lmd"] = c.judgeLmd;
        }
    }
    writeTextAtomically(dir_ + "/summary.json", j.dump(1) + "\n");

    // Plots: opening and the first three modes, truth against the main configurations.
    const std::vector<std::string> shown = {"default", "hmcm-thesis", "sam", "knn"};
    plot::prepareOutputDir(dir_ + "/plots");
    for (size_t i = 0; i < ids.size(); ++i) {
        std::vector<cv::Mat> panels;
        for (int panel = 0; panel < 4; ++panel) {
            plot::Axes ax;
            ax.xLabel = "frame";
            ax.title = panel == 0 ? ids[i] + ": mouth opening (px)" : ids[i] + ": c mode " + std::to_string(panel - 1);
            auto series = [&](const std::string& label, const std::vector<double>& y, int colour, int thick) {
                plot::Line l;
                l.label = label;
                l.y = y;
                for (size_t k = 0; k < y.size(); ++k) l.x.push_back(double(k));
                l.colour = colour < 0 ? cv::Scalar(0, 0, 0) : plot::paletteColour(colour);
                l.thickness = thick;
                ax.lines.push_back(l);
            };
            int colour = 0;
            for (const auto& c : configs_) {
                if (std::find(shown.begin(), shown.end(), c.name) == shown.end()) continue;
                if (panel == 0) {
                    // opening per scored frame (frames without a face are left out)
                    if (colour == 0) series("truth", c.scores[i].openingTruth, -1, 2);
                    series(c.name, c.scores[i].openingSynth, colour, 1);
                } else {
                    const Eigen::MatrixXd& t = c.trajectories[i];
                    if (panel - 1 >= t.cols()) continue;
                    std::vector<double> y(static_cast<size_t>(t.rows()));
                    for (Eigen::Index k = 0; k < t.rows(); ++k) y[static_cast<size_t>(k)] = t(k, panel - 1);
                    if (colour == 0) {
                        std::vector<double> ty(static_cast<size_t>(truth[i].rows()));
                        for (Eigen::Index k = 0; k < truth[i].rows(); ++k) ty[static_cast<size_t>(k)] = truth[i](k, panel - 1);
                        series("truth", ty, -1, 2);
                    }
                    series(c.name, y, colour, 1);
                }
                ++colour;
            }
            panels.push_back(plot::draw(ax, cv::Size(720, 220)));
        }
        plot::writePng(dir_ + "/plots/" + ids[i] + ".png", plot::stack(panels));
    }

    std::ostringstream h;
    h << "<!doctype html><html><head><meta charset=\"utf-8\"><title>hierface eval</title>"
         "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}td,th{border:1px solid #ccc;"
         "padding:3px 8px;text-align:right}td:first-child,th:first-child{text-align:left}</style></head><body>"
         "<h1>Speech-driven synthesis: evaluation</h1><p>"
      << ids.size()
      << " test sentences, each synthesised from its own speech. RMS per frame averaged over frames (mean ± s.d. over "
         "sentences); opening r0 = Pearson r of the synthesised and real inner-lip gap; |lag| in video frames. Silence: "
         "inner-lip gap over the GRID <code>sil</code> frames (2 in from each edge), synthetic s.d. over real s.d. "
         "(target ≤ 1.5) and |mean difference| in real s.d. (target ≤ 1).</p>"
         "<table><tr><th>configuration</th>";
    for (const auto& [m, f] : metrics()) h << "<th>" << m << "</th>";
    h << "<th>silence s.d. ratio</th><th>silence offset</th><th>judge r0</th><th>judge LMD</th><th>judge |lag|</th></tr>";
    for (const auto& c : configs_) {
        h << "<tr><td><b>" << plot::htmlEscape(c.name) << "</b><br><small>" << plot::htmlEscape(c.description)
          << "</small></td>";
        for (const auto& [m, f] : metrics()) {
            const stats::Summary st = summarise(collect(c.scores, f));
            h << "<td>" << fmt(st.mean) << " ± " << fmt(st.sd) << "</td>";
        }
        h << "<td>" << fmt(c.silence.sdRatio(), 2) << "</td><td>" << fmt(c.silence.meanOffset(), 2) << "</td>";
        if (c.judgeR0.empty()) {
            h << "<td>–</td><td>–</td><td>–</td>";
        } else {
            std::vector<double> lags;
            for (int l : c.judgeLag) lags.push_back(std::abs(l));
            h << "<td>" << fmt(summarise(c.judgeR0).mean) << "</td><td>" << fmt(summarise(c.judgeLmd).mean, 4) << "</td><td>"
              << fmt(summarise(lags).mean, 2) << "</td>";
        }
        h << "</tr>";
    }
    h << "</table><h2>Trajectories</h2>";
    for (const auto& id : ids) h << "<p><img src=\"plots/" << plot::htmlEscape(id) << ".png\"></p>";
    h << "</body></html>\n";
    writeTextAtomically(dir_ + "/index.html", h.str());
}

void writeEvalReport(const eval::EvalResult& result, const std::string& dir)
{
    plot::prepareOutputDir(dir);
    EvalReport report(dir);
    for (const auto& c : result.configs) {
        report.addConfig(c.name, c.description, c.scores, c.trajectories);
        report.addSilence(c.name, c.silence.result());
    }
    report.write(result.ids, result.truths);
}

std::string summaryLine(const eval::ConfigResult& config)
{
    EvalReport report("");
    report.addConfig(config.name, config.description, config.scores, config.trajectories);
    report.addSilence(config.name, config.silence.result());
    return report.summaryLine(config.name);
}

}  // namespace hf::cli
