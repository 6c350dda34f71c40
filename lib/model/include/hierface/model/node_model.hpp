// One node of the hierarchical model (thesis §3.1, §4.6–4.7; docs/method.md §5):
// its point set, mesh and shape-free frame, and the six models
//   PDM · appearance (shape part, luminance part) · Y PCA · I PCA · Q PCA
// plus, per training frame, the colour LUT row and appearance parameters c.
//
// Shapes: a node's points index the EXTENDED shape (extendedShape below:
// iBUG-68 points 0..67, then the virtual forehead points 68..77 of the root).
// PDM shapes are aligned by translation + rotation only, in pixels.
// Textures: the shape-free frame is the PDM mean placed by
// shape::fitReferenceFrame; `reference` holds it in frame coordinates.
// Luminance g (n mask pixels, 0..255) is normalised as (g − β)/α (§3).
//
// Loading reads the small parts; the texture bases, colour tables,
// training parameters and detail residuals are mapped from the file when
// first used (texture_model.hpp, colour_lut.hpp), so what a pipeline never
// uses is never read.
//
// Thread safety: immutable after build/load; const methods are reentrant
// (per-call scratch only).
#pragma once

#include "hierface/core/landmark_scheme.hpp"
#include "hierface/io/model_file_fwd.hpp"
#include "hierface/model/appearance_model.hpp"
#include "hierface/model/colour_lut.hpp"
#include "hierface/model/detail_layer.hpp"
#include "hierface/model/mode_meaning.hpp"
#include "hierface/model/texture_model.hpp"
#include "hierface/shape/pdm.hpp"
#include "hierface/shape/piecewise_affine.hpp"
#include "hierface/stats/pca.hpp"

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

namespace hf::model {

constexpr int kExtendedPoints = kNumLandmarks + 10;  // + virtual forehead

// Landmarks followed by the virtual forehead points (texture/forehead.hpp).
shape::Shape2d extendedShape(const Landmarks& p);

// Rows `indices` of `shape`.
shape::Shape2d selectPoints(const shape::Shape2d& shape, const std::vector<int>& indices);

// Result of analysing one frame with a node.
struct NodeAnalysis {
    Eigen::VectorXd c;        // appearance parameters
    Eigen::VectorXd bx, bg;   // PDM and GLM parameters (unclamped projections)
    shape::Similarity pose;   // model frame (centred PDM shapes) -> image
    double alpha = 1.0, beta = 0.0;  // the frame's photometric normalisation
    Eigen::VectorXf y, i, q;  // the frame's shape-free channels (n mask pixels)
};

// A node's output for parameters c, in its shape-free frame.
struct NodeSynthesis {
    shape::Shape2d shape;     // model-frame shape (centred, like PDM shapes)
    Eigen::VectorXd grey;     // normalised luminance (n)
};

struct NodeModel {
    std::string name;
    int parent = -1;                 // index in SpeakerModel::nodes, -1 = root
    std::vector<int> children;
    std::vector<int> points;         // extended-shape indices
    std::vector<int> anchors;        // subset of points
    bool animated = true;            // false for "dumb" nodes (root, nodes with children)

    shape::Pdm pdm;
    shape::Shape2d reference;        // PDM mean in shape-free frame coordinates
    shape::Triangulation triangles;  // over `reference` (stored in the model)
    cv::Size frameSize;
    std::shared_ptr<const shape::PiecewiseAffineWarp> warp;  // from the three above

    Eigen::VectorXd greyReference;   // ḡ of the photometric normalisation (unit, zero mean)
    TextureModel grey;               // GLM of normalised luminance
    double alphaMean = 1.0, betaMean = 0.0;  // training means of α and β
    AppearanceModel appearance;
    TextureModel y, i, q;            // raw shape-free channel models (0..255 units)
    ColourLut lut;                   // per training frame (rows as SpeakerModel::frames)
    io::LazyTable<float> trainingParamsTable;  // rows as lut: each training frame's c (see trainingParams())
    DetailLayer detail;              // optional (hierface detail): residuals of some training frames
    std::vector<ModeMeaning> meanings;

    // P_Yᵀ P_g (k_Y × k_g): the Y coefficients of a grey-level variation,
    // which lets the colour search skip the Y basis (render/reconstructor.hpp).
    // Animated nodes only (empty for the others), computed on first use
    // (deriveYOfGrey sets that up after build or load; a derived table
    // the file does not store).
    io::LazyTable<float> yOfGreyTable;
    const io::FloatTable& yOfGrey() const { return yOfGreyTable.get(); }
    void deriveYOfGrey();

    int pixels() const { return warp ? warp->pixelCount() : 0; }
    // Each training frame's c (frames × modes, row-major; empty when the
    // model has none). Fetched on first use (hf::FormatError when damaged).
    const io::FloatTable& trainingParams() const { return trainingParamsTable.get(); }

    // Builds `warp` from reference/triangles/frameSize (after load or build).
    void prepareWarp();

    // Shape-free Y, I, Q of a BGR frame (CV_8UC3) at the node's points of
    // `extended`; then PDM/GLM projection and c. Throws hf::DataError when
    // the frame does not resemble the model (α ≤ 0).
    // `interpolation`: how the frame is sampled (the model is trained
    // bilinear; the detail builder samples cubic to keep the fine detail).
    NodeAnalysis analyse(const cv::Mat& bgr, const shape::Shape2d& extended,
                         shape::Interpolation interpolation = shape::Interpolation::Bilinear) const;

    // c → model-frame shape and normalised luminance (no clamping).
    NodeSynthesis synthesise(const Eigen::Ref<const Eigen::VectorXd>& c) const;

    // Luminance in 0..255 from a normalised one: α g + β.
    Eigen::VectorXf denormalise(const Eigen::VectorXd& grey, double alpha, double beta) const;

    // Colour shape-free patch (CV_8UC3 BGR, frameSize, 0 outside the mask)
    // for parameters c: luminance de-normalised with the training means,
    // I and Q from the LUT row nearest in Y-PCA space (rows empty: the I/Q
    // PCA means). Also returns the shape in frame coordinates (the model
    // shape moved onto the reference's centroid) when `shapeOut`.
    cv::Mat renderShapeFree(const Eigen::Ref<const Eigen::VectorXd>& c, shape::Shape2d* shapeOut = nullptr) const;

    void save(io::ModelWriter& writer, const std::string& group) const;
    static NodeModel load(const io::ModelReader& reader, const std::string& group);
};

}  // namespace hf::model
