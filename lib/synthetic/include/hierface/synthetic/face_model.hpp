// The synthetic speaker's geometry: a frontal iBUG-68 mean shape laid out
// for a 360x288 frame (face about 146 px wide, like GRID's s1) and a small
// set of interpretable deformations. Landmarks are computed, never
// estimated, so they are the exact ground truth for every later stage.
#pragma once

#include "hierface/core/landmark_scheme.hpp"

#include <Eigen/Core>

namespace hf::synthetic {

// Rigid head pose: rotation about FaceModel::pivot() then translation.
struct FacePose {
    double tx = 0.0;      // pixels, + = image right
    double ty = 0.0;      // pixels, + = down
    double rotDeg = 0.0;  // degrees, + = clockwise on screen
};

// Per-frame drive of the face. Ranges are the ones the drive generators
// produce; values outside are clamped by FaceModel::shape().
struct FaceParams {
    double open = 0.0;        // mouth opening, 0 closed .. 1 wide (18 px inner gap)
    double width = 0.0;       // mouth width, -1 narrow .. 1 spread (+-11 %)
    double round = 0.0;       // lip rounding / protrusion, 0 .. 1
    double eyeClose[2] = {0.0, 0.0};   // image-left, image-right eye; 1 = shut
    double browRaise[2] = {0.0, 0.0};  // image-left, image-right brow; 1 = 7 px up
    FacePose pose;
};

// Immutable after construction; all methods are const and thread-safe.
class FaceModel {
public:
    FaceModel();

    // The neutral frontal shape (mouth closed, eyes open, pose zero).
    const Landmarks& meanShape() const { return mean_; }

    // Non-rigid deformation only (pose ignored).
    Landmarks deform(const FaceParams& p) const;

    // deform() followed by the rigid pose: the ground-truth landmarks.
    Landmarks shape(const FaceParams& p) const;

    // Chin drop in pixels that follows the mouth opening.
    static double jawDrop(double open);

    // Centre of the head rotation (between the eyes and the mouth).
    Eigen::Vector2d pivot() const { return pivot_; }

    // The 2x3 affine map pose-zero -> posed frame, as used by the renderer
    // to move rigid texture layers with the head.
    Eigen::Matrix<double, 2, 3> poseMatrix(const FacePose& pose) const;

    // Points a forehead/hairline polygon passes through in pose-zero
    // coordinates: from above point 16 over the top to above point 0.
    const Eigen::Matrix<double, Eigen::Dynamic, 2>& foreheadArc() const { return forehead_; }

private:
    Landmarks mean_;
    Eigen::Vector2d pivot_;
    Eigen::Matrix<double, Eigen::Dynamic, 2> forehead_;
};

// Applies a 2x3 affine map to every row of `pts`.
Eigen::Matrix<double, Eigen::Dynamic, 2> transformPoints(const Eigen::Matrix<double, 2, 3>& a,
                                                          const Eigen::Matrix<double, Eigen::Dynamic, 2>& pts);

}  // namespace hf::synthetic
