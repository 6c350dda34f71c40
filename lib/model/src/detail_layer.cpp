#include "hierface/model/detail_layer.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace hf::model {

DetailLayer::DetailLayer(std::vector<int> frames, io::Int8Rows residual, double step, double highPassSigma,
                         const Eigen::MatrixXf& keys, const Eigen::VectorXd& sd, double gain)
    : DetailLayer(std::move(frames), io::LazyTable<std::int8_t>(), static_cast<int>(residual.cols()), step, highPassSigma, keys,
                  sd, gain)
{
    if (residual.rows() != static_cast<Eigen::Index>(frames_.size()))
        throw InvalidArgument("detail layer: " + std::to_string(frames_.size()) + " frames, " +
                              std::to_string(residual.rows()) + " residual rows.");
    residual_ = io::LazyTable<std::int8_t>(io::Int8Table(std::move(residual)));
}

DetailLayer::DetailLayer(std::vector<int> frames, io::LazyTable<std::int8_t> residual, int pixels, double step,
                         double highPassSigma, const Eigen::MatrixXf& keys, const Eigen::VectorXd& sd, double gain)
    : frames_(std::move(frames)), residual_(std::move(residual)), pixels_(pixels), step_(step), highPassSigma_(highPassSigma),
      gain_(gain)
{
    if (!(gain > 0)) throw InvalidArgument("detail layer: the gain must be > 0.");
    const auto n = static_cast<Eigen::Index>(frames_.size());
    if (keys.rows() != n || keys.cols() != sd.size() || !(step > 0) || !(highPassSigma >= 0))
        throw InvalidArgument("detail layer: " + std::to_string(n) + " frames, " + std::to_string(keys.rows()) + " keys of " +
                              std::to_string(keys.cols()) +
                              " modes for " + std::to_string(sd.size()) + " s.d.; the step must be > 0.");
    for (size_t k = 1; k < frames_.size(); ++k)
        if (frames_[k] <= frames_[k - 1]) throw InvalidArgument("detail layer: the frame list is not ascending.");
    if ((sd.array() <= 0).any()) throw InvalidArgument("detail layer: a mode has no spread.");
    inverseSd_ = sd.cwiseInverse().cast<float>();
    keys_ = keys * inverseSd_.asDiagonal();
}

DetailLayer::Match DetailLayer::nearest(const Eigen::Ref<const Eigen::VectorXd>& c) const
{
    if (c.size() != keys_.cols())
        throw InvalidArgument("detail layer: " + std::to_string(c.size()) + " parameters for keys of " +
                              std::to_string(keys_.cols()) + " modes.");
    Match best;
    if (empty()) return best;
    const Eigen::RowVectorXf z = (c.cast<float>().cwiseProduct(inverseSd_)).transpose();
    const Eigen::Index m = keys_.cols();
    float bound = std::numeric_limits<float>::infinity();
    // The leading modes carry most of the distance: check the bound every
    // 16 modes so far rows are dropped early.
    for (Eigen::Index r = 0; r < keys_.rows(); ++r) {
        float d = 0;
        for (Eigen::Index j = 0; j < m && d < bound; j += 16) {
            const Eigen::Index len = std::min<Eigen::Index>(16, m - j);
            d += (keys_.row(r).segment(j, len) - z.segment(j, len)).squaredNorm();
        }
        if (d < bound) {
            bound = d;
            best.row = static_cast<int>(r);
        }
    }
    best.distance = std::sqrt(static_cast<double>(bound) / static_cast<double>(std::max<Eigen::Index>(m, 1)));
    return best;
}

double DetailLayer::distance(int row, const Eigen::Ref<const Eigen::VectorXd>& c) const
{
    if (row < 0 || row >= rows() || c.size() != keys_.cols())
        throw InvalidArgument("detail layer: no row " + std::to_string(row) + " or parameters of the wrong size.");
    const Eigen::RowVectorXf z = (c.cast<float>().cwiseProduct(inverseSd_)).transpose();
    return std::sqrt(static_cast<double>((keys_.row(row) - z).squaredNorm()) / static_cast<double>(std::max<Eigen::Index>(keys_.cols(), 1)));
}

void DetailLayer::addTo(int row, float weight, Eigen::Ref<Eigen::VectorXf> y) const
{
    if (row < 0 || row >= rows() || y.size() != pixels_)
        throw InvalidArgument("detail layer: row " + std::to_string(row) + " or a texture of " + std::to_string(y.size()) +
                              " pixels does not fit (" + std::to_string(rows()) + " rows of " + std::to_string(pixels_) + ").");
    y += (weight * static_cast<float>(step_)) * residual().row(row).transpose().cast<float>();
}

float detailWeight(double distance, double near, double far)
{
    if (!(distance < far)) return 0.0f;
    if (distance <= near) return 1.0f;
    return static_cast<float>((far - distance) / (far - near));
}

void DetailLayer::save(io::ModelWriter& w, const std::string& g) const
{
    w.resetGroup(g);
    w.setAttribute(g, "version", static_cast<std::int64_t>(kDetailFormatVersion));
    w.setAttribute(g, "step", step_);
    w.setAttribute(g, "high_pass_sigma", highPassSigma_);
    w.setAttribute(g, "gain", gain_);
    w.writeIntVector(g + "/frames", frames_);
    w.writeInt8Matrix(g + "/residual", residual());
}

DetailLayer DetailLayer::load(const io::ModelReader& r, const std::string& g, const io::FloatTable& trainingParams,
                              const Eigen::VectorXd& sd, int pixels)
{
    const auto bad = [&](const std::string& what) { return FormatError(withPath(r.path(), g + ": " + what + ".")); };
    const std::int64_t version = r.intAttribute(g, "version");
    if (version != kDetailFormatVersion)
        throw bad("the detail layer has version " + std::to_string(version) + "; this hierface reads version " +
                  std::to_string(kDetailFormatVersion));
    std::vector<int> frames = r.readIntVector(g + "/frames");
    io::LazyTable<std::int8_t> residual(r, g + "/residual", static_cast<int>(frames.size()), pixels);
    Eigen::MatrixXf keys(static_cast<Eigen::Index>(frames.size()), trainingParams.cols());
    for (size_t k = 0; k < frames.size(); ++k) {
        if (frames[k] < 0 || frames[k] >= trainingParams.rows())
            throw bad("it names training frame " + std::to_string(frames[k]) + " of " + std::to_string(trainingParams.rows()));
        keys.row(static_cast<Eigen::Index>(k)) = trainingParams.row(frames[k]);
    }
    try {
        return DetailLayer(std::move(frames), std::move(residual), pixels, r.doubleAttribute(g, "step"),
                           r.doubleAttribute(g, "high_pass_sigma"), keys, sd, r.hasAttribute(g, "gain") ? r.doubleAttribute(g, "gain") : 1.0);
    } catch (const InvalidArgument& e) {
        throw bad(e.what());
    }
}

}  // namespace hf::model
