// `hierface detail MODEL CORPUS -o OUT`: adds sample-based detail layers
// (lib/model detail_layer.hpp) to a built model: every stride-th training
// frame of the chosen nodes is decoded again at its landmarks, and the fine
// luminance detail its own render misses is stored, quantised, under
// /nodes/<n>/detail. The reconstructor adds it back to the synthesised
// texture wherever a node's parameters are near a stored frame's.
#include "commands.hpp"
#include "common_options.hpp"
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

namespace {

struct DetailCommandOptions {
    std::string model, corpus, out, skipClips;
    LandmarkInput landmarks;
    std::string nodes = kDefaultDetailNodes;
    model::DetailOptions detail;
};

void declare(CLI::App& app, DetailCommandOptions& o)
{
    app.add_option("MODEL", o.model)->required();
    app.add_option("CORPUS", o.corpus)->required();
    addOut(app, o.out, "FILE", "model to write (a copy of MODEL with the detail added; may be MODEL itself)")->required();
    addLandmarkInput(app, o.landmarks, "DIR", "landmarks from DIR/<id>.landmarks (default: the track cache, else dlib)");
    option(app, "--nodes", o.nodes, "LIST",
           "comma list of nodes to give detail, each NAME[:STRIDE[:GAIN]] (its own stride and render strength)");
    option(app, "--stride", o.detail.stride, "N", "keep every N-th training frame");
    option(app, "--sigma", o.detail.highPassSigma, "PX",
           "high-pass: the residual minus its Gaussian blur of this sigma (shape-free px)");
    option(app, "--skip-clips", o.skipClips, "FILE",
           "id list of training clips to store no frames of (to tune the detail weights on them)");
    option(app, "--step", o.detail.step, "G", "grey levels per stored int8 step");
    option(app, "--gain", o.detail.gain, "G", "strength the layers are rendered with (per node: NAME:STRIDE:GAIN)");
}

}  // namespace

int runDetail(int argc, char** argv)
{
    DetailCommandOptions o;
    Parser p("detail", "MODEL CORPUS -o OUT.hface [--landmarks DIR] [--nodes mouth,face:8:1] [--stride 4]",
             "Adds a sample-based detail layer to nodes of a built model: every stride-th training frame is\n"
             "decoded again from CORPUS (the clips the model was built from, found by the ids in its /corpus)\n"
             "at its landmarks, and the high-passed residual between its shape-free luminance and its own\n"
             "render is stored as int8 under /nodes/<node>/detail (docs/file-formats.md). Rendering adds the\n"
             "residual of the stored frame nearest a node's parameters (docs/method.md section 11).");
    if (!p.parse(argc, argv, o)) return 0;
    const std::string &modelPath = o.model, &out = o.out;
    const std::vector<model::DetailRequest> requests = parseDetailNodes(o.nodes, o.detail);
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
    if (!o.skipClips.empty())
        for (const auto& id : readIdList(o.skipClips)) skip.insert(id);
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
    for (const auto& c : findClips(o.corpus)) clips[c.id] = c;

    ProgressBar bar("detail", static_cast<long>(corpus.clipIds.size()), "clips");
    for (size_t c = 0; c < corpus.clipIds.size(); ++c) {
        if (wanted[c].empty()) continue;
        const auto it = clips.find(corpus.clipIds[c]);
        if (it == clips.end())
            throw DataError(withPath(o.corpus, "has no clip " + corpus.clipIds[c] + ", which the model was built from."));
        const std::vector<Landmarks> lm = clipLandmarks(it->second, o.landmarks.landmarks, o.landmarks.predictor);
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
