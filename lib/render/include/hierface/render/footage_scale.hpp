// Footage at another size than the model's training clips (issue 12): the
// appearance analysis takes the landmarks' shape parameters without a scale
// (the PDM's pose is rotation and translation, as the thesis's), so a smaller
// face reads as a different, narrower shape, and it samples one footage pixel
// per model pixel (bilinear, no prefilter), so a larger face aliases its fine
// texture. Bringing the frame to the model's scale first (area averaging when
// reducing, bicubic when enlarging) keeps the analysis what it is on
// training-sized footage; rendering back at the footage's size is
// Reconstructor::setRenderScale's job.
//
// Thread safety: pure function.
#pragma once

#include "hierface/core/landmark_scheme.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace hf::render {

struct CompositorOptions;

// The render scales a face may be drawn at (Reconstructor::setRenderScale,
// hierrecon width/height, hierface redub): beyond them the canvas is either
// a few pixels or larger than any footage.
constexpr double kMinRenderScale = 1.0 / 16, kMaxRenderScale = 16.0;
// False for NaN.
inline bool renderScaleInRange(double s) { return s >= kMinRenderScale && s <= kMaxRenderScale; }

// Footage whose face is within this fraction of the model's size is analysed
// as it is: the PDM's own size variation covers it.
constexpr double kAnalyseAsIsWithin = 0.1;

// `frame` and its `points` at 1/scale of their size when |scale − 1| >
// kAnalyseAsIsWithin (points mapped pixel centre to pixel centre), else
// `frame` itself (shared, not copied) and `points`. `scale` is the face's
// size in the footage over its size in the model (render::pasteScale of the
// model's mean face). Requires a non-empty frame and a finite scale > 0
// (else hf::InvalidArgument).
void toModelScale(const cv::Mat& frame, const Landmarks& points, double scale, cv::Mat& outFrame, Landmarks& outPoints);

// The size to draw the face at for a whole stream pasted onto `background`
// (one entry per frame, NaN rows without a face): hierrecon draws one size
// for a stream, so it is `canvas` times the median paste scale (pasteScale of
// `meanFace`, Reconstructor::meanFaceShape, onto each frame with a face),
// clamped to the render-scale range; 0×0 (the canvas as it is) when no frame
// has a face or the scale is within kAnalyseAsIsWithin of 1, so footage of
// the model's own size renders exactly as the training clips did.
// *scaleOut (if given) receives the clamped median scale (1 without faces).
cv::Size streamFaceSize(const Landmarks& meanFace, cv::Size canvas, const std::vector<Landmarks>& background,
                        const CompositorOptions& options, double* scaleOut = nullptr);

}  // namespace hf::render
