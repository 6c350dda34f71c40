// Model build stage 4: photometric normalisation (docs/method.md §3) by
// streaming iterations over each node's spill, and the rows every node can
// use.
#include "build_stages.hpp"

#include "hierface/core/error.hpp"

namespace hf::model::detail {

namespace {

// The iteration for one node: ḡ starts as the first row with any contrast;
// each pass sets α = (g − β)·ḡ and ḡ ← the normalised mean of (g − β)/α
// over rows with α > 0, until ḡ moves less than 1e-9 (at most 100 passes).
void normaliseNode(NodeWork& w, const std::vector<char>& valid, int chunk)
{
    const YiqRows yiq;
    const std::int64_t nRows = static_cast<std::int64_t>(valid.size());
    const int n = w.model.pixels();
    std::vector<std::uint8_t> buf(static_cast<size_t>(chunk) * w.spill->recordBytes());
    Eigen::VectorXd g(n);
    w.beta = Eigen::VectorXd::Zero(nRows);
    w.alpha = Eigen::VectorXd::Zero(nRows);
    // One pass over the valid rows: g = the row's luminance minus its
    // mean β (stored), handed to `use(row, g)`; buffers are reused.
    const auto eachCentred = [&](const std::function<void(std::int64_t, const Eigen::VectorXd&)>& use) {
        for (std::int64_t r0 = 0; r0 < nRows; r0 += chunk) {
            const std::int64_t cnt = std::min<std::int64_t>(chunk, nRows - r0);
            w.spill->read(r0, cnt, buf.data());
            for (std::int64_t r = 0; r < cnt; ++r) {
                if (!valid[r0 + r]) continue;
                const std::uint8_t* p = buf.data() + r * w.spill->recordBytes();
                for (int j = 0; j < n; ++j) g(j) = yiq.at(0, p + 3 * j);
                w.beta(r0 + r) = g.mean();
                g.array() -= w.beta(r0 + r);
                use(r0 + r, g);
            }
        }
    };
    Eigen::VectorXd ref;
    Eigen::VectorXd acc(n);
    for (int it = 0; it < 100; ++it) {
        acc.setZero();
        eachCentred([&](std::int64_t r, const Eigen::VectorXd& gc) {
            if (ref.size() == 0) {
                if (gc.norm() <= 1e-9) return;
                ref = gc / gc.norm();
            }
            const double a = gc.dot(ref);
            w.alpha(r) = a;
            if (a > 0) acc += gc / a;
        });
        if (ref.size() == 0) throw DataError("node " + w.model.name + ": every training patch is flat.");
        Eigen::VectorXd next = acc.array() - acc.mean();
        if (next.norm() <= 0) throw DataError("node " + w.model.name + ": photometric normalisation failed.");
        next /= next.norm();
        const double change = (next - ref).norm();
        ref = next;
        if (change < 1e-9) break;
    }
    // Final α against the settled ḡ.
    eachCentred([&](std::int64_t r, const Eigen::VectorXd& gc) { w.alpha(r) = gc.dot(ref); });
    w.model.greyReference = ref;
}

}  // namespace

void normalisePhotometry(std::vector<NodeWork>& work, const std::vector<char>& valid, int chunk, int threads)
{
    runParallel(static_cast<int>(work.size()), threads, [&](int k) { normaliseNode(work[k], valid, chunk); });
}

std::vector<std::int64_t> keepUsableRows(std::vector<NodeWork>& work, std::vector<char>& valid,
                                         const std::vector<ShapeRow>& rows, CorpusSummary& corpus,
                                         BuildReport& report)
{
    const std::int64_t nRows = static_cast<std::int64_t>(valid.size());
    // A frame whose patch does not resemble a node's mean (α ≤ 0: a bad
    // track) is dropped from every node, so all tables share their rows.
    for (std::int64_t r = 0; r < nRows; ++r)
        for (const auto& w : work)
            if (valid[r] && !(w.alpha(r) > 0)) valid[r] = 0;
    std::vector<std::int64_t> used;
    for (std::int64_t r = 0; r < nRows; ++r)
        if (valid[r]) used.push_back(r);
    report.framesSkipped += nRows - static_cast<std::int64_t>(used.size());
    const std::int64_t N = static_cast<std::int64_t>(used.size());
    if (N < 3) throw DataError("only " + std::to_string(N) + " usable training frames remain; a model needs at least 3.");
    for (auto& w : work) {
        double as = 0, bs = 0;
        for (auto r : used) {
            as += w.alpha(r);
            bs += w.beta(r);
        }
        w.model.alphaMean = as / N;
        w.model.betaMean = bs / N;
    }
    for (auto r : used) {
        corpus.frameClip.push_back(rows[r].clip);
        corpus.frameIndex.push_back(rows[r].frame);
    }
    corpus.framesUsed = N;
    return used;
}

}  // namespace hf::model::detail
