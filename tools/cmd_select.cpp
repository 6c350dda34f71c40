// hierface select MODEL -o DIR: the thesis's model selection for the
// speech-driven part (hierface/speech2face/model_selection.hpp) on a built model's own training
// frames — NLL over states / clusters and retained appearance energy,
// restarts per fit, scored on sentences held out of the fit — written as
// select.csv, select.md and select.json (what was held out, the chosen k),
// from which reports/select.py draws select.png and writes index.html.
#include "report_options.hpp"
#include "commands.hpp"
#include "model_input.hpp"
#include "report_runner.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/core/text.hpp"
#include "hierface/speech2face/model_selection.hpp"
#include "hierface/speech2face/synth_model.hpp"

#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

namespace hf::cli {

namespace {

using speech2face::SelectionChoice;
using speech2face::SelectionRow;

template <typename T>
std::vector<T> parseList(const ArgParser& p, const std::string& name, T lo, T hi)
{
    std::vector<T> out;
    for (const auto& field : splitCommas(p.get(name), EmptyFields::Skip)) {
        std::istringstream in(field);
        T v{};
        if (!(in >> v) || !in.eof() || !(v >= lo && v <= hi))
            throw UsageError("--" + name + " takes a comma-separated list of numbers in " + std::to_string(lo) + ".." +
                             std::to_string(hi) + ", not '" + field + "'");
        out.push_back(v);
    }
    if (out.empty()) throw UsageError("--" + name + " is empty");
    return out;
}

std::string format(const char* fmt, double v)
{
    char b[64];
    std::snprintf(b, sizeof b, fmt, v);
    return b;
}

std::string csvOf(const std::vector<SelectionRow>& rows)
{
    std::string s = "model,energy,dims,k,restarts,train_nll,worst_restart_train_nll,heldout_nll,seconds\n";
    for (const auto& r : rows)
        s += r.model + "," + format("%.4g", r.energy) + "," + std::to_string(r.dims) + "," + std::to_string(r.k) + "," +
             std::to_string(r.restarts) + "," + format("%.6f", r.trainNll) + "," + format("%.6f", r.worstTrainNll) +
             "," + format("%.6f", r.heldOutNll) + "," + format("%.2f", r.seconds) + "\n";
    return s;
}

std::string markdownOf(const std::vector<SelectionRow>& rows, const std::vector<SelectionChoice>& choices,
                       const std::string& header)
{
    std::string s = "# Model selection\n\n" + header + "\n\n";
    s += "| model | energy | dims | k | train NLL/frame | worst restart | held-out NLL/frame | s |\n";
    s += "|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : rows)
        s += "| " + r.model + " | " + format("%.2f", r.energy) + " | " + std::to_string(r.dims) + " | " +
             std::to_string(r.k) + " | " + format("%.4f", r.trainNll) + " | " + format("%.4f", r.worstTrainNll) + " | " +
             format("%.4f", r.heldOutNll) + " | " + format("%.1f", r.seconds) + " |\n";
    s += "\n| model | energy | best k (held-out) | its NLL/frame | plateau k (95 % of the fall) |\n|---|---|---|---|---|\n";
    for (const auto& c : choices)
        s += "| " + c.model + " | " + format("%.2f", c.energy) + " | " + std::to_string(c.bestK) + " | " +
             format("%.4f", c.bestNll) + " | " + std::to_string(c.plateauK) + " |\n";
    s += "\nNLL values of different energies have different dimensions (the truncated c): compare k within one\n"
         "energy; the HMM's NLL is of whole sequences (with the chain), the GMM's of independent frames.\n";
    return s;
}

// What select.csv does not hold: the run's settings and the chosen k.
nlohmann::json jsonOf(const std::vector<SelectionChoice>& choices, const std::string& header)
{
    nlohmann::json j = {{"format", "hierface-select"}, {"version", 1}, {"header", header}, {"choices", nlohmann::json::array()}};
    for (const auto& c : choices)
        j["choices"].push_back({{"model", c.model}, {"energy", c.energy}, {"best_k", c.bestK}, {"best_nll", c.bestNll},
                                {"plateau_k", c.plateauK}});
    return j;
}

}  // namespace

int runSelect(int argc, char** argv)
{
    SelectOptions o;
    Parser parser("select", "MODEL -o DIR [--states LIST] [--energies LIST] [options]",
                  "The thesis's model selection for the speech-driven part: fits the HMCM's HMM and the SAM's GMM\n"
                  "on the model's own training frames (its speech-driven nodes' c at 50 Hz, truncated to each\n"
                  "retained energy) for every k, with restarts, and reports the negative log-likelihood per frame\n"
                  "of the best restart on the fit sentences and on held-out ones: every Nth of the model's training\n"
                  "clips (--holdout-every N, in the model's clip order) is left out of the fits and only scored,\n"
                  "so the held-out figure is sentence-disjoint. Needs no audio. Writes DIR/select.csv, select.md\n"
                  "(with the best and plateau k per energy) and select.png. Progress: one line per restart and fit.");
    if (!parser.parse(argc, argv, o)) return 0;
    const ParsedArgs p(parser.app, {o.model});
    speech2face::SelectionGrid grid = o.grid;
    grid.ks = parseList<int>(p, "states", 1, 100000);
    grid.energies = parseList<double>(p, "energies", 1e-6, 1.0);
    const auto models = splitCommas(o.models, EmptyFields::Skip);
    grid.hmm = std::find(models.begin(), models.end(), "hmm") != models.end();
    grid.gmm = std::find(models.begin(), models.end(), "gmm") != models.end();
    for (const auto& m : models)
        if (m != "hmm" && m != "gmm") throw UsageError("--models takes hmm, gmm or both, not '" + m + "'");
    if (!grid.hmm && !grid.gmm) throw UsageError("--models is empty");
    const int every = o.holdoutEvery;

    const std::string path = p.args().front(), dir = p.get("out");
    const auto model = loadAppearanceModel(path);
    const std::vector<int> nodes = speech2face::speechDrivenNodes(*model);
    const speech2face::SelectionData data = speech2face::selectionDataOf(*model, nodes, every);
    if (data.heldOut.empty())
        throw DataError("The model has " + std::to_string(model->corpus.clipIds.size()) +
                        " training clips: too few to hold out one in " + std::to_string(every) +
                        " (lower --holdout-every).");
    prepareReportDir(dir);
    std::string names;
    for (int j : nodes) names += (names.empty() ? "" : "+") + model->nodes[static_cast<size_t>(j)].name;
    std::printf("select: %s, nodes %s: %zu fit sentences, %zu held out (positions N, 2N, ... of its training list, N = %d)\n",
                path.c_str(), names.c_str(), data.fit.size(), data.heldOut.size(), every);
    std::fflush(stdout);

    const auto printLine = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    const auto rows = speech2face::runSelection(data, grid, printLine);
    const auto choices = speech2face::chooseFromSelection(rows);
    std::string held;
    for (const auto& id : data.heldOutIds) held += (held.empty() ? "" : " ") + id;
    const std::string header = "Model " + path + ", nodes " + names + "; " + std::to_string(data.fit.size()) +
                               " fit sentences, " + std::to_string(data.heldOut.size()) +
                               " held out (the clips at positions N, 2N, ... of the model's training list, N = " +
                               std::to_string(every) + ": " + held + "); " +
                               std::to_string(grid.restarts) + " restarts of at most " +
                               std::to_string(grid.iterations) + " iterations per fit.";
    writeTextAtomically(dir + "/select.csv", csvOf(rows));
    writeTextAtomically(dir + "/select.md", markdownOf(rows, choices, header));
    writeTextAtomically(dir + "/select.json", jsonOf(choices, header).dump(1) + "\n");
    for (const auto& c : choices)
        std::printf("select: %s energy %.2f: best held-out k %d (NLL/frame %.4f), plateau k %d\n", c.model.c_str(),
                    c.energy, c.bestK, c.bestNll, c.plateauK);
    std::fflush(stdout);  // before the report's own messages
    makeReport("select", dir);
    std::printf("select: %zu fits -> %s/index.html, select.md, select.csv, select.png\n", rows.size(), dir.c_str());
    return 0;
}

}  // namespace hf::cli
