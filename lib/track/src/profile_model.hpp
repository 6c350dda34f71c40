// Internal: square grey-level profiles (thesis §4.3.2) sampled from a
// prepared frame, and the global profile model built from them.
#pragma once

#include "hierface/stats/pca.hpp"

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace hf::track::detail {

// A frame ready for sampling: float grey levels, optionally smoothed, with
// a replicated border so patches near the edge need no per-pixel checks.
// Reuses its buffers between frames of one size.
class ProfileFrame {
public:
    // Requires gray CV_8UC1 (checked by the caller); halfPatch >= 0.
    void prepare(const cv::Mat& gray, double smoothing, int halfPatch);

    int width() const { return width_; }
    int height() const { return height_; }

    // Samples one r × r patch (r = 2 halfPatch + 1, raster order) per point
    // of xy (x0, y0, x1, y1, ...) by bilinear interpolation into `out`
    // (n r² values). A patch's pixels share the fractional offset of its
    // centre, so one set of four weights serves the whole patch. Returns
    // false, leaving `out` unspecified, when a patch leaves the padded frame
    // or a coordinate is not finite. No allocation.
    bool sample(const double* xy, int n, float* out) const;

private:
    cv::Mat scratch_, smoothed_, padded_;  // CV_32F
    int width_ = 0, height_ = 0, half_ = 0, pad_ = 0;
};

// Zero mean, unit variance over the whole vector (a constant vector
// becomes all zeros). No allocation.
void normaliseProfile(Eigen::Ref<Eigen::VectorXf> p);

// The residual energy of p outside the profile model (eq. 4.16):
// E = |p − p̄|² − |Pᵀ(p − p̄)|², using caller-owned buffers d (D) and b (t).
double profileResidual(const Eigen::VectorXf& p, const Eigen::VectorXf& mean, const Eigen::MatrixXf& basis,
                       Eigen::VectorXf& d, Eigen::VectorXf& b);

}  // namespace hf::track::detail
