// SamModel in the model container (docs/file-formats.md "/synth"):
//   <group> attributes version, clusters (kept), energy, joint_energy,
//           restarts, iterations, regularisation, median_width, seed,
//           appearance_dims, speech_dims
//   <group>/speech              the clusters' speech Gaussians (gaussian_io.hpp)
//   <group>/cluster_<r>/mean    ā_r (d + S), <group>/cluster_<r>/basis A_r
#include "hierface/speech2face/sam.hpp"

#include "gaussian_io.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

namespace hf::speech2face {

namespace {
constexpr int kSamVersion = 1;
}

void SamModel::save(io::ModelWriter& w, const std::string& g) const
{
    w.resetGroup(g);
    w.setAttribute(g, "version", std::int64_t(kSamVersion));
    w.setAttribute(g, "clusters", std::int64_t(clusters_.size()));
    w.setAttribute(g, "energy", options_.energy);
    w.setAttribute(g, "joint_energy", options_.jointEnergy);
    w.setAttribute(g, "restarts", std::int64_t(options_.restarts));
    w.setAttribute(g, "iterations", std::int64_t(options_.iterations));
    w.setAttribute(g, "regularisation", options_.regularisation);
    w.setAttribute(g, "median_width", std::int64_t(options_.medianWidth));
    w.setAttribute(g, "seed", std::int64_t(options_.seed));
    w.setAttribute(g, "appearance_dims", std::int64_t(appearanceDims_));
    w.setAttribute(g, "speech_dims", std::int64_t(speechDims_));
    std::vector<stats::Gaussian> speech;
    for (const auto& c : clusters_) speech.push_back(c.speech);
    w.resetGroup(g + "/speech");
    detail::saveGaussians(w, g + "/speech", speech);
    for (size_t r = 0; r < clusters_.size(); ++r) {
        const std::string c = g + "/cluster_" + std::to_string(r);
        w.resetGroup(c);
        w.writeVector(c + "/mean", clusters_[r].jointMean);
        w.writeMatrix(c + "/basis", clusters_[r].jointBasis);
    }
}

SamModel SamModel::load(const io::ModelReader& r, const std::string& g)
{
    r.require(g);
    auto fail = [&](const std::string& msg) { return FormatError(withPath(r.path(), "group " + g + ": " + msg)); };
    const std::int64_t version = r.intAttribute(g, "version");
    if (version != kSamVersion)
        throw fail("unknown SAM version " + std::to_string(version) + " (this build reads " + std::to_string(kSamVersion) + ").");
    SamModel m;
    const int k = static_cast<int>(r.intAttribute(g, "clusters"));
    m.options_.clusters = k;
    m.options_.energy = r.doubleAttribute(g, "energy");
    m.options_.jointEnergy = r.doubleAttribute(g, "joint_energy");
    m.options_.restarts = static_cast<int>(r.intAttribute(g, "restarts"));
    m.options_.iterations = static_cast<int>(r.intAttribute(g, "iterations"));
    m.options_.regularisation = r.doubleAttribute(g, "regularisation");
    m.options_.medianWidth = static_cast<int>(r.intAttribute(g, "median_width"));
    m.options_.seed = static_cast<std::uint64_t>(r.intAttribute(g, "seed"));
    m.appearanceDims_ = static_cast<int>(r.intAttribute(g, "appearance_dims"));
    m.speechDims_ = static_cast<int>(r.intAttribute(g, "speech_dims"));
    try {
        m.options_.validate();
    } catch (const InvalidArgument& e) {
        throw fail(e.what());
    }
    if (m.appearanceDims_ < 1 || m.speechDims_ < 1) throw fail("the appearance and speech dimensions must be positive.");
    const int joint = m.appearanceDims_ + m.speechDims_;
    auto speech = detail::loadGaussians(r, g + "/speech", k, m.speechDims_);
    for (int c = 0; c < k; ++c) {
        const std::string cg = g + "/cluster_" + std::to_string(c);
        Cluster cl;
        cl.speech = std::move(speech[static_cast<size_t>(c)]);
        cl.jointMean = r.readVector(cg + "/mean", joint);
        cl.jointBasis = r.readMatrix(cg + "/basis", joint, -1);
        if (cl.jointBasis.cols() < 1 || !cl.jointBasis.allFinite() || !cl.jointMean.allFinite())
            throw fail("cluster " + std::to_string(c) + " is empty or holds non-finite values.");
        m.clusters_.push_back(std::move(cl));
    }
    m.prepare();
    return m;
}

}  // namespace hf::speech2face
