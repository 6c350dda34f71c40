// `hierface analyse MODEL -o DIR`: how the appearance parameters move over
// the training clips. Per node, the first K modes of c against time for a
// few clips; for nodes whose eye-open meaning is known, the eye-open mode's
// trajectory with the blinks found in it, and blink onset/offset durations
// over all training clips (thesis §10.1: onset ≈ 3, offset ≈ 7 frames at
// 25 fps). DIR/index.html links the plots.
#include "report_options.hpp"
#include "commands.hpp"
#include "model_input.hpp"
#include "plot.hpp"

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

// Time axis and values of one clip, NaN where frames are missing so the
// plot does not bridge gaps.
void clipSeries(const ClipRows& cr, const std::vector<double>& v, double fps, std::vector<double>& x, std::vector<double>& y)
{
    x.clear();
    y.clear();
    for (size_t k = 0; k < cr.frame.size(); ++k) {
        if (k > 0 && cr.frame[k] != cr.frame[k - 1] + 1) {
            x.push_back((cr.frame[k - 1] + 1) / fps);
            y.push_back(kNaN);
        }
        x.push_back(cr.frame[k] / fps);
        y.push_back(v[static_cast<size_t>(cr.row[k])]);
    }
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

const cv::Size kPanel(960, 210);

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
    plot::prepareOutputDir(dir);

    std::ostringstream html, csv;
    html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>analysis of " << plot::htmlEscape(path)
         << "</title>\n<style>body{font-family:sans-serif;margin:2em}</style></head><body>\n<h1>Appearance parameters over "
            "the training clips</h1>\n<p>model <code>"
         << plot::htmlEscape(path) << "</code>: " << corpus.clipIds.size() << " training clips, " << corpus.framesUsed
         << " frames at " << fps << " fps. Parameters are in units of their standard deviation; modes numbered from 0 as c[k].</p>\n";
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
        std::vector<cv::Mat> panels;
        std::vector<double> x, y;
        for (const int c : shown) {
            plot::Axes ax;
            ax.title = n->name + ": c[0.." + std::to_string(k - 1) + "], clip " + corpus.clipIds[static_cast<size_t>(c)];
            ax.xLabel = "time (s)";
            ax.yLabel = "c / s.d.";
            for (int j = 0; j < k; ++j) {
                clipSeries(clips[static_cast<size_t>(c)], z[static_cast<size_t>(j)], fps, x, y);
                plot::Line l;
                l.label = "mode " + std::to_string(j);
                for (const auto& mm : n->meanings)
                    if (mm.mode == j) l.label += std::string(" (") + model::featureName(mm.feature) + (mm.sign > 0 ? " +)" : " -)");
                l.x = x;
                l.y = y;
                l.colour = plot::paletteColour(j);
                l.thickness = 2;
                ax.lines.push_back(std::move(l));
            }
            panels.push_back(plot::draw(ax, kPanel));
        }
        const std::string trajPng = n->name + "-modes.png";
        plot::writePng(dir + "/" + trajPng, plot::stack(panels));
        std::printf("node %s: modes 0-%d over %zu clips -> %s/%s\n", n->name.c_str(), k - 1, shown.size(), dir.c_str(), trajPng.c_str());
        html << "<h2>" << plot::htmlEscape(n->name) << "</h2>\n<p><img src=\"" << plot::htmlEscape(trajPng) << "\" alt=\"modes of "
             << plot::htmlEscape(n->name) << "\"></p>\n";

        const model::ModeMeaning* eye = eyeOpenMeaning(*n);
        if (!eye) continue;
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
        panels.clear();
        for (const int c : blinkShown) {
            plot::Axes ax;
            ax.title = n->name + ": eye-open (" + (eye->sign > 0 ? "+" : "-") + "c[" + std::to_string(em) + "]), clip " +
                       corpus.clipIds[static_cast<size_t>(c)] + ", " + std::to_string(perClip[static_cast<size_t>(c)]) + " blinks";
            ax.xLabel = "time (s)";
            ax.yLabel = "eye-open / s.d.";
            clipSeries(clips[static_cast<size_t>(c)], e, fps, x, y);
            plot::Line l;
            l.label = "eye-open";
            l.x = x;
            l.y = y;
            l.colour = plot::paletteColour(0);
            l.thickness = 2;
            ax.lines.push_back(std::move(l));
            char thr[40];
            std::snprintf(thr, sizeof thr, "mean - %g s.d.", blinkSd);
            ax.hlines.push_back({thr, threshold, cv::Scalar(60, 60, 200)});
            plot::Markers on{"blink start", {}, {}, plot::paletteColour(2), plot::MarkerShape::InvertedTriangle, 5};
            plot::Markers low{"closed", {}, {}, plot::paletteColour(3), plot::MarkerShape::Circle, 4};
            plot::Markers off{"blink end", {}, {}, plot::paletteColour(1), plot::MarkerShape::Triangle, 5};
            const ClipRows& cr = clips[static_cast<size_t>(c)];
            const auto valueAt = [&](int frame) {
                const auto it = std::lower_bound(cr.frame.begin(), cr.frame.end(), frame);
                return e[static_cast<size_t>(cr.row[static_cast<size_t>(it - cr.frame.begin())])];
            };
            for (size_t i = 0; i < blinks.size(); ++i) {
                if (blinkClip[i] != c) continue;
                const eval::Blink& b = blinks[i];
                on.x.push_back(b.start / fps), on.y.push_back(valueAt(b.start));
                low.x.push_back(b.minimum / fps), low.y.push_back(valueAt(b.minimum));
                off.x.push_back(b.end / fps), off.y.push_back(valueAt(b.end));
            }
            ax.markers = {on, low, off};
            panels.push_back(plot::draw(ax, kPanel));
        }
        const std::string blinkPng = n->name + "-blinks.png";
        plot::writePng(dir + "/" + blinkPng, plot::stack(panels));
        std::printf("node %s: blink plot over %zu clips -> %s/%s\n", n->name.c_str(), blinkShown.size(), dir.c_str(), blinkPng.c_str());
        html << "<h3>" << plot::htmlEscape(n->name) << " blinks</h3>\n<p>" << plot::htmlEscape(stats)
             << ". A blink is a dip below mean &minus; " << blinkSd << " s.d.; it starts and ends where the trajectory is back at the clip's "
                "median (open) level; onset = start to closed, offset = closed to end.</p>\n<p><img src=\""
             << plot::htmlEscape(blinkPng) << "\" alt=\"blinks of " << plot::htmlEscape(n->name) << "\"></p>\n";
    }
    html << "<p><a href=\"blinks.csv\">blinks.csv</a>: every blink found.</p>\n</body></html>\n";
    writeTextAtomically(dir + "/blinks.csv", csv.str());
    writeTextAtomically(dir + "/index.html", html.str());
    std::printf("wrote %s/index.html\n", dir.c_str());
    return 0;
}

}  // namespace hf::cli
