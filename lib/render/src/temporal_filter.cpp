#include "hierface/render/temporal_filter.hpp"

#include "hierface/core/error.hpp"

#include <cmath>

namespace hf::render {

Eigen::MatrixXd inverseSdFilter(const Eigen::MatrixXd& x)
{
    if (!x.allFinite()) throw InvalidArgument("the inverse-s.d. filter needs finite values.");
    const Eigen::Index T = x.rows();
    if (T < 3) return x;
    Eigen::MatrixXd out(x.rows(), x.cols());
    Eigen::VectorXd sd(T);
    for (Eigen::Index j = 0; j < x.cols(); ++j) {
        for (Eigen::Index t = 0; t < T; ++t) {
            const Eigen::Index a = std::max<Eigen::Index>(0, t - 1), b = std::min<Eigen::Index>(T - 1, t + 1);
            const auto w = x.col(j).segment(a, b - a + 1);
            const double m = w.mean();
            sd(t) = std::sqrt((w.array() - m).square().mean());
        }
        const double top = sd.maxCoeff();
        for (Eigen::Index t = 0; t < T; ++t) {
            const double sigma = top > 0 ? 1.0 - sd(t) / top : 1.0;
            if (sigma <= 1e-6) {
                out(t, j) = x(t, j);
                continue;
            }
            double num = 0, den = 0;
            for (int d = -1; d <= 1; ++d) {
                const Eigen::Index s = t + d;
                if (s < 0 || s >= T) continue;
                const double w = std::exp(-(d * d) / (2 * sigma * sigma));
                num += w * x(s, j);
                den += w;
            }
            out(t, j) = num / den;
        }
    }
    return out;
}

}  // namespace hf::render
