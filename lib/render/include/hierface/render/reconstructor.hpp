// Reconstruction of a face image from node parameters (thesis §9.1–9.3,
// docs/method.md §11):
//  1 per node: c → model-frame shape and normalised luminance; the colour
//    look-up row nearest in Y-PCA space (luminance de-normalised with the
//    training mean α, β for the search) gives I, Q and — by default — the
//    α, β that return the luminance to true grey levels (that row's
//    lighting, so colour and brightness come from one real frame);
//  2 texture merge, top-down, shape-free: each node's patch is warped from
//    its mean shape onto its points' place in the root's mean shape, parents
//    first, so brows land on the face, eyes on brows, mouth on lower face;
//  3 parent approximation: the merged Y, I, Q projected through the root's
//    Y/I/Q PCA, each weight clamped to ±clampSd s.d., reconstructed —
//    removes seams and lighting jumps between regions; then (not in the
//    thesis) the fine part of Y the projection dropped — the high-pass of
//    merged − projected, σ = parentDetailSigma — is added back except
//    within a few σ of a child's border: seams and lighting jumps are
//    coarse and stay removed, the children's and the root's own fine
//    texture (lip edges, teeth, eye lids) is no longer projected away;
//  4 shape merge: root mean + each node's displacement (x − x̄) at its
//    points; children override parents unless the parent has
//    shape_over_children (brows over eyes); anchors keep the root's value;
//  4b detail (model/detail_layer.hpp), for nodes whose model has a detail
//    layer: the residual of the stored training frame nearest each node's c,
//    weighted by how near it is, warped like the node's texture and added
//    to the merged luminance after the parent approximation (which would
//    project it away: the root's PCA has no room for it);
//  5 warp from the root's mean shape to the merged shape on an RGBA canvas
//    (alpha = mesh mask incl. the virtual forehead); optional unsharp mask
//    (eq 9.7). The canvas is drawn at the render scale times the model frame's
//    size, so a face pasted into larger or smaller footage is warped from the
//    shape-free texture once, at the size it is shown, instead of rendered
//    at the training size and resampled again by the paste.
// Nodes without input render their mean (c = 0).
//
// Speed: a node whose parameters (and colour) repeat from the last frame —
// always so for nodes without input, like model 2's root — reuses its
// synthesis, colour and texture; the parent approximation then projects
// only the pixels the children changed (exact, see ParentProjection).
//
// The per-frame colour choice (step 1) is separate from composing (2–5) so
// offline callers can smooth the colour trajectories over time
// (inverse-s.d. filter, temporal_filter.hpp) between the two.
//
// Thread safety: a Reconstructor keeps scratch buffers: one per thread.
#pragma once

#include "hierface/core/landmark_scheme.hpp"
#include "hierface/model/speaker_model.hpp"

#include <opencv2/core.hpp>

#include <memory>
#include <vector>

