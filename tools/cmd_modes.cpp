// `hierface modes MODEL -o DIR`: pictures of what each node's appearance
// modes do (thesis Figures 4.13-4.21). One PNG per node, one row per mode,
// one column per step of s.d.; every cell is the node's colour rendering at
// c = s·σ_k·e_k warped onto its synthesised shape, so shape and texture
// changes both show. DIR/index.html lists the nodes with their modes.
#include "report_options.hpp"
#include "commands.hpp"
#include "model_input.hpp"
#include "plot.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/core/text.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace hf::cli {

namespace {

constexpr int kGap = 2;  // white pixels between cells
const cv::Scalar kCanvasGrey(128, 128, 128);

std::vector<double> parseSteps(const std::string& text)
{
    std::vector<double> steps;
    for (const std::string& item : splitCommas(text)) {
        char* end = nullptr;
        const double v = std::strtod(item.c_str(), &end);
        if (item.empty() || *end != '\0' || !std::isfinite(v))
            throw UsageError("--steps needs comma-separated numbers of s.d., not '" + text + "'");
        steps.push_back(v);
    }
    if (steps.empty() || steps.size() > 21) throw UsageError("--steps needs between 1 and 21 values, not '" + text + "'");
    return steps;
}

std::string stepText(double s)
{
    if (s == 0) return "mean";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%+g sd", s);
    return buf;
}

// "eye-open (+)", or several joined with ", " when one mode drives more
// than one feature (the root node of model 2); "" when none.
std::string meaningText(const model::NodeModel& n, int mode)
{
    std::string s;
    for (const auto& m : n.meanings)
        if (m.mode == mode) s += (s.empty() ? "" : ", ") + std::string(model::featureName(m.feature)) + (m.sign > 0 ? " (+)" : " (-)");
    return s;
}

std::string modeLabel(const model::NodeModel& n, int mode)
{
    const std::string m = meaningText(n, mode);
    return "mode " + std::to_string(mode) + (m.empty() ? "" : ": " + m);
}

double varianceShare(const model::NodeModel& n, int mode)
{
    const auto& pca = n.appearance.combined();
    return pca.totalVariance() > 0 ? pca.eigenvalues()(mode) / pca.totalVariance() : 0.0;
}

std::string shareText(const model::NodeModel& n, int mode)
{
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.1f %% of variance", 100.0 * varianceShare(n, mode));
    return buf;
}

struct Grid {
    cv::Mat image;
    int modes = 0, steps = 0;
    cv::Size cell;          // one upscaled canvas
    cv::Point origin;       // top-left of cell (0, 0)
};

// Text of `scale` shrunk until it fits `width` pixels (never below 0.3).
double fitScale(const std::string& s, int width, double scale)
{
    int base = 0;
    while (scale > 0.3 && cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base).width > width) scale -= 0.05;
    return scale;
}

