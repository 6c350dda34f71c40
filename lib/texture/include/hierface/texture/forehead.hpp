// Virtual forehead points for the root node (docs/method.md §5).
//
// iBUG-68's hull ends at the brows, so a raised brow would leave the face
// mask. Each brow point 17..26 is copied and moved "up" (perpendicular to
// the outer-eye-corner line 36→45, away from the mouth) by that side's
// brow-to-eye distance: ‖mean(17..21) − mean(36..41)‖ for the image-left side
// (points 17..21), ‖mean(22..26) − mean(42..47)‖ for the right side. Being
// computed per frame, the forehead moves with the brows and the head.
//
// Thread safety: free function; reentrant.
#pragma once

#include "hierface/core/landmark_scheme.hpp"

#include <Eigen/Core>

namespace hf::texture {

constexpr int kNumVirtualForehead = 10;
// Index of virtual point k (k = 0..9, from brow point 17 + k) in the root's
// extended shape: landmarks 0..67 followed by the virtual points.
constexpr int kFirstVirtualForehead = kNumLandmarks;

using ForeheadPoints = Eigen::Matrix<double, kNumVirtualForehead, 2>;

// Requires points 36 and 45 to differ (else hf::DataError).
ForeheadPoints virtualForehead(const Landmarks& p);

// The 78 × 2 extended shape: p followed by virtualForehead(p).
Eigen::Matrix<double, kNumLandmarks + kNumVirtualForehead, 2> withVirtualForehead(const Landmarks& p);

}  // namespace hf::texture
