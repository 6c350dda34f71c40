// MlpRegression in the model container (docs/file-formats.md "/synth"):
//   <group> attributes version, networks, layers, context_frames, context_step,
//           output_scale, best_epoch, validation_loss, max_epochs, batch,
//           learning_rate, weight_decay, patience, seed, validation_every
//   <group>/input_mean, <group>/input_inv_sd    per input column (float32)
//   <group>/net_<k>/layer_<l>/weights (outputs × inputs), /bias   (float32)
#include "hierface/speech2face/mlp_regression.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

namespace hf::speech2face {

namespace {
constexpr int kMlpVersion = 1;
}

void MlpRegression::save(io::ModelWriter& w, const std::string& g) const
{
    w.resetGroup(g);
    w.setAttribute(g, "version", std::int64_t(kMlpVersion));
    w.setAttribute(g, "networks", std::int64_t(nets_.size()));
    w.setAttribute(g, "layers", std::int64_t(nets_.front().layers().size()));
    w.setAttribute(g, "context_frames", std::int64_t(options_.context.frames));
    w.setAttribute(g, "context_step", std::int64_t(options_.context.step));
    w.setAttribute(g, "output_scale", double(outputScale_));
    w.setAttribute(g, "best_epoch", std::int64_t(bestEpoch_));
    w.setAttribute(g, "validation_loss", validationLoss_);
    w.setAttribute(g, "max_epochs", std::int64_t(options_.net.maxEpochs));
    w.setAttribute(g, "batch", std::int64_t(options_.net.batch));
    w.setAttribute(g, "learning_rate", options_.net.learningRate);
    w.setAttribute(g, "weight_decay", options_.net.weightDecay);
    w.setAttribute(g, "patience", std::int64_t(options_.net.patience));
    w.setAttribute(g, "seed", std::int64_t(options_.net.seed));
    w.setAttribute(g, "validation_every", std::int64_t(options_.validationEvery));
    w.writeVector(g + "/input_mean", inputMean_.transpose().cast<double>(), true);
    w.writeVector(g + "/input_inv_sd", inputInvSd_.transpose().cast<double>(), true);
    for (size_t k = 0; k < nets_.size(); ++k) {
        const std::string ng = g + "/net_" + std::to_string(k);
        w.resetGroup(ng);
        for (size_t l = 0; l < nets_[k].layers().size(); ++l) {
            const std::string lg = ng + "/layer_" + std::to_string(l);
            w.resetGroup(lg);
            w.writeMatrix(lg + "/weights", nets_[k].layers()[l].weights.cast<double>(), true);
            w.writeVector(lg + "/bias", nets_[k].layers()[l].bias.cast<double>(), true);
        }
    }
}

MlpRegression MlpRegression::load(const io::ModelReader& r, const std::string& g)
{
    r.require(g);
    auto fail = [&](const std::string& msg) { return FormatError(withPath(r.path(), "group " + g + ": " + msg)); };
    const std::int64_t version = r.intAttribute(g, "version");
    if (version != kMlpVersion)
        throw fail("unknown MLP version " + std::to_string(version) + " (this build reads " + std::to_string(kMlpVersion) + ").");
    MlpRegression m;
    m.options_.context.frames = static_cast<int>(r.intAttribute(g, "context_frames"));
    m.options_.context.step = static_cast<int>(r.intAttribute(g, "context_step"));
    m.options_.net.maxEpochs = static_cast<int>(r.intAttribute(g, "max_epochs"));
    m.options_.net.batch = static_cast<int>(r.intAttribute(g, "batch"));
    m.options_.net.learningRate = r.doubleAttribute(g, "learning_rate");
    m.options_.net.weightDecay = r.doubleAttribute(g, "weight_decay");
    m.options_.net.patience = static_cast<int>(r.intAttribute(g, "patience"));
    m.options_.net.seed = static_cast<std::uint64_t>(r.intAttribute(g, "seed"));
    m.options_.validationEvery = static_cast<int>(r.intAttribute(g, "validation_every"));
    m.outputScale_ = static_cast<float>(r.doubleAttribute(g, "output_scale"));
    m.bestEpoch_ = static_cast<int>(r.intAttribute(g, "best_epoch"));
    m.validationLoss_ = r.doubleAttribute(g, "validation_loss");
    const std::int64_t networks = r.intAttribute(g, "networks"), layers = r.intAttribute(g, "layers");
    if (layers < 2 || layers > 64) throw fail("an MLP needs 2 to 64 layers; this one claims " + std::to_string(layers) + ".");
    m.options_.ensemble = static_cast<int>(networks);
    for (std::int64_t k = 0; k < networks && k < 32; ++k) {
        std::vector<stats::MlpLayer> net;
        m.options_.net.hidden.clear();
        for (std::int64_t l = 0; l < layers; ++l) {
            const std::string lg = g + "/net_" + std::to_string(k) + "/layer_" + std::to_string(l);
            stats::MlpLayer L;
            L.weights = r.readMatrixFloat(lg + "/weights");
            L.bias = r.readVector(lg + "/bias", static_cast<int>(L.weights.rows())).cast<float>();
            if (l + 1 < layers) m.options_.net.hidden.push_back(static_cast<int>(L.weights.rows()));
            net.push_back(std::move(L));
        }
        try {
            m.nets_.emplace_back(std::move(net));
        } catch (const InvalidArgument& e) {
            throw fail("network " + std::to_string(k) + ": " + e.what());
        }
        if (m.nets_.back().inputDims() != m.nets_.front().inputDims() ||
            m.nets_.back().outputDims() != m.nets_.front().outputDims())
            throw fail("its networks take or give different numbers of values.");
    }
    try {
        m.options_.validate();
    } catch (const InvalidArgument& e) {
        throw fail(e.what());
    }
    const int S = m.nets_.front().inputDims();
    m.inputMean_ = r.readVector(g + "/input_mean", S).cast<float>().transpose();
    m.inputInvSd_ = r.readVector(g + "/input_inv_sd", S).cast<float>().transpose();
    if (!m.inputMean_.allFinite() || !m.inputInvSd_.allFinite() || !std::isfinite(m.outputScale_) || !(m.outputScale_ > 0.0f))
        throw fail("its input standardisation or output scale is not finite and positive.");
    return m;
}

}  // namespace hf::speech2face
