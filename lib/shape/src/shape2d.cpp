#include "hierface/shape/shape2d.hpp"

#include "hierface/core/error.hpp"

#include <cmath>
#include <string>

namespace hf::shape {

Eigen::VectorXd flatten(const Shape2d& s)
{
    Eigen::VectorXd v(2 * s.rows());
    for (Eigen::Index i = 0; i < s.rows(); ++i) {
        v(2 * i) = s(i, 0);
        v(2 * i + 1) = s(i, 1);
    }
    return v;
}

Shape2d unflatten(const Eigen::Ref<const Eigen::VectorXd>& v)
{
    if (v.size() % 2 != 0)
        throw InvalidArgument("a flattened shape needs an even length, got " + std::to_string(v.size()) + ".");
    Shape2d s(v.size() / 2, 2);
    for (Eigen::Index i = 0; i < s.rows(); ++i) {
        s(i, 0) = v(2 * i);
        s(i, 1) = v(2 * i + 1);
    }
    return s;
}

Eigen::Vector2d centroid(const Shape2d& s)
{
    if (s.rows() < 1) throw InvalidArgument("the centroid of an empty shape is undefined.");
    return s.colwise().mean().transpose();
}

Eigen::Matrix2d Similarity::linear() const
{
    const double c = std::cos(rotation), sn = std::sin(rotation);
    Eigen::Matrix2d m;
    m << c, -sn, sn, c;
    return scale * m;
}

Eigen::Vector2d Similarity::apply(const Eigen::Vector2d& p) const
{
    return linear() * p + translation;
}

Shape2d Similarity::apply(const Shape2d& s) const
{
    const Eigen::Matrix2d a = linear();
    Shape2d out = s * a.transpose();
    out.rowwise() += translation.transpose();
    return out;
}

Similarity Similarity::inverse() const
{
    if (scale == 0.0) throw InvalidArgument("a similarity with scale 0 has no inverse.");
    Similarity inv;
    inv.scale = 1.0 / scale;
    inv.rotation = -rotation;
    inv.translation = -(inv.linear() * translation);
    return inv;
}

Similarity Similarity::compose(const Similarity& other) const
{
    Similarity c;
    c.scale = scale * other.scale;
    c.rotation = std::remainder(rotation + other.rotation, 2.0 * M_PI);
    c.translation = linear() * other.translation + translation;
    return c;
}

}  // namespace hf::shape
