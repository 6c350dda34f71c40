// `hierface detail MODEL CORPUS -o OUT`: adds sample-based detail layers
// (lib/model detail_layer.hpp) to a built model: every stride-th training
// frame of the chosen nodes is decoded again at its landmarks, and the fine
// luminance detail its own render misses is stored, quantised, under
// /nodes/<n>/detail. The reconstructor adds it back to the synthesised
// texture wherever a node's parameters are near a stored frame's.
#include "cli.hpp"
#include "commands.hpp"
#include "detail_stage.hpp"
#include "model_input.hpp"
#include "video_output.hpp"

#include "hierface/core/corpus.hpp"
#include "hierface/core/error.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/core/text.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/model/detail_builder.hpp"
#include "hierface/track/landmark_tracker.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>

namespace fsys = std::filesystem;

namespace hf::cli {

int runDetail(int argc, char** argv)
{
    ArgParser p("detail", "MODEL CORPUS -o OUT.hface [--landmarks DIR] [--nodes mouth,face:8:1] [--stride 4]",
                "Adds a sample-based detail layer to nodes of a built model: every stride-th training frame is\n"
                "decoded again from CORPUS (the clips the model was built from, found by the ids in its /corpus)\n"
                "at its landmarks, and the high-passed residual between its shape-free luminance and its own\n"
                "render is stored as int8 under /nodes/<node>/detail (docs/file-formats.md). Rendering adds the\n"
                "residual of the stored frame nearest a node's parameters (docs/method.md section 11).");
    p.option("out", "FILE", "model to write (a copy of MODEL with the detail added; may be MODEL itself)");
    p.option("landmarks", "DIR", "landmarks from DIR/<id>.landmarks (default: the track cache, else dlib)");
    p.option("predictor", "FILE", "dlib 68-point shape predictor for a clip without landmarks", track::kDefaultPredictorPath);
    p.option("nodes", "LIST", "comma list of nodes to give detail, each NAME[:STRIDE[:GAIN]] (its own stride and render strength)",
             kDefaultDetailNodes);
    p.option("stride", "N", "keep every N-th training frame", std::to_string(model::DetailOptions{}.stride));
    p.option("sigma", "PX", "high-pass: the residual minus its Gaussian blur of this sigma (shape-free px)",
             shortNumber(model::DetailOptions{}.highPassSigma));
    p.option("skip-clips", "FILE", "id list of training clips to store no frames of (to tune the detail weights on them)");
    p.option("step", "G", "grey levels per stored int8 step", shortNumber(model::DetailOptions{}.step));
    p.option("gain", "G", "strength the layers are rendered with (per node: NAME:STRIDE:GAIN)", shortNumber(model::DetailOptions{}.gain));
    p.positionals(2, 2);
    if (!p.parse(argc, argv)) return 0;
    if (!p.has("out")) throw UsageError("-o OUT.hface is required");
    model::DetailOptions opt;
    opt.stride = p.getInt("stride");
    opt.highPassSigma = p.getDouble("sigma");
    opt.step = p.getDouble("step");
    opt.gain = p.getDouble("gain");
    const std::string modelPath = p.args()[0], out = p.get("out");
    const std::vector<model::DetailRequest> requests = parseDetailNodes(p.get("nodes"), opt);
    const auto t0 = std::chrono::steady_clock::now();
    const auto m = loadAppearanceModel(modelPath);
    std::vector<std::unique_ptr<model::DetailBuilder>> builders;
    std::vector<const model::NodeModel*> nodes;
    for (const auto& r : requests) {
        nodes.push_back(selectNodes(*m, r.node, modelPath).front());
        builders.push_back(std::make_unique<model::DetailBuilder>(*nodes.back(), r.options));
    }

    // Training frames by clip and video frame index.
    const auto& corpus = m->corpus;
    std::vector<std::map<int, int>> wanted(corpus.clipIds.size());
    std::set<std::string> skip;
    if (p.has("skip-clips"))
        for (const auto& id : readIdList(p.get("skip-clips"))) skip.insert(id);
    for (size_t j = 0; j < corpus.frameClip.size(); ++j) {
        const size_t c = static_cast<size_t>(corpus.frameClip[j]);
        if (skip.count(corpus.clipIds[c])) continue;
        for (const auto& b : builders)
            if (b->wants(static_cast<int>(j))) {
                wanted[c][corpus.frameIndex[j]] = static_cast<int>(j);
                break;
            }
    }
    std::map<std::string, ClipEntry> clips;
    for (const auto& c : findClips(p.args()[1])) clips[c.id] = c;

    ProgressBar bar("detail", static_cast<long>(corpus.clipIds.size()), "clips");
    for (size_t c = 0; c < corpus.clipIds.size(); ++c) {
        if (wanted[c].empty()) continue;
        const auto it = clips.find(corpus.clipIds[c]);
        if (it == clips.end())
            throw DataError(withPath(p.args()[1], "has no clip " + corpus.clipIds[c] + ", which the model was built from."));
        const std::vector<Landmarks> lm = clipLandmarks(it->second, p.get("landmarks"), p.get("predictor"));
        gst::VideoReader reader(it->second.videoPath);
        cv::Mat bgr;
        double pts = 0;
        for (int f = 0; reader.next(bgr, pts); ++f) {
            const auto w = wanted[c].find(f);
            if (w == wanted[c].end() || static_cast<size_t>(f) >= lm.size() || !lm[static_cast<size_t>(f)].allFinite()) continue;
            const shape::Shape2d ext = model::extendedShape(lm[static_cast<size_t>(f)]);
            for (auto& b : builders)
                if (b->wants(w->second)) b->add(w->second, bgr, ext);
        }
        bar.update(static_cast<long>(c + 1));
    }
    bar.finish();

    copyModelFile(modelPath, out);
    io::ModelWriter w = io::ModelWriter::update(out);
    for (size_t k = 0; k < nodes.size(); ++k) {
        const model::DetailLayer layer = builders[k]->finish();
        layer.save(w, "/nodes/" + nodes[k]->name + "/detail");
        printDetailLayer(nodes[k]->name, layer, builders[k]->skipped());
    }
    w.commit();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("detail: %s in %.1f s\n", out.c_str(), wall);
    return 0;
}

}  // namespace hf::cli
