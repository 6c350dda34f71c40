// The model side of `hierface redub`: loading it once, the region of its
// speech-driven nodes, and how well a background's face fits it.
#include "hierface/gst/redub_job.hpp"

#include "hierface/core/error.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/render/compositor.hpp"
#include "hierface/eval/face_fit.hpp"

#include <algorithm>

namespace hf::gst {

RedubModel loadRedubModel(const std::string& path)
{
    RedubModel m;
    m.path = path;
    m.appearance = model::loadAppearanceModel(path);
    const io::ModelReader reader(path);
    m.speech = audio::SpeechModel::load(reader);
    m.synth = speech2face::SynthModel::load(reader, m.speech);
    std::vector<int> points;
    for (const std::string& name : m.synth.nodes) {
        const int k = m.appearance->find(name);
        if (k < 0) throw FormatError(withPath(path, "/synth drives node \"" + name + "\", which the model lacks."));
        m.speechNodes.push_back(k);
        for (int p : m.appearance->nodes[size_t(k)].points)
            if (p < kNumLandmarks && std::find(points.begin(), points.end(), p) == points.end()) points.push_back(p);
    }
    std::sort(points.begin(), points.end());
    m.mouthRegion = render::regionText(points);
    return m;
}

double backgroundResidualRatio(const RedubModel& m, const std::string& video, const std::vector<Landmarks>& lm,
                               int samples)
{
    gst::VideoReader reader(video);
    return eval::footageFitRatio(m.appearance->nodes[size_t(m.speechNodes.front())], m.appearance->sampling, reader, lm,
                                 samples);
}

}  // namespace hf::gst