namespace hf::render {

enum class Photometric { LutRow, TrainingMean };

struct ReconstructOptions {
    bool parentApproximation = true;
    double parentClampSd = 2.0;
    // σ (px of the root's frame) of the high-pass that keeps what the parent
    // approximation drops; 0 = the thesis's plain projection.
    double parentDetailSigma = 2.0;
    Photometric photometric = Photometric::LutRow;
    bool unsharp = false;
    double unsharpAlpha = 0.1;   // eq 9.7
    int margin = 24;             // canvas pixels around the root's frame
    // Texture warps (child onto parent, face onto the canvas); the alpha
    // mask is always bilinear. Cubic keeps the detail (piecewise_affine.hpp).
    shape::Interpolation interpolation = shape::Interpolation::Cubic;
    bool detail = true;          // use the nodes' detail layers where the model has them
    double detailGain = 1.0;     // scales every layer's own gain
    double detailNear = 1.2;     // RMS c distance (s.d.) up to which the detail has full weight
    double detailFar = 2.0;      // ... and from which it has none
    // A node keeps the last frame's stored row while its distance is within
    // this factor of the nearest row's: still stretches then do not flicker
    // between near-equal stored frames.
    double detailHysteresis = 1.1;
};

// Which stored detail a node used for the last frame.
struct DetailUse {
    int trainingFrame = -1;      // -1: none (no layer, or detail off)
    double distance = 0.0;       // RMS c distance to it, s.d.
    float weight = 0.0f;         // the weight it was added with (gain included)
};

// One node's colour for one frame: the chosen LUT row's I/Q coefficients
// and α, β (or the training means when the node has no LUT).
struct NodeColour {
    int lutRow = -1;
    Eigen::VectorXf iCoefficients, qCoefficients;
    double alpha = 1.0, beta = 0.0;
};

struct FaceRender {
    cv::Mat rgba;                 // CV_8UC4 RGBA canvas, alpha 255 inside the face
    Landmarks shape;              // the 68 points in canvas pixels
    shape::Shape2d extended;      // 78 points (with the virtual forehead)
};

// The root's mean 68 points on the scale-1 canvas of `options` (the root's
// frame plus the margin), and that canvas: what Reconstructor::meanFaceShape
// and canvasSize give before any render scale, without building one (no
// parent projection, no caches). Requires a model whose root node holds
// every landmark (else hf::InvalidArgument).
Landmarks meanFaceShape(const model::SpeakerModel& model, const ReconstructOptions& options = {});
cv::Size baseCanvasSize(const model::SpeakerModel& model, const ReconstructOptions& options = {});

class Reconstructor {
public:
    // Requires a loaded model (nodes with warps). Throws hf::InvalidArgument.
    Reconstructor(std::shared_ptr<const model::SpeakerModel> model, const ReconstructOptions& options = {});

    const model::SpeakerModel& model() const { return *model_; }
    // The canvas at the current render scale.
    cv::Size canvasSize() const { return canvas_; }

    // Scale of the final warp (step 5): 1 draws the face at the training
    // frames' size; 2 at twice it (e.g. for 720×576 footage of a 360×288
    // model); the canvas is the scale-1 canvas times `scale`, rounded up.
    // Below 1 the texture is low-pass filtered first (no aliasing). Points
    // map pixel centre to pixel centre, as a resize of the scale-1 canvas
    // would (x' = (x + ½)·scale − ½; rescaleLandmarks). Requires
    // 1/16 <= scale <= 16 and finite (else hf::InvalidArgument).
    void setRenderScale(double scale);
    // The same with the canvas exactly `size` (scale-1 canvas → `size` per
    // axis, so other proportions stretch the face): for an output of a
    // given size whose landmarks must be the scale-1 ones rescaled to it.
    // Requires both axis scales within [1/16, 16] (else hf::InvalidArgument).
    void setRenderSize(cv::Size size);
    // The root's mean 68 points on the canvas at scale 1: what the face's
    // rigid points look like before any render scale, for fitting the scale
    // a background needs (render::pasteScale) before rendering.
    Landmarks meanFaceShape() const;

