#include "region_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hf::track::detail {

RegionSearch::RegionSearch(const RegionModel& model, const DsmOptions& options) : model_(model)
{
    modes_ = model.pdm.modes();
    points_ = model.pdm.points();
    normalise_ = options.normaliseProfiles;
    const int n = modes_ + 4;
    stats::NelderMeadOptions no;
    no.initialStep = Eigen::VectorXd::Constant(n, options.initialStep);
    no.maxIterations = options.maxIterations;
    no.maxEvaluations = 2 * options.maxIterations + n + 1;
    no.xTolerance = options.tolerance;
    // E's own scale is the residual of unseen frames at their true landmarks.
    no.fTolerance = 1e-2 * model.residual95;
    nm_.setOptions(no);
    z0_.resize(n);
    b_.resize(modes_);
    shape_.resize(2 * points_);
    xy_.resize(2 * points_);
    profile_.resize(model.profileMean.size());
    diff_.resize(model.profileMean.size());
    proj_.resize(model.profileBasis.cols());
}

void RegionSearch::clampShape(Eigen::Ref<Eigen::VectorXd> z) const
{
    for (int i = 0; i < modes_; ++i) {
        const double lim = model_.pdm.limits()(i) / model_.modeUnit;
        z(i) = std::min(lim, std::max(-lim, z(i)));
    }
}

Eigen::VectorXd RegionSearch::encode(const Eigen::Matrix<double, Eigen::Dynamic, 2>& points) const
{
    const shape::PdmFit fit = model_.pdm.fit(points);
    Eigen::VectorXd z(modes_ + 4);
    z.head(modes_) = fit.b / model_.modeUnit;
    z(modes_) = fit.pose.translation.x();
    z(modes_ + 1) = fit.pose.translation.y();
    z(modes_ + 2) = fit.pose.rotation * model_.radius;
    z(modes_ + 3) = (fit.pose.scale - 1.0) * model_.radius;
    return z;
}

void RegionSearch::decode(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> xy)
{
    const Eigen::VectorXd& lim = model_.pdm.limits();
    Eigen::VectorXd& b = b_;
    Eigen::VectorXd& s = shape_;
    for (int i = 0; i < modes_; ++i) b(i) = std::min(lim(i), std::max(-lim(i), z(i) * model_.modeUnit));
    model_.pdm.generateFlat(b, s);
    const double tx = z(modes_), ty = z(modes_ + 1);
    const double theta = z(modes_ + 2) / model_.radius, scale = 1.0 + z(modes_ + 3) / model_.radius;
    const double c = scale * std::cos(theta), sn = scale * std::sin(theta);
    for (int j = 0; j < points_; ++j) {
        const double x = s(2 * j), y = s(2 * j + 1);
        xy(2 * j) = c * x - sn * y + tx;
        xy(2 * j + 1) = sn * x + c * y + ty;
    }
}

double RegionSearch::energy(const ProfileFrame& frame, const Eigen::Ref<const Eigen::VectorXd>& z)
{
    // A collapsing or mirrored pose is not a face.
    if (!(1.0 + z(modes_ + 3) / model_.radius > 0.2)) return std::numeric_limits<double>::infinity();
    decode(z, xy_);
    if (!frame.sample(xy_.data(), points_, profile_.data())) return std::numeric_limits<double>::infinity();
    if (normalise_) normaliseProfile(profile_);
    return profileResidual(profile_, model_.profileMean, model_.profileBasis, diff_, proj_);
}

void RegionSearch::search(const ProfileFrame& frame, const Eigen::VectorXd& previous, RegionSolution& out)
{
    if (out.z.size() != dims()) out.z.resize(dims());
    const auto objective = [&](const Eigen::VectorXd& z) { return energy(frame, z); };
    out.error = std::numeric_limits<double>::infinity();
    out.evaluations = 0;
    out.winningStart = 0;
    const int starts = static_cast<int>(model_.starts.cols());
    for (int s = 0; s <= starts; ++s) {
        z0_ = previous;
        if (s > 0) z0_.head(modes_) = model_.starts.col(s - 1) / model_.modeUnit;
        clampShape(z0_);
        const stats::NelderMeadResult& r = nm_.minimize(objective, z0_);
        out.evaluations += r.evaluations;
        if (r.f < out.error) {
            out.error = r.f;
            out.z = r.x;
            out.winningStart = s;
        }
    }
    if (!std::isfinite(out.error)) {
        out.z = previous;
        return;
    }
    clampShape(out.z);
}

}  // namespace hf::track::detail
