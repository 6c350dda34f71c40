#include "hierface/model/texture_model.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

namespace hf::model {

TextureModel::TextureModel(const stats::PcaModel& pca)
    : mean_(pca.mean().cast<float>()),
      basis_(io::FloatTable(io::RowMatrix<float>(pca.basis().cast<float>()))),
      eigenvalues_(pca.eigenvalues()),
      totalVariance_(pca.totalVariance()),
      count_(pca.count())
{
}

double TextureModel::keptEnergy() const
{
    return totalVariance_ > 0 ? eigenvalues_.sum() / totalVariance_ : 1.0;
}

Eigen::VectorXf TextureModel::project(const Eigen::Ref<const Eigen::VectorXf>& x) const
{
    if (x.size() != dims())
        throw InvalidArgument("texture model: " + std::to_string(x.size()) + " values for " + std::to_string(dims()) + " pixels.");
    return basis().transpose() * (x - mean_);
}

Eigen::VectorXf TextureModel::reconstruct(const Eigen::Ref<const Eigen::VectorXf>& b) const
{
    if (b.size() != modes())
        throw InvalidArgument("texture model: " + std::to_string(b.size()) + " parameters for " + std::to_string(modes()) + " modes.");
    Eigen::VectorXf x = mean_;
    x.noalias() += basis() * b;
    return x;
}

void TextureModel::save(io::ModelWriter& w, const std::string& group) const
{
    w.writeVector(group + "/mean", mean_.cast<double>(), true);
    w.writeMatrix(group + "/basis", basis().cast<double>(), true);
    w.writeVector(group + "/eigenvalues", eigenvalues_);
    w.setAttribute(group, "total_variance", totalVariance_);
    w.setAttribute(group, "count", count_);
}

TextureModel TextureModel::load(const io::ModelReader& r, const std::string& group)
{
    r.require(group);
    TextureModel m;
    m.mean_ = r.readVector(group + "/mean").cast<float>();
    m.eigenvalues_ = r.readVector(group + "/eigenvalues");
    m.totalVariance_ = r.doubleAttribute(group, "total_variance");
    m.count_ = r.intAttribute(group, "count");
    const auto bad = [&](const std::string& what) {
        return FormatError(withPath(r.path(), "PCA model " + group + " is inconsistent: " + what));
    };
    // The checks of stats::PcaModel that need no basis.
    if (m.mean_.size() == 0) throw bad("it has no dimensions.");
    for (Eigen::Index k = 0; k < m.eigenvalues_.size(); ++k)
        if (!(m.eigenvalues_(k) >= 0) || (k > 0 && m.eigenvalues_(k) > m.eigenvalues_(k - 1)))
            throw bad("its eigenvalues are not non-negative and descending.");
    if (!(m.totalVariance_ >= 0) || m.count_ < 1) throw bad("its total variance or count is invalid.");
    m.basis_ = io::LazyTable<float>(r, group + "/basis", m.dims(), m.modes());
    return m;
}

}  // namespace hf::model
