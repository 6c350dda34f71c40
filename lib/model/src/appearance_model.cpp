#include "hierface/model/appearance_model.hpp"

#include "hierface/io/pca_io.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

#include <cmath>
#include <utility>

namespace hf::model {

AppearanceModel::AppearanceModel(stats::PcaModel combined, int shapeModes, int greyModes, double weight)
    : combined_(std::move(combined)), shapeModes_(shapeModes), greyModes_(greyModes), weight_(weight)
{
    if (shapeModes < 1 || greyModes < 1)
        throw InvalidArgument("an appearance model needs at least one shape and one grey-level mode.");
    if (!(weight > 0.0) || !std::isfinite(weight))
        throw InvalidArgument("the appearance model's shape weight must be finite and > 0.");
    if (combined_.dims() != shapeModes + greyModes)
        throw InvalidArgument("the appearance PCA has " + std::to_string(combined_.dims()) + " dims, expected " +
                              std::to_string(shapeModes + greyModes) + ".");
}

Eigen::VectorXd AppearanceModel::standardDeviations() const
{
    return combined_.eigenvalues().cwiseMax(0.0).cwiseSqrt();
}

Eigen::VectorXd AppearanceModel::toParams(const Eigen::Ref<const Eigen::VectorXd>& bx,
                                          const Eigen::Ref<const Eigen::VectorXd>& bg) const
{
    if (bx.size() != shapeModes_ || bg.size() != greyModes_)
        throw InvalidArgument("appearance parameters: expected " + std::to_string(shapeModes_) + " shape and " +
                              std::to_string(greyModes_) + " grey-level values.");
    Eigen::VectorXd b(shapeModes_ + greyModes_);
    b.head(shapeModes_) = weight_ * bx;
    b.tail(greyModes_) = bg;
    // The appearance PCA has zero mean by construction (b is centred), but
    // project through the stored mean so a model is used exactly as fitted.
    return combined_.basis().transpose() * (b - combined_.mean());
}

void AppearanceModel::fromParams(const Eigen::Ref<const Eigen::VectorXd>& c, Eigen::VectorXd& bx,
                                 Eigen::VectorXd& bg) const
{
    if (c.size() != modes())
        throw InvalidArgument("appearance parameters have " + std::to_string(c.size()) + " values, the model " +
                              std::to_string(modes()) + ".");
    const Eigen::VectorXd b = combined_.mean() + combined_.basis() * c;
    bx = b.head(shapeModes_) / weight_;
    bg = b.tail(greyModes_);
}

void AppearanceModel::save(io::ModelWriter& writer, const std::string& group) const
{
    io::savePca(writer, group, combined_, false);
    writer.setAttribute(group, "shape_modes", static_cast<std::int64_t>(shapeModes_));
    writer.setAttribute(group, "grey_modes", static_cast<std::int64_t>(greyModes_));
    writer.setAttribute(group, "shape_weight", weight_);
}

AppearanceModel AppearanceModel::load(const io::ModelReader& reader, const std::string& group)
{
    stats::PcaModel pca = io::loadPca(reader, group);
    const auto sm = reader.intAttribute(group, "shape_modes");
    const auto gm = reader.intAttribute(group, "grey_modes");
    const double w = reader.doubleAttribute(group, "shape_weight");
    try {
        return AppearanceModel(std::move(pca), static_cast<int>(sm), static_cast<int>(gm), w);
    } catch (const InvalidArgument& e) {
        throw FormatError(withPath(reader.path(), "appearance model " + group + ": " + e.what()));
    }
}

}  // namespace hf::model
