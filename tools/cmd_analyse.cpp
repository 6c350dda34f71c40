// `hierface analyse MODEL -o DIR`: how the appearance parameters move over
// the training clips. Per node, the first K modes of c against time for a
// few clips; for nodes whose eye-open meaning is known, the eye-open mode's
// trajectory with the blinks found in it, and blink onset/offset durations
// over all training clips (thesis §10.1: onset ≈ 3, offset ≈ 7 frames at
// 25 fps). The series go into DIR/analyse.json, every blink into
// DIR/blinks.csv; reports/analyse.py draws the plots and DIR/index.html.
#include "report_options.hpp"
#include "commands.hpp"
#include "model_input.hpp"
#include "report_runner.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/core/text.hpp"
#include "hierface/eval/blinks.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

namespace hf::cli {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The training rows of one clip, in frame order.
struct ClipRows {
    int clip = 0;
    std::vector<int> frame, row;
};

std::vector<ClipRows> groupByClip(const model::CorpusSummary& c, std::int64_t rows)
{
    if (static_cast<std::int64_t>(c.frameClip.size()) != rows || static_cast<std::int64_t>(c.frameIndex.size()) != rows)
        throw FormatError("the model's corpus summary does not list a clip and frame for each of its " + std::to_string(rows) +
                          " training frames.");
    std::vector<std::vector<std::pair<int, int>>> per(c.clipIds.size());
    for (std::int64_t r = 0; r < rows; ++r) {
        const int k = c.frameClip[static_cast<size_t>(r)];
        if (k < 0 || k >= static_cast<int>(per.size()))
            throw FormatError("training frame " + std::to_string(r) + " names clip " + std::to_string(k) + ", which the corpus does not have.");
        per[static_cast<size_t>(k)].push_back({c.frameIndex[static_cast<size_t>(r)], static_cast<int>(r)});
    }
    std::vector<ClipRows> out;
    for (size_t k = 0; k < per.size(); ++k) {
        std::sort(per[k].begin(), per[k].end());
        ClipRows cr;
        cr.clip = static_cast<int>(k);
        for (const auto& [f, r] : per[k]) {
            cr.frame.push_back(f);
            cr.row.push_back(r);
        }
        out.push_back(std::move(cr));
    }
    return out;
}

// Time axis and values of one clip, NaN (null) where frames are missing so
// the plot does not bridge gaps.
std::vector<double> clipTimes(const ClipRows& cr, double fps)
{
    std::vector<double> x;
    for (size_t k = 0; k < cr.frame.size(); ++k) {
        if (k > 0 && cr.frame[k] != cr.frame[k - 1] + 1) x.push_back((cr.frame[k - 1] + 1) / fps);
        x.push_back(cr.frame[k] / fps);
    }
    return x;
}

nlohmann::json clipValues(const ClipRows& cr, const std::vector<double>& v)
{
    std::vector<double> y;
    for (size_t k = 0; k < cr.frame.size(); ++k) {
        if (k > 0 && cr.frame[k] != cr.frame[k - 1] + 1) y.push_back(kNaN);
        y.push_back(v[static_cast<size_t>(cr.row[k])]);
    }
    return jsonSeries(y);
}

// The blinks of one clip (eval::findBlinks) in the eye-open trajectory `e`
// (indexed by row); blinkClip gets the clip of each.
void findClipBlinks(const ClipRows& cr, const std::vector<double>& e, double threshold,
                    std::vector<eval::Blink>& blinks, std::vector<int>& blinkClip)
{
    std::vector<double> v(cr.frame.size());
    for (size_t k = 0; k < v.size(); ++k) v[k] = e[static_cast<size_t>(cr.row[k])];
    for (const eval::Blink& b : eval::findBlinks(cr.frame, v, threshold)) {
        blinks.push_back(b);
        blinkClip.push_back(cr.clip);
    }
}

const model::ModeMeaning* eyeOpenMeaning(const model::NodeModel& n)
{
    for (const auto& m : n.meanings)
        if (m.feature == model::Feature::EyeOpen) return &m;
    return nullptr;
}

}  // namespace

