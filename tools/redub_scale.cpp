// The size `hierface redub` has hierrecon draw the face at: footage at
// another size than the model's (a 720×576 copy of a GRID clip) gets the
// face drawn once at the size it is pasted at, as `hierface resynth` does
// per frame, instead of drawn at the training size and resampled by the
// paste's similarity (which blurs it when enlarging and aliases it when
// reducing). hierrecon draws one size for the whole stream, so the size is
// the median paste scale over the background's frames with a face.
#include "redub.hpp"

#include "hierface/render/compositor.hpp"
#include "hierface/render/reconstructor.hpp"
#include "hierface/stats/summary.hpp"

#include <algorithm>
#include <cmath>

namespace hf::cli {

cv::Size redubFaceSize(const std::shared_ptr<const model::SpeakerModel>& appearance,
                       const std::vector<Landmarks>& background, bool scaleFit, double* scaleOut)
{
    if (scaleOut) *scaleOut = 1.0;
    if (!scaleFit) return {};
    // Only the mean shape and the canvas are needed: no parent projection.
    render::ReconstructOptions ro;
    ro.parentApproximation = false;
    const render::Reconstructor recon(appearance, ro);
    const Landmarks mean = recon.meanFaceShape();
    render::CompositorOptions co;
    co.scaleFit = true;
    std::vector<double> scales;
    for (const Landmarks& l : background)
        if (l.allFinite()) scales.push_back(render::pasteScale(mean, l, co));
    if (scales.empty()) return {};
    const double s = std::clamp(stats::summarise(scales).upperMedian, kMinRedubFaceScale, kMaxRedubFaceScale);
    if (scaleOut) *scaleOut = s;
    // Within the PDM's own size variation the face is drawn as the model's
    // footage was, so GRID-sized footage is re-dubbed exactly as before.
    if (std::abs(s - 1.0) <= kRedubFaceScaleWithin) return {};
    const cv::Size c = recon.canvasSize();
    return {std::max(1, int(std::lround(c.width * s))), std::max(1, int(std::lround(c.height * s)))};
}

}  // namespace hf::cli
