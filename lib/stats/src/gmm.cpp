// Gaussian mixture: log-space E step, weighted M step, k-means++ restarts.
#include "hierface/stats/gmm.hpp"

#include "hierface/core/error.hpp"
#include "mixture_em.hpp"

#include <cmath>
#include <string>
#include <utility>

namespace hf::stats {

namespace {

// logJoint (k × N) holds log w_j + log N(x_i; μ_j, Σ_j) and is turned in
// place into the responsibilities; perSample receives log p(x_i) by
// log-sum-exp over each column.
void normaliseLogJoint(Eigen::MatrixXd& logJoint, Eigen::VectorXd& perSample)
{
    const Eigen::RowVectorXd top = logJoint.colwise().maxCoeff();
    logJoint.rowwise() -= top;
    logJoint = logJoint.array().exp().matrix();
    const Eigen::RowVectorXd sum = logJoint.colwise().sum();
    logJoint.array().rowwise() /= sum.array();
    perSample = (top.array() + sum.array().log()).transpose().matrix();
}

Eigen::MatrixXd logJoint(const Eigen::VectorXd& weights, const std::vector<Gaussian>& components,
                         const Eigen::MatrixXd& data)
{
    Eigen::MatrixXd joint = logDensityMatrix(components, data);
    joint.colwise() += weights.array().log().matrix();
    return joint;
}

}  // namespace

GaussianMixture::GaussianMixture(Eigen::VectorXd weights, std::vector<Gaussian> components)
    : weights_(std::move(weights)), components_(std::move(components))
{
    if (weights_.size() < 1 || static_cast<std::size_t>(weights_.size()) != components_.size())
        throw InvalidArgument("A Gaussian mixture needs as many weights (" +
                              std::to_string(weights_.size()) + ") as components (" +
                              std::to_string(components_.size()) + "), at least one.");
    if (!weights_.allFinite() || (weights_.array() < 0.0).any() ||
        std::abs(weights_.sum() - 1.0) > 1e-9)
        throw InvalidArgument("Gaussian mixture weights must be non-negative and sum to 1.");
    for (const Gaussian& g : components_)
        if (g.dims() != dims() || g.dims() < 1)
            throw InvalidArgument("The components of a Gaussian mixture must share one dimension.");
}

Eigen::MatrixXd GaussianMixture::means() const
{
    Eigen::MatrixXd m(dims(), components());
    for (int j = 0; j < components(); ++j)
        m.col(j) = components_[static_cast<std::size_t>(j)].mean();
    return m;
}

std::vector<Eigen::MatrixXd> GaussianMixture::covariances() const
{
    std::vector<Eigen::MatrixXd> c;
    c.reserve(components_.size());
    for (const Gaussian& g : components_) c.push_back(g.covariance());
    return c;
}

Eigen::VectorXd GaussianMixture::logDensities(const Eigen::MatrixXd& data) const
{
    Eigen::MatrixXd joint = logJoint(weights_, components_, data);
    Eigen::VectorXd perSample;
    normaliseLogJoint(joint, perSample);
    return perSample;
}

double GaussianMixture::logLikelihood(const Eigen::MatrixXd& data) const
{
    return logDensities(data).sum();
}

Eigen::MatrixXd GaussianMixture::responsibilities(const Eigen::MatrixXd& data) const
{
    Eigen::MatrixXd joint = logJoint(weights_, components_, data);
    Eigen::VectorXd perSample;
    normaliseLogJoint(joint, perSample);
    return joint;
}

Eigen::VectorXi GaussianMixture::assign(const Eigen::MatrixXd& data) const
{
    return nearestByMahalanobis(components_, data);
}

GmmFit fitGmm(const Eigen::MatrixXd& data, const GmmOptions& options, const FitProgress& progress)
{
    const detail::EmSettings settings = detail::emSettings("GMM", options.k, options);
    detail::checkEmSettings(settings);
    const double ridge = detail::checkEmData(settings, data);

    GmmFit best;
    static_cast<EmReport&>(best) = detail::emptyReport();
    Eigen::VectorXd perSample, occupancy;
    for (int restart = 0; restart < options.restarts; ++restart) {
        detail::MixtureStart start =
            detail::kmeansStart(data, options.k, options.kmeansIterations,
                                detail::restartSeed(options.seed, restart), ridge);
        Eigen::VectorXd weights = std::move(start.weights);
        std::vector<Gaussian> components = std::move(start.components);
        detail::RestartTrace trace(settings, data.cols(), restart, progress);
        for (;;) {
            Eigen::MatrixXd resp = logJoint(weights, components, data);
            normaliseLogJoint(resp, perSample);
            if (trace.afterEStep(perSample.sum())) break;
            trace.afterMStep(detail::reestimateComponents(data, resp, ridge, options.minOccupancy,
                                                          perSample, components, occupancy));
            weights = occupancy / occupancy.sum();
        }
        if (trace.fileInto(best))
            best.model = GaussianMixture(std::move(weights), std::move(components));
    }
    if (best.model.components() == 0)
        throw DataError("GMM log-likelihood is not a number on every restart.");
    return best;
}

}  // namespace hf::stats
