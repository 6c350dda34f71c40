#include "detail_stage.hpp"

#include "cli.hpp"
#include "model_input.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/progress.hpp"
#include "hierface/core/text.hpp"
#include "hierface/gst/media_reader.hpp"

#include <cstdio>
#include <map>
#include <memory>

namespace hf::cli {

std::vector<DetailNodeSpec> parseDetailNodes(const std::string& list, const model::DetailOptions& base)
{
    try {
        base.validate();
    } catch (const InvalidArgument& e) {
        throw UsageError(e.what());
    }
    std::vector<DetailNodeSpec> specs;
    for (const auto& item : splitCommas(list, EmptyFields::Skip)) {
        // NAME[:STRIDE[:GAIN]]: a larger node can afford fewer frames, and
        // each node is rendered at the strength measured for it.
        DetailNodeSpec s;
        s.options = base;
        const auto colon = item.find(':');
        s.node = item.substr(0, colon);
        if (colon != std::string::npos) {
            const auto second = item.find(':', colon + 1);
            try {
                s.options.stride =
                    std::stoi(item.substr(colon + 1, second == std::string::npos ? std::string::npos : second - colon - 1));
                if (second != std::string::npos) s.options.gain = std::stod(item.substr(second + 1));
            } catch (const std::exception&) {
                throw UsageError("--nodes: '" + item + "' is not NAME[:STRIDE[:GAIN]]");
            }
            try {
                s.options.validate();
            } catch (const InvalidArgument& e) {
                throw UsageError("--nodes: '" + item + "': " + e.what());
            }
        }
        specs.push_back(s);
    }
    if (specs.empty()) throw UsageError("--nodes names no node");
    return specs;
}

std::vector<DetailResult> buildDetailLayers(const model::SpeakerModel& m, const std::string& modelName,
                                            const std::vector<DetailNodeSpec>& specs,
                                            const std::set<std::string>& skipClips,
                                            const std::function<DetailClip(const std::string& id)>& clip)
{
    std::vector<std::unique_ptr<model::DetailBuilder>> builders;
    std::vector<DetailResult> results;
    for (const auto& s : specs) {
        const model::NodeModel* n = selectNodes(m, s.node, modelName).front();
        builders.push_back(std::make_unique<model::DetailBuilder>(*n, s.options));
        DetailResult r;
        r.node = m.find(n->name);
        results.push_back(std::move(r));
    }

    // Training frames by clip and video frame index.
    const auto& corpus = m.corpus;
    std::vector<std::map<int, int>> wanted(corpus.clipIds.size());
    for (size_t j = 0; j < corpus.frameClip.size(); ++j) {
        const size_t c = static_cast<size_t>(corpus.frameClip[j]);
        if (skipClips.count(corpus.clipIds[c])) continue;
        for (const auto& b : builders)
            if (b->wants(static_cast<int>(j))) {
                wanted[c][corpus.frameIndex[j]] = static_cast<int>(j);
                break;
            }
    }

    ProgressBar bar("detail", static_cast<long>(corpus.clipIds.size()), "clips");
    for (size_t c = 0; c < corpus.clipIds.size(); ++c) {
        if (wanted[c].empty()) continue;
        const DetailClip source = clip(corpus.clipIds[c]);
        gst::VideoReader reader(source.videoPath);
        cv::Mat bgr;
        double pts = 0;
        for (int f = 0; reader.next(bgr, pts); ++f) {
            const auto w = wanted[c].find(f);
            const size_t fi = static_cast<size_t>(f);
            if (w == wanted[c].end() || fi >= source.landmarks.size() || !source.landmarks[fi].allFinite()) continue;
            const shape::Shape2d ext = model::extendedShape(source.landmarks[fi]);
            for (auto& b : builders)
                if (b->wants(w->second)) b->add(w->second, bgr, ext);
        }
        bar.update(static_cast<long>(c + 1));
    }
    bar.finish();
    for (size_t k = 0; k < builders.size(); ++k) {
        results[k].layer = builders[k]->finish();
        results[k].skipped = builders[k]->skipped();
    }
    return results;
}

void printDetailLayer(const std::string& node, const DetailResult& r)
{
    std::printf("detail: node %s: %d training frames stored (%ld skipped as unlike the model), %.1f MB\n", node.c_str(),
                r.layer.rows(), r.skipped, r.layer.rows() * double(r.layer.pixels()) / 1e6);
}

}  // namespace hf::cli
