// Piecewise-affine warp between a fixed reference (mean) shape and any target
// shape sharing its triangle mesh: the shape-normalisation step of the
// appearance model (thesis §4.1.2, Cootes' AAM "shape-free patch").
//
// Built once per reference shape + triangulation: for every pixel of a W x H
// reference frame whose centre (x, y) lies inside the mesh, the map stores
// the triangle index and barycentric coordinates. sample() then pulls an
// image into that frame for any target shape; render() pushes a patch back
// out onto an image at a target shape.
//
// Pixel (x, y) has its centre at coordinates (x, y), the convention of the
// landmarks. Supported images: CV_8UC1, CV_8UC3, CV_32FC1, CV_32FC3 (8-bit
// results are rounded and saturated).
//
// Thread safety: immutable after construction; all methods are const and may
// run concurrently on distinct outputs.
#pragma once

#include "hierface/shape/shape2d.hpp"
#include "hierface/shape/triangulation.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace hf::shape {

// A reference frame just big enough for a shape: the shape translated so its
// bounding box starts at (margin, margin), and the frame size that leaves
// `margin` pixels beyond its far edge. Requires margin >= 0 and a non-empty,
// finite shape (else hf::InvalidArgument).
struct ReferenceFrame {
    Shape2d shape;
    cv::Size size;
};
ReferenceFrame fitReferenceFrame(const Shape2d& shape, int margin = 1);

// How sample() and render() read between pixels. Bilinear is what the
// model was trained with; Cubic (Catmull-Rom, Keys a = -0.5, 4 × 4 taps)
// keeps far more of the fine detail through a chain of warps (four bilinear
// resamplings at random sub-pixel offsets keep about 26 % of a GRID mouth's
// Laplacian variance, four cubic ones 58 %), at about three times the cost.
// Cubic can overshoot at edges; 8-bit results saturate.
enum class Interpolation { Bilinear, Cubic };
// "bilinear" / "cubic", as the CLI and model files spell them; parse returns
// false (and leaves `out`) for any other text.
const char* interpolationName(Interpolation interpolation);
bool parseInterpolation(const std::string& text, Interpolation& out);

class PiecewiseAffineWarp {
public:
    // Requires: frame.width, frame.height > 0; every index of `triangles` a
    // row of `reference`; every triangle of non-zero area in `reference`;
    // reference finite. Else hf::InvalidArgument.
    // Ensures: mask() marks the pixels whose centres fall inside the mesh and
    // the frame (a pixel on a shared edge belongs to the first triangle).
    PiecewiseAffineWarp(const Shape2d& reference, Triangulation triangles, cv::Size frame);

    const Shape2d& reference() const { return reference_; }
    const Triangulation& triangles() const { return triangles_; }
    cv::Size frameSize() const { return frame_; }
    // CV_8UC1, frame-sized, 255 inside the mesh, 0 elsewhere.
    const cv::Mat& mask() const { return mask_; }
    // Number of pixels inside the mask.
    int pixelCount() const { return static_cast<int>(entries_.size()); }

    // Shape-free patch: patch(p) = image(W_t(p)) for every mask pixel p, where
    // W_t maps each reference triangle affinely onto the target's; bilinear,
    // positions outside `image` clamp to its border.
    // Requires: image non-empty, of a supported type; target.rows() ==
    // reference().rows(), finite. Else hf::InvalidArgument.
    // Ensures: patch is frameSize(), image.type(); 0 outside mask().
    void sample(const cv::Mat& image, const Shape2d& target, cv::Mat& patch,
                Interpolation interpolation = Interpolation::Bilinear) const;
    cv::Mat sample(const cv::Mat& image, const Shape2d& target,
                   Interpolation interpolation = Interpolation::Bilinear) const;

    // Inverse warp: every pixel of `out` whose centre lies in a target
    // triangle gets the patch, bilinearly sampled at the reference position
    // (only mask pixels contribute; weights renormalise at the mesh border so
    // the outside zeros never bleed in). Other pixels of `out` are untouched,
    // which composites the face onto whatever `out` held. Cubic reads its
    // 4 × 4 taps where they all lie in the mask and falls back to the
    // renormalised bilinear read near the mesh border.
    // Requires: patch is frameSize() and of a supported type; out non-empty,
    // of patch.type(); target as for sample(). Else hf::InvalidArgument.
    void render(const cv::Mat& patch, const Shape2d& target, cv::Mat& out,
                Interpolation interpolation = Interpolation::Bilinear) const;

    // The mask pixels of a frameSize() patch in raster order, channels
    // interleaved, as a vector of pixelCount() * channels floats; and back
    // (pixels outside the mask set to 0). Requires the patch size / vector
    // length to match (else hf::InvalidArgument).
    Eigen::VectorXf gather(const cv::Mat& patch) const;
    cv::Mat scatter(const Eigen::Ref<const Eigen::VectorXf>& v, int type) const;

private:
    // One mask pixel: where it lives in the frame, which triangle holds it,
    // and its barycentric coordinates (b0 = 1 - b1 - b2).
    struct Entry {
        std::int32_t x, y, tri;
        float b1, b2;
    };

    void checkTarget(const Shape2d& target) const;

    Shape2d reference_;
    Triangulation triangles_;
    cv::Size frame_;
    cv::Mat mask_;
    std::vector<Entry> entries_;
};

}  // namespace hf::shape
