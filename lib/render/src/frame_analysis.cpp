#include "hierface/render/frame_analysis.hpp"

#include "hierface/render/footage_scale.hpp"

namespace hf::render {

FrameAnalysis analyseFrame(Reconstructor& recon, const cv::Mat& bgr, const Landmarks& points, double scale,
                           const FrameAnalysisOptions& options)
{
    const model::SpeakerModel& model = recon.model();
    cv::Mat analysed;
    Landmarks analysedPoints;
    toModelScale(bgr, points, scale, analysed, analysedPoints);
    const shape::Shape2d ext = model::extendedShape(analysedPoints);
    const size_t nodes = model.nodes.size();
    FrameAnalysis out;
    out.c.resize(nodes);
    std::vector<double> ownAlpha(nodes), ownBeta(nodes);  // the frame's own photometric normalisation
    for (size_t k = 0; k < nodes; ++k) {
        const model::NodeAnalysis a = model.nodes[k].analyse(analysed, ext, model.sampling);
        if (!options.meanFace) out.c[k] = a.c;
        ownAlpha[k] = a.alpha;
        ownBeta[k] = a.beta;
    }
    out.colours = recon.chooseColours(out.c);
    if (options.ownPhotometric)
        for (size_t k = 0; k < nodes; ++k) {
            out.colours[k].alpha = ownAlpha[k];
            out.colours[k].beta = ownBeta[k];
        }
    return out;
}

}  // namespace hf::render
