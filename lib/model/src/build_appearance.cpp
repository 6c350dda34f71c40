// Model build stage 6: each node's appearance model (docs/method.md §4) and
// the meanings of its modes (§5).
#include "build_stages.hpp"

#include "hierface/shape/procrustes.hpp"

#include <cmath>

namespace hf::model::detail {

namespace {

double pearson(const Eigen::VectorXd& a, const Eigen::VectorXd& b)
{
    const Eigen::ArrayXd x = a.array() - a.mean(), y = b.array() - b.mean();
    const double d = std::sqrt((x * x).sum() * (y * y).sum());
    return d > 0 ? (x * y).sum() / d : 0.0;
}

}  // namespace

void buildAppearance(NodeWork& w, const std::vector<ShapeRow>& rows, const std::vector<std::int64_t>& used,
                     const shape::PdmOptions& pdm, double energy)
{
    const std::int64_t N = static_cast<std::int64_t>(used.size());
    NodeModel& n = w.model;
    std::vector<shape::Shape2d> shapes;
    shapes.reserve(static_cast<size_t>(N));
    for (auto r : used) shapes.push_back(selectPoints(rows[r].ext, n.points));
    n.pdm = shape::Pdm::train(shapes, pdm);
    n.grey = TextureModel(w.pca[kGrey]);
    n.y = TextureModel(w.pca[kY]);
    n.i = TextureModel(w.pca[kI]);
    n.q = TextureModel(w.pca[kQ]);
    n.deriveYOfGrey();
    Eigen::VectorXf alpha(N), beta(N);
    for (std::int64_t j = 0; j < N; ++j) {
        alpha(j) = static_cast<float>(w.alpha(used[j]));
        beta(j) = static_cast<float>(w.beta(used[j]));
    }
    n.lut = ColourLut(w.coeffs[0], w.coeffs[1], w.coeffs[2], alpha, beta);

    // b = [W_s b_x; b_g] per frame, b_x from the shape aligned to the mean.
    const shape::Shape2d mean = n.pdm.meanShape();
    const int kx = n.pdm.modes(), kg = n.grey.modes();
    Eigen::MatrixXd b(kx + kg, N);
    for (std::int64_t j = 0; j < N; ++j) {
        const shape::Similarity pose = shape::procrustes(mean, shapes[j], n.pdm.alignScale()).transform;
        const Eigen::VectorXd x = shape::flatten(pose.inverse().apply(shapes[j]));
        b.col(j).head(kx) = n.pdm.pca().basis().transpose() * (x - n.pdm.mean());
    }
    const double pdmVar = n.pdm.pca().totalVariance();
    const double weight = pdmVar > 0 ? std::sqrt(n.grey.totalVariance() / pdmVar) : 1.0;
    b.topRows(kx) *= weight;
    b.bottomRows(kg) = w.greyParams;
    stats::PcaOptions ao;
    ao.energy = energy;
    n.appearance = AppearanceModel(stats::fitPca(b, ao), kx, kg, weight);
    const stats::PcaModel& q = n.appearance.combined();
    n.trainingParamsTable = io::LazyTable<float>(
        io::FloatTable(io::RowMatrix<float>((q.basis().transpose() * (b.colwise() - q.mean())).transpose().cast<float>())));
}

void findMeanings(NodeModel& n, const std::vector<ShapeRow>& rows, const std::vector<std::int64_t>& used)
{
    const std::int64_t N = static_cast<std::int64_t>(used.size());
    std::vector<int> landmarkPoints;
    for (int p : n.points)
        if (p < kNumLandmarks) landmarkPoints.push_back(p);
    for (Feature f : measurableFeatures(landmarkPoints)) {
        Eigen::VectorXd feat(N);
        for (std::int64_t j = 0; j < N; ++j) {
            const Landmarks lm = rows[used[j]].ext.topRows(kNumLandmarks);
            feat(j) = measureFeature(f, landmarkPoints, lm);
        }
        ModeMeaning best;
        best.feature = f;
        double bestAbs = -1;
        for (int m = 0; m < n.appearance.modes(); ++m) {
            const double r = pearson(n.trainingParams().col(m).cast<double>(), feat);
            if (std::abs(r) > bestAbs) {
                bestAbs = std::abs(r);
                best.mode = m;
                best.sign = r >= 0 ? 1 : -1;
                best.correlation = std::abs(r);
            }
        }
        n.meanings.push_back(best);
    }
}

}  // namespace hf::model::detail
