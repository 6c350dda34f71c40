// Procrustes alignment of 2-D shapes (thesis §4.1.1, docs/method.md §2).
//
// Thread safety: reentrant free functions.
#pragma once

#include "hierface/shape/shape2d.hpp"

#include <vector>

namespace hf::shape {

struct ProcrustesResult {
    Similarity transform;  // maps the source onto the target
    Shape2d aligned;       // transform.apply(source)
    double residual = 0.0; // Σ_i ‖aligned_i − target_i‖²
};

// The similarity T minimising Σ ‖T(source_i) − target_i‖² over translation
// and rotation, and over scale too when `withScale` (otherwise scale = 1).
// Requires: equal sizes, at least 2 points, finite values, and a source
// that is not a single repeated point (else hf::InvalidArgument).
// Ensures: the least-squares optimum (closed form); rotation in (−π, π].
ProcrustesResult procrustes(const Shape2d& source, const Shape2d& target, bool withScale = false);

struct GeneralisedProcrustesOptions {
    // Also remove scale. Off by default: in the face hierarchy scale carries
    // real deformation (a brow raised against its anchor points), so shapes
    // are aligned by translation and rotation only (docs/method.md §2).
    bool withScale = false;
    int maxIterations = 100;    // >= 1
    // Converged when the reference moves by at most this (RMS per point,
    // in units of the unit-norm reference) between iterations.
    double tolerance = 1e-10;   // > 0
};

struct GeneralisedProcrustesResult {
    // Mean of the aligned shapes: centroid at the origin, oriented like the
    // first shape. Without scale it keeps the shapes' own units (pixels);
    // with scale it has unit norm.
    Shape2d mean;
    std::vector<Shape2d> aligned;       // input i aligned onto the mean frame
    std::vector<Similarity> transforms; // aligned[i] = transforms[i].apply(shapes[i])
    int iterations = 0;
    bool converged = false;
};

// Iterative generalised Procrustes: centre every shape; take the first as
// the reference, normalised to |x̄| = 1 (the reference only); align all to
// it; re-estimate the mean, fix its orientation to the first reference and
// normalise it; repeat until the reference stops moving.
// Requires: at least 2 shapes of equal size (>= 2 points), finite values,
// valid options (else hf::InvalidArgument).
GeneralisedProcrustesResult generalisedProcrustes(const std::vector<Shape2d>& shapes,
                                                  const GeneralisedProcrustesOptions& options = {});

}  // namespace hf::shape
