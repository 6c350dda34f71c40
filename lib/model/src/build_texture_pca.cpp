// Model build stage 5: the texture PCAs (docs/method.md §6), one task per
// (node, channel), biggest nodes first so the long tasks start early.
#include "build_stages.hpp"

#include <algorithm>

namespace hf::model::detail {

namespace {

// The PCA of one channel of one node over the used rows, then every row
// projected onto it. Grey = Y photometrically normalised, (Y − β)/α.
void channelPca(NodeWork& w, int ch, const std::vector<std::int64_t>& used, int chunk, const BuildOptions& options,
                StageProgress& sp)
{
    const YiqRows yiq;
    const std::int64_t N = static_cast<std::int64_t>(used.size());
    const int n = w.model.pixels();
    const int yiqCh = ch == kGrey ? 0 : ch - 1;
    stats::PcaOptions po;
    po.energy = options.energy;
    po.blockSize = options.blockSize;
    po.workingEnergy = options.workingEnergy;
    po.maxWorkingModes = options.maxWorkingModes;
    Eigen::MatrixXd block(n, chunk);
    std::vector<std::uint8_t> buf(w.spill->recordBytes());
    // Streams the used rows in chunks of `chunk` columns into `block`.
    auto stream = [&](const std::function<void(const Eigen::Ref<const Eigen::MatrixXd>&, std::int64_t)>& use) {
        for (std::int64_t s = 0; s < N; s += chunk) {
            const std::int64_t cnt = std::min<std::int64_t>(chunk, N - s);
            for (std::int64_t j = 0; j < cnt; ++j) {
                const std::int64_t r = used[s + j];
                w.spill->read(r, 1, buf.data());
                auto col = block.col(j);
                for (int p = 0; p < n; ++p) col(p) = yiq.at(yiqCh, buf.data() + 3 * p);
                if (ch == kGrey) col = (col.array() - w.beta(r)) / w.alpha(r);
            }
            use(block.leftCols(cnt), s);
            sp.add(static_cast<long>(cnt));
        }
    };
    stats::BlockPcaBuilder builder(n, po);
    stream([&](const Eigen::Ref<const Eigen::MatrixXd>& b, std::int64_t) { builder.add(b); });
    w.pca[ch] = builder.finish();
    const stats::PcaModel& pca = w.pca[ch];
    if (ch == kGrey) w.greyParams.resize(pca.modes(), N);
    else w.coeffs[ch - 1].resize(N, pca.modes());
    stream([&](const Eigen::Ref<const Eigen::MatrixXd>& b, std::int64_t s) {
        const Eigen::MatrixXd proj = pca.basis().transpose() * (b.colwise() - pca.mean());
        if (ch == kGrey) w.greyParams.middleCols(s, b.cols()) = proj;
        else w.coeffs[ch - 1].middleRows(s, b.cols()) = proj.transpose().cast<float>();
    });
}

}  // namespace

void buildTexturePcas(std::vector<NodeWork>& work, const std::vector<std::int64_t>& used, int chunk,
                      const BuildOptions& options, int threads, const Progress& progress)
{
    std::vector<std::pair<int, int>> tasks;
    for (size_t k = 0; k < work.size(); ++k)
        for (int ch = 0; ch < 4; ++ch) tasks.push_back({static_cast<int>(k), ch});
    std::stable_sort(tasks.begin(), tasks.end(), [&](auto a, auto b) {
        return work[a.first].model.pixels() > work[b.first].model.pixels();
    });
    StageProgress sp(progress, "texture pca", static_cast<long>(tasks.size() * 2 * used.size()));
    runParallel(static_cast<int>(tasks.size()), threads,
                [&](int t) { channelPca(work[tasks[t].first], tasks[t].second, used, chunk, options, sp); });
}

}  // namespace hf::model::detail
