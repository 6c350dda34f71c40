#include "hierface/speech2face/sam.hpp"

#include "em_options.hpp"

#include "hierface/core/error.hpp"
#include "hierface/stats/gmm.hpp"

#include <Eigen/SVD>

#include <algorithm>
#include <limits>

namespace hf::speech2face {

stats::GmmOptions SamOptions::gmmOptions() const
{
    auto o = detail::emOptionsOf<stats::GmmOptions>(*this);
    o.k = clusters;
    return o;
}

void SamOptions::validate() const
{
    if (clusters < 1 || !(energy > 0.0 && energy <= 1.0) || !(jointEnergy > 0.0 && jointEnergy <= 1.0) ||
        restarts < 1 || iterations < 1 || !(regularisation >= 0.0) || medianWidth < 1 || medianWidth % 2 == 0)
        throw InvalidArgument("SAM options out of range: clusters >= 1, energies in (0, 1], restarts and iterations "
                              ">= 1, regularisation >= 0, an odd median width >= 1.");
}

SamModel SamModel::train(const std::vector<Utterance>& utterances, const SamOptions& options, const Progress& progress)
{
    options.validate();
    const TrainingFrames frames = trainingFrames(utterances, std::max(3, options.clusters), "SAM");
    const Eigen::MatrixXd& speech = frames.speech;
    const Eigen::MatrixXd& appearance = frames.appearance;
    const Eigen::Index n = appearance.rows();
    SamModel m;
    m.options_ = options;
    m.appearanceDims_ = static_cast<int>(appearance.cols());
    m.speechDims_ = static_cast<int>(speech.cols());

    const stats::PcaModel truncation = appearanceTruncation(appearance, options.energy);
    const Eigen::MatrixXd truncated = truncation.project(appearance.transpose());

    const stats::GmmFit fit = stats::fitGmm(truncated, options.gmmOptions(), progress);
    const Eigen::VectorXi label = fit.model.assign(truncated);

    const Eigen::MatrixXd speechCols = speech.transpose();
    const double ridge = options.regularisation * stats::meanVariance(speechCols);
    const int d = m.appearanceDims_, s = m.speechDims_;
    for (int r = 0; r < options.clusters; ++r) {
        std::vector<Eigen::Index> rows;
        for (Eigen::Index i = 0; i < n; ++i)
            if (label(i) == r) rows.push_back(i);
        // A joint PCA and a speech Gaussian need a few frames; a cluster
        // with fewer has its frames represented by its neighbours.
        if (static_cast<int>(rows.size()) < 3) continue;
        Eigen::MatrixXd joint(d + s, static_cast<Eigen::Index>(rows.size()));
        for (size_t k = 0; k < rows.size(); ++k) {
            joint.col(static_cast<Eigen::Index>(k)).head(d) = appearance.row(rows[k]).transpose();
            joint.col(static_cast<Eigen::Index>(k)).tail(s) = speech.row(rows[k]).transpose();
        }
        stats::PcaOptions jo;
        jo.energy = options.jointEnergy;
        const stats::PcaModel pca = stats::fitPca(joint, jo);
        Cluster c;
        c.speech = stats::weightedGaussian(joint.bottomRows(s), Eigen::VectorXd::Ones(joint.cols()), ridge);
        c.jointMean = pca.mean();
        c.jointBasis = pca.basis();
        m.clusters_.push_back(std::move(c));
    }
    if (m.clusters_.empty()) throw DataError("Every SAM cluster holds fewer than three frames.");
    m.prepare();
    return m;
}

void SamModel::prepare()
{
    for (auto& c : clusters_) {
        const Eigen::MatrixXd am = c.jointBasis.bottomRows(speechDims_);
        // Least-squares solution of A_M b = x for every x: b = A_M⁺ x.
        c.speechSolve = am.completeOrthogonalDecomposition().pseudoInverse();
    }
}

Eigen::MatrixXd SamModel::synthesise(const Eigen::MatrixXd& speech) const
{
    return medianFilter(synthesiseFrames(speech), options_.medianWidth);
}

Eigen::MatrixXd SamModel::synthesiseFrames(const Eigen::MatrixXd& speech) const
{
    if (speech.cols() != speechDims_)
        throw InvalidArgument("The SAM takes speech vectors of " + std::to_string(speechDims_) + " values, got " +
                              std::to_string(speech.cols()) + ".");
    if (!speech.allFinite()) throw InvalidArgument("The SAM was given non-finite speech values.");
    const Eigen::Index T = speech.rows();
    Eigen::MatrixXd out(T, appearanceDims_);
    if (T == 0) return out;
    std::vector<stats::Gaussian> gaussians;
    gaussians.reserve(clusters_.size());
    for (const auto& c : clusters_) gaussians.push_back(c.speech);
    const Eigen::VectorXi nearest = stats::nearestByMahalanobis(gaussians, speech.transpose());
    for (Eigen::Index t = 0; t < T; ++t) {
        const Cluster& c = clusters_[static_cast<size_t>(nearest(t))];
        const Eigen::VectorXd b = c.speechSolve * (speech.row(t).transpose() - c.jointMean.tail(speechDims_));
        out.row(t) = (c.jointMean.head(appearanceDims_) + c.jointBasis.topRows(appearanceDims_) * b).transpose();
    }
    return out;
}

Eigen::MatrixXd medianFilter(const Eigen::MatrixXd& x, int width)
{
    if (width < 1 || width % 2 == 0) throw InvalidArgument("A median filter needs an odd width >= 1.");
    if (width == 1 || x.rows() < 2) return x;
    const int half = width / 2;
    const Eigen::Index T = x.rows();
    Eigen::MatrixXd out(T, x.cols());
    std::vector<double> window(static_cast<size_t>(width));
    for (Eigen::Index j = 0; j < x.cols(); ++j) {
        for (Eigen::Index t = 0; t < T; ++t) {
            const Eigen::Index a = std::max<Eigen::Index>(0, t - half), b = std::min<Eigen::Index>(T - 1, t + half);
            const size_t n = static_cast<size_t>(b - a + 1);
            for (size_t k = 0; k < n; ++k) window[k] = x(a + static_cast<Eigen::Index>(k), j);
            std::nth_element(window.begin(), window.begin() + static_cast<long>(n / 2), window.begin() + static_cast<long>(n));
            double med = window[n / 2];
            if (n % 2 == 0) med = 0.5 * (med + *std::max_element(window.begin(), window.begin() + static_cast<long>(n / 2)));
            out(t, j) = med;
        }
    }
    return out;
}

}  // namespace hf::speech2face