Grid modeGrid(const model::NodeModel& n, int modes, const std::vector<double>& steps, int upscale)
{
    const Eigen::VectorXd sd = n.appearance.standardDeviations();
    const int cols = static_cast<int>(steps.size());
    std::vector<cv::Mat> patches(static_cast<size_t>(modes * cols));
    std::vector<shape::Shape2d> shapes(patches.size());
    Eigen::VectorXd c = Eigen::VectorXd::Zero(n.appearance.modes());
    for (int k = 0; k < modes; ++k) {
        for (int j = 0; j < cols; ++j) {
            c.setZero();
            c(k) = steps[static_cast<size_t>(j)] * sd(k);
            const size_t idx = static_cast<size_t>(k * cols + j);
            patches[idx] = n.renderShapeFree(c, &shapes[idx]);
        }
    }
    // One canvas for every cell, large enough for the frame and for every
    // synthesised shape, with an integer offset so the mean cell reproduces
    // the shape-free patch pixel for pixel.
    double x0 = 0, y0 = 0, x1 = n.frameSize.width - 1, y1 = n.frameSize.height - 1;
    for (const auto& s : shapes) {
        x0 = std::min(x0, s.col(0).minCoeff());
        y0 = std::min(y0, s.col(1).minCoeff());
        x1 = std::max(x1, s.col(0).maxCoeff());
        y1 = std::max(y1, s.col(1).maxCoeff());
    }
    const int margin = std::max(3, static_cast<int>(0.06 * std::max(n.frameSize.width, n.frameSize.height)));
    const int ox = margin - static_cast<int>(std::floor(x0)), oy = margin - static_cast<int>(std::floor(y0));
    const cv::Size canvas(static_cast<int>(std::ceil(x1)) + ox + margin + 1, static_cast<int>(std::ceil(y1)) + oy + margin + 1);

    Grid g;
    g.modes = modes;
    g.steps = cols;
    g.cell = cv::Size(canvas.width * upscale, canvas.height * upscale);
    int base = 0;
    int labelW = cv::getTextSize(n.name, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base).width;
    for (int k = 0; k < modes; ++k) {
        labelW = std::max(labelW, cv::getTextSize(modeLabel(n, k), cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base).width);
        labelW = std::max(labelW, cv::getTextSize(shareText(n, k), cv::FONT_HERSHEY_SIMPLEX, 0.38, 1, &base).width);
    }
    g.origin = cv::Point(labelW + 16, 30);
    const cv::Size total(g.origin.x + cols * (g.cell.width + kGap), g.origin.y + modes * (g.cell.height + kGap));
    g.image = cv::Mat(total, CV_8UC3, cv::Scalar::all(255));

    const cv::Scalar ink(30, 30, 30);
    cv::putText(g.image, n.name, {6, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, ink, 1, cv::LINE_AA);
    for (int j = 0; j < cols; ++j) {
        const std::string s = stepText(steps[static_cast<size_t>(j)]);
        const double sc = fitScale(s, g.cell.width - 2, 0.45);
        const cv::Size ts = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, sc, 1, &base);
        const int x = g.origin.x + j * (g.cell.width + kGap) + (g.cell.width - ts.width) / 2;
        cv::putText(g.image, s, {x, 20}, cv::FONT_HERSHEY_SIMPLEX, sc, ink, 1, cv::LINE_AA);
    }
    cv::Mat cell(canvas, CV_8UC3), big;
    for (int k = 0; k < modes; ++k) {
        const int y = g.origin.y + k * (g.cell.height + kGap);
        const std::string share = shareText(n, k);
        const int mid = y + g.cell.height / 2;
        const bool twoLines = g.cell.height >= 34;
        cv::putText(g.image, modeLabel(n, k), {6, twoLines ? mid - 3 : mid + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, ink, 1, cv::LINE_AA);
        if (twoLines)
            cv::putText(g.image, share, {6, mid + 13}, cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar::all(90), 1, cv::LINE_AA);
        for (int j = 0; j < cols; ++j) {
            const size_t idx = static_cast<size_t>(k * cols + j);
            shape::Shape2d target = shapes[idx];
            target.col(0).array() += ox;
            target.col(1).array() += oy;
            cell.setTo(kCanvasGrey);
            n.warp->render(patches[idx], target, cell);
            // Nearest-neighbour keeps every model pixel a crisp block.
            cv::resize(cell, big, g.cell, 0, 0, cv::INTER_NEAREST);
            big.copyTo(g.image(cv::Rect(g.origin.x + j * (g.cell.width + kGap), y, g.cell.width, g.cell.height)));
        }
    }
    return g;
}

std::string htmlNode(const model::SpeakerModel& m, const model::NodeModel& n, int modes, const std::string& png)
{
    using plot::htmlEscape;
    const auto& a = n.appearance;
    const Eigen::VectorXd sd = a.standardDeviations();
    std::ostringstream h;
    h << "<h2 id=\"" << htmlEscape(n.name) << "\">" << htmlEscape(n.name) << "</h2>\n<p>";
    if (n.parent >= 0) h << "child of " << htmlEscape(m.nodes[static_cast<size_t>(n.parent)].name) << "; ";
    else h << "root; ";
    h << n.points.size() << " points, " << n.pixels() << " texture pixels in a " << n.frameSize.width << "&times;"
      << n.frameSize.height << " frame" << (n.animated ? "" : ", animated through its children") << ".<br>\n";
    char buf[160];
    std::snprintf(buf, sizeof buf, "appearance: %d modes (%d shape + %d grey parameters), %.1f %% of the variance kept",
                  a.modes(), a.shapeModes(), a.greyModes(), 100.0 * a.combined().keptEnergy());
    h << buf << ".</p>\n<table>\n<tr><th>mode</th><th>s.d.</th><th>variance</th><th>cumulative</th><th>meaning</th></tr>\n";
    double cum = 0;
    for (int k = 0; k < modes; ++k) {
        const double share = varianceShare(n, k);
        cum += share;
        std::string meaning;
        for (const auto& mm : n.meanings) {
            if (mm.mode != k) continue;
            std::snprintf(buf, sizeof buf, "%s, sign %+d (r = %.2f)", model::featureName(mm.feature), mm.sign, mm.correlation);
            meaning += (meaning.empty() ? "" : "; ") + htmlEscape(buf);
        }
        if (meaning.empty()) meaning = "&ndash;";
        std::snprintf(buf, sizeof buf, "<tr><td>%d</td><td>%.4g</td><td>%.1f %%</td><td>%.1f %%</td><td>", k, sd(k), 100 * share,
                      100 * cum);
        h << buf << meaning << "</td></tr>\n";
    }
    h << "</table>\n";
    for (const auto& mm : n.meanings) {
        if (mm.mode < modes) continue;
        std::snprintf(buf, sizeof buf, "%s = mode %d, sign %+d (r = %.2f), beyond the modes shown", model::featureName(mm.feature),
                      mm.mode, mm.sign, mm.correlation);
        h << "<p>" << htmlEscape(buf) << "</p>\n";
    }
    h << "<p><img src=\"" << htmlEscape(png) << "\" alt=\"modes of " << htmlEscape(n.name) << "\"></p>\n";
    return h.str();
}

}  // namespace

