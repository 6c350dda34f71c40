// 2-D point sets ("shapes") and the similarity transforms that move them.
//
// A shape is an n × 2 matrix, one point (x, y) per row, in pixels (y down).
// Statistical models use the flattened form (x0, y0, x1, y1, ...), a
// 2n-vector, as in Cootes' PDM papers and thesis §4.1.1.
//
// Thread safety: value types and free functions; reentrant.
#pragma once

#include <Eigen/Core>

namespace hf::shape {

using Shape2d = Eigen::Matrix<double, Eigen::Dynamic, 2>;

// (x0, y0, x1, y1, ...) from the rows of `s`.
Eigen::VectorXd flatten(const Shape2d& s);
// Inverse of flatten. Requires v.size() even (else hf::InvalidArgument).
Shape2d unflatten(const Eigen::Ref<const Eigen::VectorXd>& v);

// Mean of the rows. Requires at least one point (else hf::InvalidArgument).
Eigen::Vector2d centroid(const Shape2d& s);

// x' = scale · R(rotation) · x + translation, R rotating +x towards +y
// (clockwise on screen, where y points down).
struct Similarity {
    double scale = 1.0;
    double rotation = 0.0;  // radians
    Eigen::Vector2d translation = Eigen::Vector2d::Zero();

    Eigen::Matrix2d linear() const;  // scale · R(rotation)
    Eigen::Vector2d apply(const Eigen::Vector2d& p) const;
    Shape2d apply(const Shape2d& s) const;
    // Requires scale != 0 (else hf::InvalidArgument).
    Similarity inverse() const;
    // (this ∘ other)(x) = this(other(x)).
    Similarity compose(const Similarity& other) const;
};

}  // namespace hf::shape