int runAnalyse(int argc, char** argv)
{
    AnalyseOptions o;
    Parser parser("analyse", "MODEL -o DIR [--node N] [--clips ID,ID,...] [--modes K]",
                  "Plots each node's first K appearance parameters (in s.d.) against time over training clips, one\n"
                  "PNG per node; for nodes with an eye-open meaning also the eye-open trajectory with the blinks found\n"
                  "in it (dips below mean - 2 s.d. by default), and prints blink onset/offset durations over all training clips.\n"
                  "Writes DIR/index.html linking the plots and DIR/blinks.csv.");
    if (!parser.parse(argc, argv, o)) return 0;
    const ParsedArgs p(parser.app, {o.model});
    const std::string &path = o.model, &dir = o.out;
    const int modes = o.modes;
    const double blinkSd = o.blinkSd;

    const auto model = loadAppearanceModel(path);
    const model::SpeakerModel& m = *model;
    const auto& corpus = m.corpus;
    const double fps = corpus.fps > 0 ? corpus.fps : 25.0;

    const std::vector<const model::NodeModel*> nodes = selectNodes(m, p.has("node") ? p.get("node") : "", path);
    std::vector<int> chosen;
    if (p.has("clips")) {
        for (const auto& id : splitCommas(p.get("clips"), EmptyFields::Skip)) {
            const auto it = std::find(corpus.clipIds.begin(), corpus.clipIds.end(), id);
            if (it == corpus.clipIds.end())
                throw InvalidArgument(withPath(path, "clip '" + id + "' is not one of the model's " +
                                                         std::to_string(corpus.clipIds.size()) + " training clips (the first is '" +
                                                         (corpus.clipIds.empty() ? std::string() : corpus.clipIds[0]) + "')."));
            chosen.push_back(static_cast<int>(it - corpus.clipIds.begin()));
        }
        if (chosen.empty()) throw UsageError("--clips needs at least one clip id");
    }
    prepareReportDir(dir);

    std::ostringstream csv;
    nlohmann::json report = {{"format", "hierface-analyse"}, {"version", 1},   {"model", path},
                             {"clips", corpus.clipIds.size()}, {"frames", corpus.framesUsed}, {"fps", fps},
                             {"blink_sd", blinkSd}, {"nodes", nlohmann::json::array()}};
    csv << "node,clip,start_frame,min_frame,end_frame,onset_frames,offset_frames,depth_sd,complete\n";

    for (const auto* n : nodes) {
        const int k = std::min(modes, n->appearance.modes());
        const io::FloatTable& P = n->trainingParams();
        if (k < 1 || P.rows() == 0) {
            std::printf("node %s: no appearance parameters, skipped\n", n->name.c_str());
            continue;
        }
        if (P.cols() != n->appearance.modes())
            throw FormatError(withPath(path, "node " + n->name + "'s training parameters have " + std::to_string(P.cols()) +
                                                 " columns for " + std::to_string(n->appearance.modes()) + " modes."));
        const std::vector<ClipRows> clips = groupByClip(corpus, P.rows());
        const Eigen::VectorXd sd = n->appearance.standardDeviations();
        std::vector<std::vector<double>> z(static_cast<size_t>(k), std::vector<double>(static_cast<size_t>(P.rows())));
        for (int j = 0; j < k; ++j)
            for (Eigen::Index r = 0; r < P.rows(); ++r)
                z[static_cast<size_t>(j)][static_cast<size_t>(r)] = sd(j) > 0 ? P(r, j) / sd(j) : 0.0;

        std::vector<int> shown = chosen;
        if (shown.empty())
            for (int c = 0; c < static_cast<int>(clips.size()) && c < 4; ++c) shown.push_back(c);
        nlohmann::json node = {{"name", n->name}, {"modes", nlohmann::json::array()}, {"clips", nlohmann::json::array()}};
        for (int j = 0; j < k; ++j) {
            std::string label = "mode " + std::to_string(j);
            for (const auto& mm : n->meanings)
                if (mm.mode == j) label += std::string(" (") + model::featureName(mm.feature) + (mm.sign > 0 ? " +)" : " -)");
            node["modes"].push_back(label);
        }
        for (const int c : shown) {
            const ClipRows& cr = clips[static_cast<size_t>(c)];
            nlohmann::json values = nlohmann::json::array();
            for (int j = 0; j < k; ++j) values.push_back(clipValues(cr, z[static_cast<size_t>(j)]));
            node["clips"].push_back({{"id", corpus.clipIds[static_cast<size_t>(c)]}, {"t_s", jsonSeries(clipTimes(cr, fps))},
                                     {"c_sd", values}});
        }
        std::printf("node %s: modes 0-%d over %zu clips -> %s/%s-modes.png\n", n->name.c_str(), k - 1, shown.size(), dir.c_str(),
                    n->name.c_str());

        const model::ModeMeaning* eye = eyeOpenMeaning(*n);
        if (!eye) {
            report["nodes"].push_back(std::move(node));
            continue;
        }

        // The eye-open trajectory, in s.d., rising as the eye opens.
        const int em = eye->mode;
        std::vector<double> e(static_cast<size_t>(P.rows()));
        for (Eigen::Index r = 0; r < P.rows(); ++r) e[static_cast<size_t>(r)] = sd(em) > 0 ? eye->sign * P(r, em) / sd(em) : 0.0;
        const double threshold = eval::blinkThreshold(e, blinkSd);
        std::vector<eval::Blink> blinks;
        std::vector<int> blinkClip, perClip(clips.size(), 0);
        for (const auto& cr : clips) findClipBlinks(cr, e, threshold, blinks, blinkClip);
        for (size_t i = 0; i < blinks.size(); ++i) {
            const eval::Blink& b = blinks[i];
            ++perClip[static_cast<size_t>(blinkClip[i])];
            char line[200];
            std::snprintf(line, sizeof line, "%s,%s,%d,%d,%d,%d,%d,%.3f,%d\n", n->name.c_str(),
                          corpus.clipIds[static_cast<size_t>(blinkClip[i])].c_str(), b.start, b.minimum, b.end,
                          b.minimum - b.start, b.end - b.minimum, b.depth, b.complete ? 1 : 0);
            csv << line;
        }
        const eval::BlinkStats st = eval::summariseBlinks(blinks);
        double seconds = 0;
        for (const auto& cr : clips) seconds += cr.frame.size() / fps;
        char stats[400];
        std::snprintf(stats, sizeof stats,
                      "blinks %s (eye-open = %+d * c[%d], r = %.2f): %d detected (%d complete) in %zu clips, %.1f per minute; "
                      "onset median %.1f frames (mean %.2f), offset median %.1f frames (mean %.2f) at %.4g fps",
                      n->name.c_str(), eye->sign, em, eye->correlation, st.detected, st.complete, clips.size(),
                      seconds > 0 ? 60.0 * st.detected / seconds : 0.0, st.onsetMedian, st.onsetMean, st.offsetMedian, st.offsetMean, fps);
        std::printf("%s\n", stats);

        std::vector<int> blinkShown = chosen;
        if (blinkShown.empty()) {
            std::vector<int> order(clips.size());
            for (size_t c = 0; c < order.size(); ++c) order[c] = static_cast<int>(c);
            std::stable_sort(order.begin(), order.end(),
                             [&](int a, int b) { return perClip[static_cast<size_t>(a)] > perClip[static_cast<size_t>(b)]; });
            for (size_t c = 0; c < order.size() && c < 4; ++c) blinkShown.push_back(order[c]);
        }
        nlohmann::json shownBlinks = nlohmann::json::array();
        for (const int c : blinkShown) {
            const ClipRows& cr = clips[static_cast<size_t>(c)];
            const auto valueAt = [&](int frame) {
                const auto it = std::lower_bound(cr.frame.begin(), cr.frame.end(), frame);
                return e[static_cast<size_t>(cr.row[static_cast<size_t>(it - cr.frame.begin())])];
            };
            nlohmann::json marks = nlohmann::json::array();  // [start, closed, end] times (s) and values
            for (size_t i = 0; i < blinks.size(); ++i) {
                if (blinkClip[i] != c) continue;
                const eval::Blink& b = blinks[i];
                marks.push_back(jsonSeries({b.start / fps, valueAt(b.start), b.minimum / fps, valueAt(b.minimum), b.end / fps,
                                            valueAt(b.end)}));
            }
            shownBlinks.push_back({{"id", corpus.clipIds[static_cast<size_t>(c)]}, {"t_s", jsonSeries(clipTimes(cr, fps))},
                                   {"eye_open_sd", clipValues(cr, e)}, {"blinks", marks}});  // every blink of the clip
        }
        node["blinks"] = {{"mode", em},
                          {"sign", eye->sign},
                          {"r", eye->correlation},
                          {"threshold_sd", threshold},
                          {"detected", st.detected},
                          {"complete", st.complete},
                          {"per_minute", jsonNumber(seconds > 0 ? 60.0 * st.detected / seconds : 0.0)},
                          {"onset_median", jsonNumber(st.onsetMedian)},
                          {"onset_mean", jsonNumber(st.onsetMean)},
                          {"offset_median", jsonNumber(st.offsetMedian)},
                          {"offset_mean", jsonNumber(st.offsetMean)},
                          {"clips", shownBlinks}};
        report["nodes"].push_back(std::move(node));
        std::printf("node %s: blink plot over %zu clips -> %s/%s-blinks.png\n", n->name.c_str(), blinkShown.size(), dir.c_str(),
                    n->name.c_str());
    }
    writeTextAtomically(dir + "/blinks.csv", csv.str());
    writeTextAtomically(dir + "/analyse.json", report.dump() + "\n");
    makeReport("analyse", dir);
    std::printf("wrote %s/index.html\n", dir.c_str());
    return 0;
}

}  // namespace hf::cli
