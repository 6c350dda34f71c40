// Model build stages 1 and 2: the training shapes and each node's mesh.
#include "build_stages.hpp"

#include "hierface/core/error.hpp"
#include "hierface/shape/triangulation.hpp"

namespace hf::model::detail {

std::vector<ShapeRow> collectShapes(const std::vector<TrainingClip>& clips, const BuildOptions& options,
                                    CorpusSummary& corpus, BuildReport& report)
{
    std::vector<ShapeRow> rows;
    for (size_t c = 0; c < clips.size(); ++c) {
        const LandmarkTrack& t = clips[c].track;
        if (c == 0) {
            corpus.width = t.width;
            corpus.height = t.height;
            corpus.fps = t.fpsDen > 0 ? double(t.fpsNum) / t.fpsDen : 25.0;
        }
        for (size_t f = 0; f < t.frames.size(); ++f) {
            const LandmarkFrame& lf = t.frames[f];
            if (!lf.hasFace() || !lf.points.allFinite()) {
                ++report.framesNoFace;
                continue;
            }
            if (lf.confidence < options.minConfidence) {
                ++report.framesSkipped;
                continue;
            }
            try {
                rows.push_back({static_cast<int>(c), static_cast<int>(f), extendedShape(lf.points)});
            } catch (const DataError&) {
                ++report.framesSkipped;  // eye corners coincide: not a usable face
            }
        }
    }
    if (rows.size() < 3)
        throw DataError("only " + std::to_string(rows.size()) + " frames with a face were found in " +
                        std::to_string(clips.size()) + " clip(s); a model needs at least 3.");
    return rows;
}

std::vector<NodeWork> prepareMeshes(const texture::Layout& layout, const std::vector<ShapeRow>& rows,
                                    const shape::PdmOptions& pdm, const std::string& scratchDir)
{
    std::vector<NodeWork> work(layout.nodes.size());
    for (size_t k = 0; k < work.size(); ++k) {
        NodeWork& w = work[k];
        const texture::LayoutNode& ln = layout.nodes[k];
        w.layout = &ln;
        NodeModel& n = w.model;
        n.name = ln.name;
        n.parent = ln.parent;
        n.children = ln.children;
        n.points = ln.points;
        if (ln.virtualForehead)
            for (int v = 0; v < 10; ++v) n.points.push_back(kNumLandmarks + v);
        n.anchors = ln.anchors;
        n.animated = ln.animated;
        std::vector<shape::Shape2d> shapes;
        shapes.reserve(rows.size());
        for (const ShapeRow& r : rows) shapes.push_back(selectPoints(r.ext, n.points));
        const shape::Pdm prelim = shape::Pdm::train(shapes, pdm);
        const shape::ReferenceFrame rf = shape::fitReferenceFrame(prelim.meanShape(), 1);
        n.reference = rf.shape;
        n.frameSize = rf.size;
        try {
            n.triangles = shape::delaunay(rf.shape);
            n.prepareWarp();
        } catch (const InvalidArgument& e) {
            throw DataError("node " + n.name + ": its mean shape cannot be meshed (" + e.what() +
                            "); check the layout's points and the landmark files.");
        }
        if (n.pixels() < 4) throw DataError("node " + n.name + " covers only " + std::to_string(n.pixels()) + " pixels.");
        w.spill = std::make_unique<PatchSpill>(scratchDir, static_cast<std::size_t>(n.pixels()) * 3);
    }
    return work;
}

}  // namespace hf::model::detail