    // params[k] belongs to model().nodes[k]; an empty vector means c = 0.
    // Requires params.size() == nodes and each non-empty size == the node's
    // modes (else hf::InvalidArgument). Non-finite values are the caller's
    // to clamp (hierrecon warns).
    std::vector<NodeColour> chooseColours(const std::vector<Eigen::VectorXd>& params);
    void compose(const std::vector<Eigen::VectorXd>& params, const std::vector<NodeColour>& colours, FaceRender& out);
    // chooseColours + compose, synthesising each node once.
    void render(const std::vector<Eigen::VectorXd>& params, FaceRender& out);
    // Per node, the detail the last synthesised parameters chose.
    const std::vector<DetailUse>& detailUse() const { return detailUse_; }

private:
    // The texture bases are used from the model (single precision, its
    // mapped tables, never copied); the algebra that lets the colour search
    // skip the Y basis: the Y coefficients of α(ḡ + G b_g) + β are
    // α(YG b_g + Yḡ) + β Y1 − Yμ_Y with Y = P_Yᵀ (YG: NodeModel::yOfGrey,
    // which animated nodes have; a node without input that is driven
    // anyway, like model 2's face in a resynthesis, projects G b_g through
    // Y each frame instead: 400 frames of that cost what building YG would).
    struct NodeCache {
        Eigen::VectorXf greyMean, yMean, iMean, qMean;
        Eigen::VectorXf yOfGreyMean, yOfOnes, yOfYMean;  // P_Yᵀḡ, P_Yᵀ1, P_Yᵀμ_Y
        Eigen::VectorXf yLimit, iLimit, qLimit;   // parent clamps (root only)
    };
    // What the last frame computed for a node, reused while its parameters
    // (and colour) repeat — always true of nodes without input (c = 0),
    // like the root of model 2.
    struct NodeMemo {
        Eigen::VectorXd params;      // last c (zeros for "no input")
        bool synthesised = false;    // grey_/shape_/greyCoefficients valid for params
        Eigen::VectorXf greyCoefficients;  // b_g of params
        bool coloured = false;       // colour valid for params
        NodeColour colour;
        bool textured = false;       // yiq valid for params and yiqColour
        NodeColour yiqColour;
        Eigen::VectorXf yiq;         // interleaved Y, I, Q of the node's shape-free patch
        int lutHint = -1;            // last LUT row (seeds the search)
    };
    // The parent approximation needs Pᵀ(x − μ) for the merged texture x.
    // Children only change the root pixels they are pasted on (the set S),
    // so x = x_root + d with d = 0 off S: Pᵀ(x − μ) = Pᵀ(x_root − μ) +
    // P_Sᵀ d_S, the first term kept while the root's own texture repeats.
    struct ParentProjection {
        std::vector<int> pixels;               // S, as indices of the root's mask pixels
        std::vector<cv::Point> where;          // their frame positions
        Eigen::MatrixXf y, i, q;               // the root bases' rows at S
        Eigen::VectorXf rootY, rootI, rootQ;   // Pᵀ(x_root − μ), valid while the root's yiq is
        bool valid = false;
        // Detail kept through it: per root mask pixel (gather order) how much
        // of the dropped high-pass is added back (0 at a child's border);
        // the frame's positions of the mask pixels; the blurred mask that
        // normalises the high-pass's blur near the frame's edge.
        Eigen::VectorXf seamWeight;
        std::vector<cv::Point> maskWhere;
        cv::Mat blurredMask, dropped, droppedBlur;
    };
    // Every node's normalised grey and model-frame shape for `params`
    // (validated) into grey_ / shape_; the colour choice and the merge
    // both work from them.
    void synthesiseAll(const std::vector<Eigen::VectorXd>& params);
    std::vector<NodeColour> coloursOfSynthesised();
    void composeSynthesised(const std::vector<NodeColour>& colours, FaceRender& out);
    void buildParentProjection();
    void approximateThroughParent();
    void keepDroppedDetail();  // texY_ += the seam-weighted high-pass of merged Y − texY_
    void addDetail();
    cv::Size baseCanvas() const;  // the canvas at render scale 1
    std::shared_ptr<const model::SpeakerModel> model_;
    ReconstructOptions options_;
    cv::Size canvas_;                       // at scale_
    Eigen::RowVector2d scale_{1.0, 1.0};    // render scale of step 5 (x, y)
    Eigen::RowVector2d offset_;             // root model frame → canvas at scale 1
    std::vector<int> order_;                // nodes, parents first
    std::vector<std::vector<int>> rootRow_; // per node: its points' rows in the root
    std::vector<int> owner_;                // per root point: node whose displacement it takes (-1 none)
    std::vector<int> ownerRow_;             // that node's row of the point
    std::vector<shape::Shape2d> placement_; // per node: its points in the root's frame
    std::vector<NodeCache> cache_;
    std::vector<NodeMemo> memo_;
    ParentProjection parent_;
    std::vector<DetailUse> detailUse_;
    std::vector<int> detailRow_;            // per node: the layer's row, -1 none
    std::vector<int> detailLast_;           // per node: the row chosen for the last parameters (hysteresis)
    Eigen::VectorXf detailVec_;
    cv::Mat detailPatch_, detailCanvas_;
    std::vector<Eigen::VectorXf> grey_;
    std::vector<shape::Shape2d> shape_;
    // Parent approximation scratch: coefficients, d_S, the result.
    Eigen::VectorXf coefY_, coefI_, coefQ_, deltaY_, deltaI_, deltaQ_, texY_, texI_, texQ_, yiq_;
    cv::Mat merged_, patch_, bgr_, canvasBgr_, canvasMask_, ones_;
    cv::Mat maskF_, bgrF_, blurredMask_;  // the low-pass filter before a render below scale 1
};

}  // namespace hf::render
