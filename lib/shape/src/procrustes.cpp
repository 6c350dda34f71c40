// Closed-form 2-D Procrustes: with centred source X and target Y,
// a = Σ x·y and b = Σ x×y give θ = atan2(b, a) and s = √(a² + b²) / Σ‖x‖².
#include "hierface/shape/procrustes.hpp"

#include "hierface/core/error.hpp"

#include <cmath>
#include <string>

namespace hf::shape {

ProcrustesResult procrustes(const Shape2d& source, const Shape2d& target, bool withScale)
{
    if (source.rows() != target.rows())
        throw InvalidArgument("procrustes: source has " + std::to_string(source.rows()) + " points, target " +
                              std::to_string(target.rows()) + ".");
    if (source.rows() < 2) throw InvalidArgument("procrustes needs at least 2 points.");
    if (!source.allFinite() || !target.allFinite())
        throw InvalidArgument("procrustes: the shapes contain non-finite coordinates.");

    const Eigen::Vector2d cs = centroid(source), ct = centroid(target);
    double a = 0.0, b = 0.0, ss = 0.0;
    for (Eigen::Index i = 0; i < source.rows(); ++i) {
        const double x0 = source(i, 0) - cs.x(), x1 = source(i, 1) - cs.y();
        const double y0 = target(i, 0) - ct.x(), y1 = target(i, 1) - ct.y();
        a += x0 * y0 + x1 * y1;
        b += x0 * y1 - x1 * y0;
        ss += x0 * x0 + x1 * x1;
    }
    if (!(ss > 0.0)) throw InvalidArgument("procrustes: the source shape is a single repeated point.");

    ProcrustesResult r;
    r.transform.rotation = std::atan2(b, a);
    r.transform.scale = withScale ? std::sqrt(a * a + b * b) / ss : 1.0;
    r.transform.translation = ct - r.transform.linear() * cs;
    r.aligned = r.transform.apply(source);
    r.residual = (r.aligned - target).squaredNorm();
    return r;
}

}  // namespace hf::shape
