// Background addition (thesis §9.4, docs/method.md §12): puts a synthetic face
// (RGBA image + its 68-point shape) into a background frame that carries its
// own 68 tracked landmarks.
//
// Per frame:
//  1. Similarity fit (rotation, translation and, by default, scale) of the
//     face shape onto the background landmarks, on stableFitPoints() only,
//     so an open synthetic mouth or a raised brow does not turn or shift the
//     head. Footage at another size than the training clips needs the scale;
//     render the face at pasteScale() first (Reconstructor::setRenderScale)
//     so the paste itself resamples at about 1:1.
//  2. Optional background warp from the background's own landmarks to the
//     fitted face shape (piecewise affine over warpShape(): landmarks 0..59,
//     the virtual forehead and a fixed ring), so the old brows, chin and lips
//     cannot show through the feathered border. A frame whose warp would fold
//     a triangle is not warped (and counted).
//  3. Colour match (optional, `matchColour`): the face's luminance gain and offset and
//     its I/Q offsets are fitted to the footage's skin along the inside of
//     the paste border (after the warp), so a face from the training light
//     takes the footage's brightness, contrast and tint (colour_match.hpp).
//  4. The face, moved by the similarity, is blended over the result with a
//     linear feather: weight = alpha/255 · min(1, d/feather), d the Euclidean
//     distance (face-image pixels) to the nearest pixel outside the mask
//     (alpha = 0, or outside the face image).
//  With a `region` (landmark indices, e.g. the speech-driven mouth node's
//  points) only the convex hull of those points of the face shape is pasted
//  (feathered from the hull's edge inwards) and the warp moves only those
//  landmarks: the footage keeps its own eyes, blinks and brows.
//
// Pixel (x, y) has its centre at coordinates (x, y), as landmarks do.
//
// Thread safety: a Compositor keeps scratch buffers and counters, so one per
// stream/thread; distinct objects are independent. The free functions are
// reentrant.
#pragma once

