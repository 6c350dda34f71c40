#include "hierface/io/pca_io.hpp"

#include "hierface/core/error.hpp"

namespace hf::io {

void savePca(ModelWriter& writer, const std::string& group, const stats::PcaModel& pca, bool asFloat32)
{
    writer.writeVector(group + "/mean", pca.mean(), asFloat32);
    writer.writeMatrix(group + "/basis", pca.basis(), asFloat32);
    writer.writeVector(group + "/eigenvalues", pca.eigenvalues());
    writer.setAttribute(group, "total_variance", pca.totalVariance());
    writer.setAttribute(group, "count", static_cast<std::int64_t>(pca.count()));
}

stats::PcaModel loadPca(const ModelReader& reader, const std::string& group)
{
    reader.require(group);
    Eigen::VectorXd mean = reader.readVector(group + "/mean");
    Eigen::VectorXd ev = reader.readVector(group + "/eigenvalues");
    Eigen::MatrixXd basis =
        reader.readMatrix(group + "/basis", static_cast<int>(mean.size()), static_cast<int>(ev.size()));
    const double total = reader.doubleAttribute(group, "total_variance");
    const std::int64_t count = reader.intAttribute(group, "count");
    try {
        return stats::PcaModel(std::move(mean), std::move(basis), std::move(ev), total, count);
    } catch (const InvalidArgument& e) {
        throw FormatError(withPath(reader.path(), "PCA model " + group + " is inconsistent: " + e.what()));
    }
}

}  // namespace hf::io
