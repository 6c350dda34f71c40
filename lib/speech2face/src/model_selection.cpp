#include "hierface/speech2face/model_selection.hpp"

#include "hierface/core/error.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/speech2face/hmcm.hpp"
#include "hierface/speech2face/sam.hpp"
#include "hierface/speech2face/training_set.hpp"
#include "hierface/stats/gmm.hpp"
#include "hierface/stats/hmm.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace hf::speech2face {

namespace {

// Every frame with a face of `sentences`, stacked (rows), and the runs of
// consecutive ones: the HMM's sequences. The sentences are utterances
// without speech here, since selection fits the appearance alone.
struct FaceFrames {
    Eigen::MatrixXd rows;
    std::vector<FrameRun> runs;
};

FaceFrames faceFramesOf(const std::vector<Eigen::MatrixXd>& sentences)
{
    std::vector<Utterance> utterances(sentences.size());
    for (size_t i = 0; i < sentences.size(); ++i) {
        utterances[i].speech.resize(sentences[i].rows(), 0);
        utterances[i].appearance = sentences[i];
    }
    FaceFrames f;
    std::vector<FrameIndex> where;
    stackValidFrames(utterances, nullptr, &f.rows, &where);
    f.runs = consecutiveRuns(where);
    return f;
}

// Each run truncated: p × T each.
std::vector<Eigen::MatrixXd> truncatedRuns(const FaceFrames& frames, const stats::PcaModel& truncation)
{
    std::vector<Eigen::MatrixXd> out;
    for (const FrameRun& run : frames.runs)
        out.push_back(truncation.project(frames.rows.middleRows(run.start, run.length).transpose()));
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

}  // namespace

SelectionData selectionDataOf(const model::SpeakerModel& model, const std::vector<int>& nodes, int holdoutEvery)
{
    if (holdoutEvery < 2) throw InvalidArgument("Model selection holds out every Nth clip, N >= 2.");
    const std::vector<Eigen::MatrixXd> c25 = appearanceByClip(model, nodes);
    SelectionData data;
    const double fps = model.corpus.fps, rate = 50.0;
    for (size_t i = 0; i < c25.size(); ++i) {
        const int frames = static_cast<int>(std::floor(c25[i].rows() / fps * rate));
        Eigen::MatrixXd c50 = resampleToSpeechRate(c25[i], fps, frames, rate);
        if (static_cast<int>(i % holdoutEvery) == holdoutEvery - 1) {
            data.heldOut.push_back(std::move(c50));
            data.heldOutIds.push_back(model.corpus.clipIds[i]);
        } else {
            data.fit.push_back(std::move(c50));
        }
    }
    return data;
}

std::vector<SelectionRow> runSelection(const SelectionData& data, const SelectionGrid& grid,
                                       const std::function<void(const std::string&)>& progress)
{
    const FaceFrames fitFrames = faceFramesOf(data.fit), heldFrames = faceFramesOf(data.heldOut);
    const Eigen::MatrixXd& fitRows = fitFrames.rows;
    if (heldFrames.rows.rows() == 0) throw DataError("Model selection has no held-out frames with a face to score the fits on.");
    int maxK = 0;
    for (int k : grid.ks) maxK = std::max(maxK, k);
    if (fitRows.rows() < std::max(2, maxK))
        throw DataError("Model selection has " + std::to_string(fitRows.rows()) + " fit frames, fewer than k = " +
                        std::to_string(maxK) + ".");
    const int total = static_cast<int>(grid.energies.size() * grid.ks.size()) * (int(grid.hmm) + int(grid.gmm));
    int done = 0;
    std::vector<SelectionRow> rows;
    char line[256];
    for (double energy : grid.energies) {
        const stats::PcaModel truncation = appearanceTruncation(fitRows, energy);
        const std::vector<Eigen::MatrixXd> fitRuns = truncatedRuns(fitFrames, truncation);
        const std::vector<Eigen::MatrixXd> heldRuns = truncatedRuns(heldFrames, truncation);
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
                    HmcmOptions o;
                    o.states = k;
                    o.iterations = grid.iterations;
                    o.restarts = grid.restarts;
                    const stats::HmmFit fit = stats::fitHmm(fitRuns, o.hmmOptions(), onStep);
                    for (const auto& r : heldRuns) held += fit.model.logLikelihood(r);
                    report = fit;
                } else {
                    SamOptions o;
                    o.clusters = k;
                    o.iterations = grid.iterations;
                    o.restarts = grid.restarts;
                    const stats::GmmFit fit = stats::fitGmm(fitCols, o.gmmOptions(), onStep);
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

}  // namespace hf::speech2face