#include "hierface/core/landmark_scheme.hpp"
#include "hierface/shape/piecewise_affine.hpp"
#include "hierface/shape/shape2d.hpp"
#include "hierface/shape/triangulation.hpp"

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace hf::render {

// Where the colour channels of the background's pixels are (0-based byte
// indices). The remaining byte of a 4-byte pixel (alpha or padding) is warped
// with the background but never replaced by the face.
struct ChannelOrder {
    int r = 2, g = 1, b = 0;
    static ChannelOrder bgr() { return {2, 1, 0}; }
    static ChannelOrder rgb() { return {0, 1, 2}; }
};

// Landmarks used for the similarity fit: the top of the jaw line at the ears
// (0, 16), the nose (27..35) and the eye corners (36, 39, 42, 45). These are
// fixed to the skull: the rest of the jaw line (1..15) swings with the mouth
// (even 1 and 15 move as the mandible turns), brows and lids move with
// expressions and blinks, the mouth with speech.
const std::vector<int>& stableFitPoints();

// Layout of the background-warp mesh points (kWarpPoints rows):
//   0..59   landmarks 0..59. The inner lip points 60..67 are left out: they
//           coincide when the mouth is closed and their triangles flip
//           whenever one mouth opens and the other does not, while the
//           pasted face covers the mouth anyway.
//   60..69  the virtual forehead (hf::texture::virtualForehead).
//   70..77  a fixed ring: the corners and edge midpoints of `ring`, the same
//           in source and target, so the warp is continuous with the
//           unwarped frame outside it.
constexpr int kWarpLandmarks = 60;
constexpr int kWarpRing = 8;
constexpr int kWarpPoints = kWarpLandmarks + 10 + kWarpRing;
using WarpShape = Eigen::Matrix<double, kWarpPoints, 2>;

// Requires points 36 and 45 of p to differ (else hf::DataError).
WarpShape warpShape(const Landmarks& p, const cv::Rect2d& ring);

// The ring both shapes share: the bounding box of the non-ring warp points of
// a and b, grown by margin × its larger side on every side.
cv::Rect2d warpRing(const Landmarks& a, const Landmarks& b, double margin);

// True when a triangle of `triangles` has (near-)zero or negative signed area
// (shape/triangulation.hpp convention) in `from` or in `to`.
bool warpFolds(const WarpShape& from, const WarpShape& to, const shape::Triangulation& triangles);

// The similarity (face-shape pixels -> background pixels) minimising the
// squared distance over `points`. Requires >= 2 distinct valid indices and
// finite shapes (else hf::InvalidArgument).
shape::Similarity fitFaceShape(const Landmarks& faceShape, const Landmarks& background,
                               const std::vector<int>& points, bool withScale);

struct CompositorOptions;

// The scale the similarity fit gives `faceShape` onto `background` over
// o.fitPoints (1 when o.scaleFit is off): the size to render a face at so
// that it is pasted 1:1. Same requirements as fitFaceShape.
double pasteScale(const Landmarks& faceShape, const Landmarks& background, const CompositorOptions& o);

struct CompositorOptions {
    bool warpBackground = true;  // step 2 on/off
    int feather = 10;            // px (face image), >= 0; 0 = hard edge
    bool scaleFit = true;        // fit scale too (false: rotation + translation, the thesis's fit)
    std::vector<int> fitPoints = stableFitPoints();  // >= 2 distinct indices < 68
    double ringMargin = 0.25;    // warp ring margin (fraction of the face box), > 0
    std::vector<int> region;     // iBUG-68 indices pasted (convex hull), >= 3 distinct; empty = whole face mask
    bool matchColour = false;    // step 3 on/off (off: the face keeps the LUT's colours exactly)
    // Weight of the previous frames' colour map in this frame's (exponential
    // smoothing, so the face's light does not flicker with the border's
    // texture), in [0, 1); 0 = each frame on its own.
    double colourSmoothing = 0.5;
    // How the paste reads the face between its pixels: the fitted
    // similarity rarely lands on the pixel grid, and a bilinear read there
    // softens the face once more (about 0.7 of the Laplacian variance at a
    // random offset); Catmull-Rom keeps about 0.87. Identity fits are exact
    // either way.
    shape::Interpolation interpolation = shape::Interpolation::Cubic;
};

// "48-67,31-35,4-12" (commas and/or spaces, ranges inclusive) → indices in
// the order given; "" or "face" → empty (the whole face). Throws
// hf::InvalidArgument naming the bad item (not a number, outside 0..67, a
// repeat, fewer than 3 points).
std::vector<int> parseRegion(const std::string& text);
// The inverse: ranges of consecutive indices joined by commas ("" when empty).
std::string regionText(const std::vector<int>& region);

struct ComposeResult {
    shape::Similarity transform;  // face-image pixels -> background pixels
    Landmarks shape;              // transform applied to the face shape
    bool warped = false;          // the background was warped
    bool folded = false;          // warp requested but skipped: it would fold
    cv::Rect touched;             // only pixels in here may differ from the background
    // The colour map applied (step 3): Y' = colourGain·Y + colourOffset(0),
    // I' = I + colourOffset(1), Q' = Q + colourOffset(2); identity when off.
    double colourGain = 1.0;
    Eigen::Vector3d colourOffset = Eigen::Vector3d::Zero();
};

class Compositor {
public:
    // `warpTriangles` indexes warpShape() rows and must be positively
    // oriented (triangulation.hpp); empty = Delaunay of the first warped
    // frame's background warp shape, then kept. Throws hf::InvalidArgument
    // for bad options or out-of-range indices.
    explicit Compositor(const CompositorOptions& options = {}, shape::Triangulation warpTriangles = {});

    // Throws hf::InvalidArgument for bad options (the mesh is kept).
    void setOptions(const CompositorOptions& options);
    const CompositorOptions& options() const { return opt_; }

    // Requires: background CV_8UC3 or CV_8UC4, non-empty; faceRgba CV_8UC4
    // (R, G, B, A), non-empty; finite landmarks; `order` three distinct
    // indices below background.channels(); `out` not sharing memory with
    // background. Else hf::InvalidArgument (hf::DataError for landmarks
    // with coincident outer eye corners).
    // Ensures: out has background's size and type; pixels outside
    // result.touched equal the background's. Allocates only when the sizes
    // of the images change.
    // `opacity` in [0, 1] (clamped) fades the whole result, warp included,
    // into the background: out = opacity·composite + (1 − opacity)·background
    // (a face fading out before a head turn the model cannot follow).
    ComposeResult compose(const cv::Mat& background, const Landmarks& backgroundLandmarks,
                          const cv::Mat& faceRgba, const Landmarks& faceShape, cv::Mat& out,
                          ChannelOrder order = ChannelOrder::bgr(), double opacity = 1.0);

    const shape::Triangulation& warpTriangles() const { return triangles_; }
    std::int64_t frames() const { return frames_; }
    std::int64_t foldedFrames() const { return folded_; }

private:
    // Step 3: fits (and smooths) the colour map on `face` against `out`
    // and writes the mapped face into matchedFace_.
    void matchColour(const cv::Mat& face, const Landmarks& faceShape, const shape::Similarity& faceToOut,
                     const cv::Mat& out, ChannelOrder order);

    CompositorOptions opt_;
    shape::Triangulation triangles_;
    std::int64_t frames_ = 0, folded_ = 0;
    // Scratch reused across frames (see compositor_kernels.hpp).
    cv::Mat alpha_, mask_, dist_, premultiplied_;
    cv::Mat regionFace_, regionMask_, regionAlpha_;  // region: the face with alpha cut to the hull
    cv::Mat matchMask_, matchDist_, matchedFace_;    // colour match scratch and its result
    bool colourValid_ = false;                       // colourGain_/colourOffset_ hold a smoothed map
    double colourGain_ = 1.0;
    Eigen::Vector3d colourOffset_ = Eigen::Vector3d::Zero();
};

}  // namespace hf::render