int runModes(int argc, char** argv)
{
    ModesOptions o;
    Parser parser("modes", "MODEL -o DIR [--node N] [--modes K] [--steps S,S,...] [--scale F]",
                  "Writes one PNG per node showing its first K appearance modes at the given multiples of their\n"
                  "standard deviation (one row per mode, one column per step; each cell is the node's colour\n"
                  "rendering warped to its synthesised shape on grey), and DIR/index.html listing the nodes with\n"
                  "their modes, variances and meanings. Modes are numbered from 0, as c[k] and `hierface inspect`.");
    if (!parser.parse(argc, argv, o)) return 0;
    const ParsedArgs p(parser.app, {o.model});
    const std::string &path = o.model, &dir = o.out;
    const int modes = o.modes, scale = o.scale;
    const std::vector<double> steps = parseSteps(p.get("steps"));

    const auto model = loadAppearanceModel(path);
    const model::SpeakerModel& m = *model;
    const std::vector<const model::NodeModel*> nodes = selectNodes(m, p.has("node") ? p.get("node") : "", path);
    plot::prepareOutputDir(dir);

    std::ostringstream html;
    html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>modes of " << plot::htmlEscape(path)
         << "</title>\n<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
            "td,th{border:1px solid #ccc;padding:2px 8px;text-align:right}img{image-rendering:pixelated}</style>"
            "</head><body>\n<h1>Appearance modes</h1>\n<p>model <code>"
         << plot::htmlEscape(path) << "</code>: layout " << plot::htmlEscape(m.layout.source) << ", " << m.corpus.clipIds.size()
         << " training clips, " << m.corpus.framesUsed << " frames at " << m.corpus.fps << " fps.<br>\nEach row is one mode c[k], each "
         << "column c[k] = s &middot; s.d.; cells are warped to the synthesised shape, on grey, upscaled &times;" << scale
         << ". A meaning's sign (+) means increasing c[k] increases the feature.</p>\n<ul>\n";
    for (const auto* n : nodes) html << "<li><a href=\"#" << plot::htmlEscape(n->name) << "\">" << plot::htmlEscape(n->name) << "</a></li>\n";
    html << "</ul>\n";

    for (const auto* n : nodes) {
        const int k = std::min(modes, n->appearance.modes());
        if (k < 1) {
            std::printf("node %s: no appearance modes, skipped\n", n->name.c_str());
            html << "<h2 id=\"" << plot::htmlEscape(n->name) << "\">" << plot::htmlEscape(n->name) << "</h2><p>no appearance modes.</p>\n";
            continue;
        }
        const Grid g = modeGrid(*n, k, steps, scale);
        const std::string png = n->name + ".png";
        plot::writePng(dir + "/" + png, g.image);
        std::printf("node %s: %d modes x %zu steps, cells %dx%d px from (%d,%d), pitch %dx%d -> %s/%s\n", n->name.c_str(), k,
                    steps.size(), g.cell.width, g.cell.height, g.origin.x, g.origin.y, g.cell.width + kGap, g.cell.height + kGap,
                    dir.c_str(), png.c_str());
        html << htmlNode(m, *n, k, png);
    }
    html << "</body></html>\n";
    writeTextAtomically(dir + "/index.html", html.str());
    std::printf("wrote %s/index.html\n", dir.c_str());
    return 0;
}

}  // namespace hf::cli
