#include "hierface/eval/loudness_baseline.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace hf::eval {

Eigen::VectorXd smooth(const Eigen::VectorXd& x, int half)
{
    const Eigen::Index T = x.size();
    Eigen::VectorXd out(T);
    for (Eigen::Index t = 0; t < T; ++t) {
        const Eigen::Index a = std::max<Eigen::Index>(0, t - half), b = std::min<Eigen::Index>(T - 1, t + half);
        out(t) = x.segment(a, b - a + 1).mean();
    }
    return out;
}

LoudnessBaseline::LoudnessBaseline(const std::vector<Eigen::VectorXd>& energy, const std::vector<Eigen::VectorXd>& value,
                                   int mode, int dims)
    : mode_(mode), dims_(dims)
{
    if (energy.size() != value.size() || mode < 0 || mode >= dims)
        throw InvalidArgument("The loudness baseline needs one value series per energy series and a mode within c.");
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t u = 0; u < energy.size(); ++u) {
        if (energy[u].size() != value[u].size()) throw InvalidArgument("Energy and value series differ in length.");
        const Eigen::VectorXd e = smooth(energy[u], 2);
        for (Eigen::Index t = 0; t < e.size(); ++t) {
            const double x = e(t), y = value[u](t);
            if (!std::isfinite(x) || !std::isfinite(y)) continue;
            n += 1;
            sx += x, sy += y, sxx += x * x, sxy += x * y;
        }
    }
    if (n < 2) throw DataError("The loudness baseline needs at least two training frames.");
    const double var = sxx - sx * sx / n;
    slope_ = var > 1e-12 ? (sxy - sx * sy / n) / var : 0.0;
    intercept_ = (sy - slope_ * sx) / n;
}

Eigen::MatrixXd LoudnessBaseline::predict(const Eigen::VectorXd& energy) const
{
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(energy.size(), dims_);
    out.col(mode_) = (smooth(energy, 2).array() * slope_ + intercept_).matrix();
    return out;
}

}  // namespace hf::eval
