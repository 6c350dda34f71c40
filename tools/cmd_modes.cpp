// `hierface modes MODEL -o DIR`: pictures of what each node's appearance
// modes do (thesis Figures 4.13-4.21). One PNG per node, one row per mode,
// one column per step of s.d.; every cell is the node's colour rendering at
// c = s·σ_k·e_k warped onto its synthesised shape, so shape and texture
// changes both show. DIR/modes.json lists the nodes with their modes, from
// which reports/modes.py writes DIR/index.html.
#include "report_options.hpp"
#include "commands.hpp"
#include "model_input.hpp"
#include "report_runner.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/core/text.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/png/png_writer.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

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

// A node's entry of modes.json: what it is, its modes with their variance
// and meanings, and its grid picture.
nlohmann::json nodeJson(const model::SpeakerModel& m, const model::NodeModel& n, int modes, const std::string& png)
{
    const auto& a = n.appearance;
    const Eigen::VectorXd sd = a.standardDeviations();
    nlohmann::json j = {{"name", n.name},
                        {"parent", n.parent >= 0 ? nlohmann::json(m.nodes[static_cast<size_t>(n.parent)].name) : nlohmann::json()},
                        {"points", n.points.size()},
                        {"pixels", n.pixels()},
                        {"frame", {n.frameSize.width, n.frameSize.height}},
                        {"animated", n.animated},
                        {"modes", a.modes()},
                        {"shape_modes", a.shapeModes()},
                        {"grey_modes", a.greyModes()},
                        {"kept_energy", a.combined().keptEnergy()},
                        {"png", png},
                        {"shown", nlohmann::json::array()},
                        {"meanings", nlohmann::json::array()}};
    for (int k = 0; k < modes; ++k) j["shown"].push_back({{"mode", k}, {"sd", sd(k)}, {"variance_share", varianceShare(n, k)}});
    for (const auto& mm : n.meanings)
        j["meanings"].push_back(
            {{"feature", model::featureName(mm.feature)}, {"mode", mm.mode}, {"sign", mm.sign}, {"r", mm.correlation}});
    return j;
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
    prepareReportDir(dir);

    nlohmann::json report = {{"format", "hierface-modes"}, {"version", 1},
                             {"model", path}, {"layout", m.layout.source},
                             {"clips", m.corpus.clipIds.size()}, {"frames", m.corpus.framesUsed},
                             {"fps", m.corpus.fps}, {"steps", steps},
                             {"scale", scale}, {"nodes", nlohmann::json::array()}};

    for (const auto* n : nodes) {
        const int k = std::min(modes, n->appearance.modes());
        if (k < 1) {
            std::printf("node %s: no appearance modes, skipped\n", n->name.c_str());
            report["nodes"].push_back(nodeJson(m, *n, 0, ""));
            continue;
        }
        const Grid g = modeGrid(*n, k, steps, scale);
        const std::string png = n->name + ".png";
        png::writePng(dir + "/" + png, g.image);
        std::printf("node %s: %d modes x %zu steps, cells %dx%d px from (%d,%d), pitch %dx%d -> %s/%s\n", n->name.c_str(), k,
                    steps.size(), g.cell.width, g.cell.height, g.origin.x, g.origin.y, g.cell.width + kGap, g.cell.height + kGap,
                    dir.c_str(), png.c_str());
        report["nodes"].push_back(nodeJson(m, *n, k, png));
    }
    writeTextAtomically(dir + "/modes.json", report.dump(1) + "\n");
    makeReport("modes", dir);
    std::printf("wrote %s/index.html\n", dir.c_str());
    return 0;
}

}  // namespace hf::cli
