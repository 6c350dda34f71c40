#include "hierface/shape/pdm.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hf::shape {

void PdmOptions::validate() const
{
    if (!(energy > 0.0 && energy <= 1.0))
        throw InvalidArgument("PDM energy must be in (0, 1], got " + std::to_string(energy) + ".");
    if (maxModes < 0) throw InvalidArgument("PDM maxModes must be >= 0, got " + std::to_string(maxModes) + ".");
    if (!(clampSd > 0.0)) throw InvalidArgument("PDM clampSd must be > 0, got " + std::to_string(clampSd) + ".");
    if (!(minPointSd >= 0.0))
        throw InvalidArgument("PDM minPointSd must be >= 0, got " + std::to_string(minPointSd) + ".");
}

Pdm::Pdm(stats::PcaModel pca, double clampSd, bool alignScale)
    : pca_(std::move(pca)), clampSd_(clampSd), alignScale_(alignScale)
{
    if (pca_.dims() < 4 || pca_.dims() % 2 != 0)
        throw InvalidArgument("a PDM needs an even model dimension >= 4 (x, y per point), got " +
                              std::to_string(pca_.dims()) + ".");
    if (!(clampSd_ > 0.0)) throw InvalidArgument("PDM clampSd must be > 0.");
    limits_ = clampSd_ * pca_.eigenvalues().cwiseMax(0.0).cwiseSqrt();
}

Pdm Pdm::train(const std::vector<Shape2d>& shapes, const PdmOptions& options)
{
    options.validate();
    GeneralisedProcrustesOptions g;
    g.withScale = options.alignScale;
    const GeneralisedProcrustesResult aligned = generalisedProcrustes(shapes, g);
    Eigen::MatrixXd data(2 * aligned.mean.rows(), static_cast<Eigen::Index>(shapes.size()));
    for (size_t i = 0; i < shapes.size(); ++i) data.col(static_cast<Eigen::Index>(i)) = flatten(aligned.aligned[i]);
    stats::PcaOptions po;
    po.energy = options.energy;
    po.maxModes = options.maxModes;
    stats::PcaModel pca = stats::fitPca(data, po);
    const double minEigenvalue = options.minPointSd * options.minPointSd * static_cast<double>(aligned.mean.rows());
    int keep = 0;
    while (keep < pca.modes() && pca.eigenvalues()(keep) >= minEigenvalue) ++keep;
    keep = std::max(keep, std::min(1, pca.modes()));
    if (keep < pca.modes()) pca = pca.truncated(keep);
    return Pdm(std::move(pca), options.clampSd, options.alignScale);
}

Shape2d Pdm::meanShape() const
{
    return unflatten(pca_.mean());
}

void Pdm::clamp(Eigen::Ref<Eigen::VectorXd> b) const
{
    b = b.cwiseMax(-limits_).cwiseMin(limits_);
}

Shape2d Pdm::generate(const Eigen::VectorXd& b) const
{
    if (b.size() != modes())
        throw InvalidArgument("PDM generate: b has " + std::to_string(b.size()) + " values, the model " +
                              std::to_string(modes()) + " modes.");
    Eigen::VectorXd bc = b;
    clamp(bc);
    return unflatten(pca_.mean() + pca_.basis() * bc);
}

void Pdm::generateFlat(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x) const
{
    x.noalias() = pca_.basis() * b;
    x += pca_.mean();
}

PdmFit Pdm::fit(const Shape2d& shape, int iterations) const
{
    if (shape.rows() != points())
        throw InvalidArgument("PDM fit: the shape has " + std::to_string(shape.rows()) + " points, the model " +
                              std::to_string(points()) + ".");
    PdmFit f;
    f.b = Eigen::VectorXd::Zero(modes());
    Shape2d model = meanShape();
    for (int it = 0; it < std::max(1, iterations); ++it) {
        // Pose: model frame -> image; then the image shape back in the
        // model frame gives the shape parameters.
        f.pose = procrustes(model, shape, alignScale_).transform;
        const Shape2d inModel = f.pose.inverse().apply(shape);
        f.b = pca_.basis().transpose() * (flatten(inModel) - pca_.mean());
        clamp(f.b);
        model = unflatten(pca_.mean() + pca_.basis() * f.b);
    }
    f.pose = procrustes(model, shape, alignScale_).transform;
    f.residual = (f.pose.apply(model) - shape).squaredNorm();
    return f;
}

void Pdm::save(io::ModelWriter& writer, const std::string& group) const
{
    writer.writeVector(group + "/mean", pca_.mean());
    writer.writeMatrix(group + "/basis", pca_.basis());
    writer.writeVector(group + "/eigenvalues", pca_.eigenvalues());
    writer.setAttribute(group, "total_variance", pca_.totalVariance());
    writer.setAttribute(group, "count", static_cast<std::int64_t>(pca_.count()));
    writer.setAttribute(group, "clamp_sd", clampSd_);
    writer.setAttribute(group, "align_scale", static_cast<std::int64_t>(alignScale_ ? 1 : 0));
}

Pdm Pdm::load(const io::ModelReader& reader, const std::string& group)
{
    reader.require(group);
    const Eigen::VectorXd mean = reader.readVector(group + "/mean");
    const Eigen::VectorXd ev = reader.readVector(group + "/eigenvalues");
    const Eigen::MatrixXd basis =
        reader.readMatrix(group + "/basis", static_cast<int>(mean.size()), static_cast<int>(ev.size()));
    const auto bad = [&](const std::string& what) {
        return FormatError(withPath(reader.path(), "PDM " + group + ": " + what + "."));
    };
    if (mean.size() < 4 || mean.size() % 2 != 0) throw bad("the mean needs an even length >= 4");
    const double total = reader.doubleAttribute(group, "total_variance");
    const std::int64_t count = reader.intAttribute(group, "count");
    const double clampSd = reader.doubleAttribute(group, "clamp_sd");
    const bool alignScale = reader.intAttribute(group, "align_scale") != 0;
    if (!(clampSd > 0.0)) throw bad("clamp_sd must be > 0");
    try {
        return Pdm(stats::PcaModel(mean, basis, ev, total, count), clampSd, alignScale);
    } catch (const InvalidArgument& e) {
        throw bad(e.what());
    }
}

}  // namespace hf::shape
