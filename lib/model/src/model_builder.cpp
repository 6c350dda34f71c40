// Training of every node of a layout (docs/method.md §2–§6): the stages in
// order (build_stages.hpp), each timed in the report.
#include "hierface/model/model_builder.hpp"

#include "build_stages.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iterator>
#include <thread>

namespace hf::model {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0)
{
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

int clampThreads(int t)
{
    const unsigned hw = std::thread::hardware_concurrency();
    return std::max(1, std::min(t, hw ? static_cast<int>(hw) : t));
}

// The layout's text as stored in the model: a built-in layout's, else the file's.
std::string layoutText(const std::string& layout)
{
    if (layout == "model1" || layout == "model2") return texture::builtinLayoutText(layout);
    std::ifstream in(layout);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// Moves the trained nodes into the model, warning about nodes whose energy
// needs nearly as many grey-level modes as there are frames.
void collectNodes(std::vector<detail::NodeWork>& work, std::int64_t frames, double energy, SpeakerModel& model,
                  BuildReport& report)
{
    for (auto& w : work) {
        const int needed = w.model.grey.modes();
        if (needed >= frames - 1)
            report.warnings.push_back("node " + w.model.name + ": energy " + std::to_string(energy) + " needs " +
                                      std::to_string(needed) + " grey-level modes from " + std::to_string(frames) +
                                      " frames; more training frames would give a better model");
        model.nodes.push_back(std::move(w.model));
    }
}

}  // namespace

void BuildOptions::validate() const
{
    if (!(energy > 0.0 && energy <= 1.0)) throw InvalidArgument("--energy must be in (0, 1], got " + std::to_string(energy) + ".");
    if (blockSize < 2) throw InvalidArgument("the PCA block size must be at least 2.");
    if (maxWorkingModes < 1) throw InvalidArgument("the PCA working-mode cap must be at least 1.");
    if (!(workingEnergy >= energy && workingEnergy <= 1.0))
        throw InvalidArgument("the PCA working energy must lie between --energy and 1.");
    if (threads < 1) throw InvalidArgument("--threads must be at least 1.");
    if (minConfidence < 0.0 || minConfidence > 1.0) throw InvalidArgument("--min-confidence must be in [0, 1].");
}

SpeakerModel buildSpeakerModel(const std::vector<TrainingClip>& clips, FrameSource& frames, const BuildOptions& options,
                               const Progress& progress, BuildReport* reportOut)
{
    using namespace detail;
    options.validate();
    if (clips.empty()) throw InvalidArgument("no training clips were given.");
    BuildReport report;
    const int threads = clampThreads(options.threads);
    SpeakerModel model;
    model.energy = options.energy;
    model.sampling = options.sampling;
    model.layout = texture::resolveLayout(options.layout);
    model.layoutText = layoutText(options.layout);
    std::vector<const DetailRequest*> detailOf(model.layout.nodes.size(), nullptr);
    for (const DetailRequest& d : options.detail) {
        d.options.validate();
        const auto it = std::find_if(model.layout.nodes.begin(), model.layout.nodes.end(),
                                     [&](const texture::LayoutNode& n) { return n.name == d.node; });
        if (it == model.layout.nodes.end())
            throw InvalidArgument("detail asked for node " + d.node + ", which layout " + options.layout + " lacks.");
        detailOf[static_cast<size_t>(it - model.layout.nodes.begin())] = &d;
    }
    shape::PdmOptions pdmOpt;
    pdmOpt.energy = options.energy;

    auto t0 = Clock::now();
    const std::vector<ShapeRow> rows = collectShapes(clips, options, model.corpus, report);
    report.stages.push_back({"shapes", since(t0)});

    t0 = Clock::now();
    std::vector<NodeWork> work = prepareMeshes(model.layout, rows, pdmOpt, options.scratchDir);
    report.stages.push_back({"meshes", since(t0)});

    t0 = Clock::now();
    std::vector<char> valid = spillTextures(clips, frames, rows, work, options.sampling, progress, model.corpus, report);
    report.stages.push_back({"textures", since(t0)});

    t0 = Clock::now();
    // Rows streamed per read: a PCA block, but never more than there are rows.
    const std::int64_t nRows = static_cast<std::int64_t>(rows.size());
    const int chunk = static_cast<int>(std::min<std::int64_t>(std::max(64, options.blockSize), std::max<std::int64_t>(nRows, 1)));
    normalisePhotometry(work, valid, chunk, threads);
    const std::vector<std::int64_t> used = keepUsableRows(work, valid, rows, model.corpus, report);
    report.stages.push_back({"photometric", since(t0)});

    t0 = Clock::now();
    buildTexturePcas(work, used, chunk, options, threads, progress);
    report.stages.push_back({"texture pca", since(t0)});

    t0 = Clock::now();
    runParallel(static_cast<int>(work.size()), threads, [&](int k) {
        buildAppearance(work[k], rows, used, pdmOpt, options.energy);
        findMeanings(work[k].model, rows, used);
        if (detailOf[static_cast<size_t>(k)]) buildDetailFromSpill(work[k], used, detailOf[static_cast<size_t>(k)]->options);
        work[k].spill.reset();
    });
    const std::int64_t N = static_cast<std::int64_t>(used.size());
    collectNodes(work, N, options.energy, model, report);
    report.stages.push_back({"appearance", since(t0)});

    report.framesUsed = N;
    model.corpus.framesSkipped = report.framesSkipped + report.framesNoFace;
    if (reportOut) *reportOut = report;
    return model;
}

}  // namespace hf::model
