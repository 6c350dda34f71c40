#include "gaussian_io.hpp"

#include "hierface/core/error.hpp"

namespace hf::speech2face::detail {

void saveGaussians(io::ModelWriter& w, const std::string& group, const std::vector<stats::Gaussian>& gaussians)
{
    const int k = static_cast<int>(gaussians.size());
    const int d = k > 0 ? gaussians.front().dims() : 0;
    Eigen::MatrixXd means(k, d), covs(static_cast<Eigen::Index>(k) * d, d);
    for (int j = 0; j < k; ++j) {
        means.row(j) = gaussians[static_cast<size_t>(j)].mean().transpose();
        covs.middleRows(static_cast<Eigen::Index>(j) * d, d) = gaussians[static_cast<size_t>(j)].covariance();
    }
    w.writeMatrix(group + "/means", means);
    w.writeMatrix(group + "/covariances", covs);
}

std::vector<stats::Gaussian> loadGaussians(const io::ModelReader& r, const std::string& group, int count, int dims)
{
    r.require(group);
    const Eigen::MatrixXd means = r.readMatrix(group + "/means", count, dims);
    const int k = static_cast<int>(means.rows()), d = static_cast<int>(means.cols());
    const Eigen::MatrixXd covs = r.readMatrix(group + "/covariances", k * d, d);
    std::vector<stats::Gaussian> out;
    out.reserve(static_cast<size_t>(k));
    try {
        for (int j = 0; j < k; ++j)
            out.emplace_back(means.row(j).transpose(), covs.middleRows(static_cast<Eigen::Index>(j) * d, d));
    } catch (const Error& e) {
        throw FormatError(withPath(r.path(), "group " + group + " holds an unusable Gaussian: " + e.what()));
    }
    return out;
}

}  // namespace hf::speech2face::detail
