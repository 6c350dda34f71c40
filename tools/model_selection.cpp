#include "model_selection.hpp"

#include "hierface/core/error.hpp"
#include "hierface/speech2face/training_set.hpp"
#include "hierface/stats/gmm.hpp"
#include "hierface/stats/hmm.hpp"
#include "hierface/speech2face/hmcm.hpp"
#include "hierface/speech2face/sam.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <map>

namespace hf::cli {

namespace {

// Contiguous runs of face frames of every sentence, truncated: p × T each.
std::vector<Eigen::MatrixXd> validRuns(const std::vector<Eigen::MatrixXd>& sentences, const stats::PcaModel& truncation)
{
    std::vector<Eigen::MatrixXd> out;
    for (const auto& c : sentences) {
        Eigen::Index start = 0;
        for (Eigen::Index t = 0; t <= c.rows(); ++t) {
            const bool valid = t < c.rows() && c.row(t).allFinite();
            if (valid) continue;
            if (t > start) out.push_back(truncation.project(c.middleRows(start, t - start).transpose()));
            start = t + 1;
        }
    }
    return out;
}

Eigen::MatrixXd stackColumns(const std::vector<Eigen::MatrixXd>& runs)
{
    Eigen::Index n = 0;
    for (const auto& r : runs) n += r.cols();
    Eigen::MatrixXd out(runs.empty() ? 0 : runs.front().rows(), n);
    n = 0;
    for (const auto& r : runs) {
        out.middleCols(n, r.cols()) = r;
        n += r.cols();
    }
    return out;
}

Eigen::MatrixXd stackRows(const std::vector<Eigen::MatrixXd>& sentences)
{
    Eigen::Index n = 0;
    for (const auto& s : sentences)
        for (Eigen::Index t = 0; t < s.rows(); ++t) n += s.row(t).allFinite();
    Eigen::MatrixXd out(n, sentences.empty() ? 0 : sentences.front().cols());
    n = 0;
    for (const auto& s : sentences)
        for (Eigen::Index t = 0; t < s.rows(); ++t)
            if (s.row(t).allFinite()) out.row(n++) = s.row(t);
    return out;
}

}  // namespace

std::vector<SelectionRow> runSelection(const SelectionData& data, const SelectionGrid& grid,
                                       const std::function<void(const std::string&)>& progress)
{
    const Eigen::MatrixXd fitRows = stackRows(data.fit);
    const Eigen::Index heldFrames = stackRows(data.heldOut).rows();
    if (heldFrames == 0) throw DataError("Model selection has no held-out frames with a face to score the fits on.");
    int maxK = 0;
    for (int k : grid.ks) maxK = std::max(maxK, k);
    if (fitRows.rows() < std::max(2, maxK))
        throw DataError("Model selection has " + std::to_string(fitRows.rows()) + " fit frames, fewer than k = " +
                        std::to_string(maxK) + ".");
    // The fits the models themselves make (hmcm.cpp, sam.cpp): same
    // tolerance and ridge, only k, energy, restarts and iterations vary.
    const speech2face::HmcmOptions hmcmDefaults;
    const speech2face::SamOptions samDefaults;
    const int total = static_cast<int>(grid.energies.size() * grid.ks.size()) * (int(grid.hmm) + int(grid.gmm));
    int done = 0;
    std::vector<SelectionRow> rows;
    char line[256];
    for (double energy : grid.energies) {
        const stats::PcaModel truncation = speech2face::appearanceTruncation(fitRows, energy);
        const std::vector<Eigen::MatrixXd> fitRuns = validRuns(data.fit, truncation);
        const std::vector<Eigen::MatrixXd> heldRuns = validRuns(data.heldOut, truncation);
        const Eigen::MatrixXd fitCols = stackColumns(fitRuns), heldCols = stackColumns(heldRuns);
        for (const char* kind : {"hmm", "gmm"}) {
            const bool isHmm = std::string(kind) == "hmm";
            if ((isHmm && !grid.hmm) || (!isHmm && !grid.gmm)) continue;
            for (int k : grid.ks) {
                const auto t0 = std::chrono::steady_clock::now();
                auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
                const stats::FitProgress onStep = [&](int restart, int iteration, double) {
                    if (iteration != 0) return;
                    std::snprintf(line, sizeof line, "select: [%d/%d] %s energy %.2f (%d dims) k %d: restart %d/%d (%.0f s)",
                                  done + 1, total, kind, energy, truncation.modes(), k, restart + 1, grid.restarts,
                                  seconds());
                    progress(line);
                };
                SelectionRow row;
                row.model = kind;
                row.energy = energy;
                row.dims = truncation.modes();
                row.k = k;
                row.restarts = grid.restarts;
                stats::EmReport report;
                double held = 0;
                if (isHmm) {
                    stats::HmmOptions o;
                    o.states = k;
                    o.maxIterations = grid.iterations;
                    o.restarts = grid.restarts;
                    o.tolerance = hmcmDefaults.tolerance;
                    o.regularisation = hmcmDefaults.regularisation;
                    o.seed = hmcmDefaults.seed;
                    const stats::HmmFit fit = stats::fitHmm(fitRuns, o, onStep);
                    for (const auto& r : heldRuns) held += fit.model.logLikelihood(r);
                    report = fit;
                } else {
                    stats::GmmOptions o;
                    o.k = k;
                    o.maxIterations = grid.iterations;
                    o.restarts = grid.restarts;
                    o.regularisation = samDefaults.regularisation;
                    o.seed = samDefaults.seed;
                    const stats::GmmFit fit = stats::fitGmm(fitCols, o, onStep);
                    held = fit.model.logLikelihood(heldCols);
                    report = fit;
                }
                double worst = report.logLikelihood;
                for (double ll : report.restartLogLikelihoods) worst = std::min(worst, ll);
                const double n = static_cast<double>(fitCols.cols());
                row.trainNll = -report.logLikelihood / n;
                row.worstTrainNll = -worst / n;
                row.heldOutNll = -held / static_cast<double>(heldCols.cols());
                row.seconds = seconds();
                rows.push_back(row);
                ++done;
                std::snprintf(line, sizeof line,
                              "select: [%d/%d] %s energy %.2f k %d: NLL/frame train %.4f (worst restart %.4f), held-out %.4f, %.1f s",
                              done, total, kind, energy, k, row.trainNll, row.worstTrainNll, row.heldOutNll, row.seconds);
                progress(line);
            }
        }
    }
    return rows;
}

std::vector<SelectionChoice> chooseFromSelection(const std::vector<SelectionRow>& rows)
{
    std::map<std::pair<std::string, double>, std::vector<const SelectionRow*>> groups;
    std::vector<std::pair<std::string, double>> order;
    for (const auto& r : rows) {
        auto key = std::make_pair(r.model, r.energy);
        if (!groups.count(key)) order.push_back(key);
        groups[key].push_back(&r);
    }
    std::vector<SelectionChoice> out;
    for (const auto& key : order) {
        auto g = groups[key];
        std::sort(g.begin(), g.end(), [](const SelectionRow* a, const SelectionRow* b) { return a->k < b->k; });
        const SelectionRow* best = g.front();
        for (const auto* r : g)
            if (r->heldOutNll < best->heldOutNll) best = r;
        const double target = g.front()->heldOutNll - 0.95 * (g.front()->heldOutNll - best->heldOutNll);
        int plateau = best->k;
        for (const auto* r : g)
            if (r->heldOutNll <= target) {
                plateau = r->k;
                break;
            }
        out.push_back({key.first, key.second, best->k, plateau, best->heldOutNll});
    }
    return out;
}

}  // namespace hf::cli
