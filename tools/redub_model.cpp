// The model side of `hierface redub`: loading it once, the region of its
// speech-driven nodes, and how well a background's face fits it.
#include "redub.hpp"

#include "cli.hpp"
#include "model_input.hpp"

#include "hierface/core/error.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/render/compositor.hpp"
#include "hierface/texture/photometric.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hf::cli {

RedubModel loadRedubModel(const std::string& path)
{
    RedubModel m;
    m.path = path;
    m.appearance = loadAppearanceModel(path);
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

Fit parseFit(const std::string& name)
{
    if (name == "hold") return Fit::Hold;
    if (name == "loop") return Fit::Loop;
    if (name == "trim") return Fit::Trim;
    throw UsageError("--fit must be hold, loop or trim, not '" + name + "'");
}

double backgroundResidualRatio(const RedubModel& m, const std::string& video, const std::vector<Landmarks>& lm,
                               int samples)
{
    const model::NodeModel& node = m.appearance->nodes[size_t(m.speechNodes.front())];
    const double training = node.grey.totalVariance() - node.grey.eigenvalues().sum();
    std::vector<size_t> faces;
    for (size_t i = 0; i < lm.size(); ++i)
        if (lm[i].allFinite()) faces.push_back(i);
    if (faces.empty() || !(training > 1e-9 * node.grey.totalVariance())) return std::numeric_limits<double>::quiet_NaN();
    std::vector<size_t> pick;
    const size_t n = std::min(faces.size(), size_t(samples));
    for (size_t k = 0; k < n; ++k) pick.push_back(faces[k * faces.size() / n]);

    gst::VideoReader reader(video);
    cv::Mat bgr;
    double pts = 0;
    std::vector<double> ratios;
    for (size_t i = 0, next = 0; next < pick.size() && reader.next(bgr, pts); ++i) {
        if (i != pick[next]) continue;
        ++next;
        try {
            const model::NodeAnalysis a = node.analyse(bgr, model::extendedShape(lm[i]), m.appearance->sampling);
            const Eigen::VectorXd g = texture::normaliseSample(a.y.cast<double>(), node.greyReference).g;
            const Eigen::VectorXd r = g - node.grey.reconstruct(a.bg.cast<float>()).cast<double>();
            ratios.push_back(r.squaredNorm() / training);
        } catch (const DataError&) {
            ratios.push_back(std::numeric_limits<double>::infinity());  // nothing like the model
        }
    }
    if (ratios.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::nth_element(ratios.begin(), ratios.begin() + std::ptrdiff_t(ratios.size() / 2), ratios.end());
    return ratios[ratios.size() / 2];
}

}  // namespace hf::cli
