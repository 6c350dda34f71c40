// PcaModel and the direct fits (SVD, Turk–Pentland).
#include "hierface/stats/pca.hpp"

#include "hierface/core/checks.hpp"
#include "hierface/core/error.hpp"
#include "pca_internal.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <cmath>
#include <string>
#include <utility>

namespace hf::stats {

namespace detail {

void validateOptions(const PcaOptions& options)
{
    requireFraction(options.energy, "PCA energy");
    requireFraction(options.workingEnergy, "PCA workingEnergy");
    requireAtLeast(options.maxModes, 0, "PCA maxModes");
    requireAtLeast(options.maxWorkingModes, 0, "PCA maxWorkingModes");
    requireAtLeast(options.blockSize, 1, "PCA blockSize");
}

void validateFinite(const Eigen::Ref<const Eigen::MatrixXd>& data, const char* what)
{
    if (data.rows() == 0)
        throw InvalidArgument(std::string(what) + " has zero dimensions.");
    if (!data.allFinite()) {
        for (Eigen::Index j = 0; j < data.cols(); ++j)
            for (Eigen::Index i = 0; i < data.rows(); ++i)
                if (!std::isfinite(data(i, j)))
                    throw InvalidArgument(std::string(what) + " has a non-finite value at row " +
                                          std::to_string(i) + ", column " + std::to_string(j) +
                                          ".");
    }
}

namespace {

// How many leading (descending) eigenvalues are not numerical zeros.
int nonZeroCount(const Eigen::VectorXd& descending)
{
    if (descending.size() == 0 || !(descending(0) > 0.0)) return 0;
    const double tol = kZeroEigenvalue * descending(0);
    int k = 0;
    while (k < descending.size() && descending(k) > tol) ++k;
    return k;
}

void normaliseSigns(Eigen::MatrixXd& basis)
{
    for (Eigen::Index j = 0; j < basis.cols(); ++j) {
        Eigen::Index imax = 0;
        basis.col(j).cwiseAbs().maxCoeff(&imax);
        if (basis(imax, j) < 0.0) basis.col(j) = -basis.col(j);
    }
}

void requireSamples(const Eigen::MatrixXd& data, const char* what)
{
    validateFinite(data, what);
    if (data.cols() < 2)
        throw DataError(std::string(what) + " has " + std::to_string(data.cols()) +
                        " sample(s); PCA needs at least two.");
}

}  // namespace

Eigenspace eigenspaceSvd(const Eigen::Ref<const Eigen::MatrixXd>& g, Eigen::VectorXd mean,
                         double energy, int maxModes)
{
    const double n = static_cast<double>(g.cols());
    Eigenspace e;
    e.count = g.cols();
    e.totalVariance = g.squaredNorm() / n;
    Eigen::BDCSVD<Eigen::MatrixXd> svd(g, Eigen::ComputeThinU);
    const Eigen::VectorXd lambda = svd.singularValues().array().square() / n;
    const int k = modesForEnergy(lambda.head(nonZeroCount(lambda)), e.totalVariance, energy,
                                 maxModes);
    e.eigenvalues = lambda.head(k);
    e.basis = svd.matrixU().leftCols(k);
    e.mean = std::move(mean);
    return e;
}

// D < n: eigenvectors of the D × D scatter matrix G Gᵀ (a symmetric rank
// update and a D × D eigen-solve, several times faster than a thin SVD of
// the D × n block at the sizes of a block build).
Eigenspace eigenspaceCovariance(const Eigen::Ref<const Eigen::MatrixXd>& g, Eigen::VectorXd mean,
                                double energy, int maxModes)
{
    const double n = static_cast<double>(g.cols());
    Eigenspace e;
    e.count = g.cols();
    e.totalVariance = g.squaredNorm() / n;
    Eigen::MatrixXd scatter = Eigen::MatrixXd::Zero(g.rows(), g.rows());
    scatter.selfadjointView<Eigen::Lower>().rankUpdate(g);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scatter);
    if (eig.info() != Eigen::Success)
        throw DataError("the eigen-decomposition of a " + std::to_string(g.rows()) + " × " +
                        std::to_string(g.rows()) + " scatter matrix did not converge.");
    const Eigen::VectorXd lambda = eig.eigenvalues().reverse().cwiseMax(0.0) / n;
    const int k = modesForEnergy(lambda.head(nonZeroCount(lambda)), e.totalVariance, energy,
                                 maxModes);
    e.eigenvalues = lambda.head(k);
    e.basis = eig.eigenvectors().rightCols(k).rowwise().reverse();
    e.mean = std::move(mean);
    return e;
}

Eigenspace eigenspaceTurkPentland(const Eigen::Ref<const Eigen::MatrixXd>& g,
                                  Eigen::VectorXd mean, double energy, int maxModes)
{
    const Eigen::Index n = g.cols();
    Eigenspace e;
    e.count = n;
    e.totalVariance = g.squaredNorm() / static_cast<double>(n);
    // L = GᵀG through a symmetric rank update: half the flops of a product.
    Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(n, n);
    gram.selfadjointView<Eigen::Lower>().rankUpdate(g.transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
    if (eig.info() != Eigen::Success)
        throw DataError("the Turk–Pentland eigen-decomposition of a " + std::to_string(n) + " × " +
                        std::to_string(n) + " Gram matrix did not converge.");
    // The solver sorts ascending; reverse into descending order.
    const Eigen::VectorXd lambda = eig.eigenvalues().reverse() / static_cast<double>(n);
    // Truncate before mapping back: G V costs D × n × k.
    const int k = modesForEnergy(lambda.head(nonZeroCount(lambda)), e.totalVariance, energy,
                                 maxModes);
    e.eigenvalues = lambda.head(k);
    e.basis.noalias() = g * eig.eigenvectors().rightCols(k).rowwise().reverse();
    for (int j = 0; j < k; ++j) e.basis.col(j) /= e.basis.col(j).norm();
    e.mean = std::move(mean);
    return e;
}

Eigenspace eigenspaceOfBlock(Eigen::Ref<Eigen::MatrixXd> block, double energy, int maxModes)
{
    Eigen::VectorXd mean = block.rowwise().mean();
    block.colwise() -= mean;
    if (block.rows() < block.cols())
        return eigenspaceCovariance(block, std::move(mean), energy, maxModes);
    return eigenspaceTurkPentland(block, std::move(mean), energy, maxModes);
}

int modesForEnergy(const Eigen::VectorXd& eigenvalues, double totalVariance, double energy,
                   int maxModes)
{
    int k = static_cast<int>(eigenvalues.size());
    if (totalVariance > 0.0) {
        double sum = 0.0;
        for (int i = 0; i < eigenvalues.size(); ++i) {
            sum += eigenvalues(i);
            if (sum / totalVariance >= energy) {
                k = i + 1;
                break;
            }
        }
    }
    if (maxModes > 0 && k > maxModes) k = maxModes;
    return k;
}

Eigenspace toEigenspace(const PcaModel& m)
{
    Eigenspace e;
    e.mean = m.mean();
    e.basis = m.basis();
    e.eigenvalues = m.eigenvalues();
    e.totalVariance = m.totalVariance();
    e.count = m.count();
    return e;
}

PcaModel toModel(Eigenspace&& e)
{
    normaliseSigns(e.basis);
    return PcaModel(std::move(e.mean), std::move(e.basis), std::move(e.eigenvalues),
                    e.totalVariance, e.count);
}

}  // namespace detail

PcaModel::PcaModel(Eigen::VectorXd mean, Eigen::MatrixXd basis, Eigen::VectorXd eigenvalues,
                   double totalVariance, std::int64_t count)
    : mean_(std::move(mean)), basis_(std::move(basis)), eigenvalues_(std::move(eigenvalues)),
      totalVariance_(totalVariance), count_(count)
{
    if (basis_.rows() != mean_.size() || basis_.cols() != eigenvalues_.size())
        throw InvalidArgument("PCA model parts disagree: mean has " +
                              std::to_string(mean_.size()) + " dimensions, basis is " +
                              std::to_string(basis_.rows()) + " × " +
                              std::to_string(basis_.cols()) + ", eigenvalues has " +
                              std::to_string(eigenvalues_.size()) + " entries.");
    if (count_ < 1)
        throw InvalidArgument("PCA model sample count " + std::to_string(count_) +
                              " must be at least 1.");
    if (!std::isfinite(totalVariance_) || totalVariance_ < 0.0)
        throw InvalidArgument("PCA model total variance " + std::to_string(totalVariance_) +
                              " is not a finite non-negative number.");
    for (Eigen::Index i = 0; i < eigenvalues_.size(); ++i)
        if (!std::isfinite(eigenvalues_(i)) || eigenvalues_(i) < 0.0 ||
            (i > 0 && eigenvalues_(i) > eigenvalues_(i - 1)))
            throw InvalidArgument("PCA model eigenvalue " + std::to_string(i) +
                                  " is negative, non-finite or out of descending order.");
}

double PcaModel::keptEnergy() const
{
    if (!(totalVariance_ > 0.0)) return 1.0;
    return eigenvalues_.sum() / totalVariance_;
}

Eigen::MatrixXd PcaModel::project(const Eigen::MatrixXd& x) const
{
    if (x.rows() != mean_.size())
        throw InvalidArgument("cannot project " + std::to_string(x.rows()) +
                              "-dimensional samples with a " + std::to_string(mean_.size()) +
                              "-dimensional PCA model.");
    return basis_.transpose() * (x.colwise() - mean_);
}

void PcaModel::project(const Eigen::Ref<const Eigen::VectorXd>& x,
                       Eigen::Ref<Eigen::VectorXd> b) const
{
    if (x.size() != mean_.size() || b.size() != eigenvalues_.size())
        throw InvalidArgument("cannot project a " + std::to_string(x.size()) +
                              "-vector into " + std::to_string(b.size()) +
                              " parameters with a " + std::to_string(mean_.size()) + "-D, " +
                              std::to_string(eigenvalues_.size()) + "-mode PCA model.");
    // Pᵀx − Pᵀμ instead of Pᵀ(x − μ): no temporary for the difference.
    b.noalias() = basis_.transpose() * x;
    b.noalias() -= basis_.transpose() * mean_;
}

Eigen::MatrixXd PcaModel::reconstruct(const Eigen::MatrixXd& b) const
{
    if (b.rows() != eigenvalues_.size())
        throw InvalidArgument("cannot reconstruct from " + std::to_string(b.rows()) +
                              " parameters with a " + std::to_string(eigenvalues_.size()) +
                              "-mode PCA model.");
    Eigen::MatrixXd x = basis_ * b;
    x.colwise() += mean_;
    return x;
}

PcaModel PcaModel::truncated(int k) const
{
    if (k < 0 || k > modes())
        throw InvalidArgument("cannot keep " + std::to_string(k) + " modes of a " +
                              std::to_string(modes()) + "-mode PCA model.");
    return PcaModel(mean_, basis_.leftCols(k), eigenvalues_.head(k), totalVariance_, count_);
}

PcaModel PcaModel::truncatedToEnergy(double energy, int maxModes) const
{
    if (!(energy > 0.0 && energy <= 1.0))
        throw InvalidArgument("PCA energy " + std::to_string(energy) + " is outside (0, 1].");
    if (maxModes < 0)
        throw InvalidArgument("PCA maxModes " + std::to_string(maxModes) + " is negative.");
    return truncated(detail::modesForEnergy(eigenvalues_, totalVariance_, energy, maxModes));
}

namespace {

Eigen::MatrixXd centredCopy(const Eigen::MatrixXd& data, Eigen::VectorXd& mean)
{
    mean = data.rowwise().mean();
    Eigen::MatrixXd g = data.colwise() - mean;
    return g;
}

// The checked, centred data through one eigenspace solver.
template <class Solver>
PcaModel fitCentred(const Eigen::MatrixXd& data, const PcaOptions& options, Solver solve)
{
    detail::validateOptions(options);
    detail::requireSamples(data, "the PCA data matrix");
    Eigen::VectorXd mean;
    const Eigen::MatrixXd g = centredCopy(data, mean);
    return detail::toModel(solve(g, std::move(mean), options.energy, options.maxModes));
}

}  // namespace

PcaModel fitPcaSvd(const Eigen::MatrixXd& data, const PcaOptions& options)
{
    return fitCentred(data, options, detail::eigenspaceSvd);
}

PcaModel fitPcaTurkPentland(const Eigen::MatrixXd& data, const PcaOptions& options)
{
    return fitCentred(data, options, detail::eigenspaceTurkPentland);
}

PcaModel fitPca(const Eigen::MatrixXd& data, const PcaOptions& options)
{
    detail::validateOptions(options);
    detail::requireSamples(data, "the PCA data matrix");
    Eigen::MatrixXd g = data;
    return detail::toModel(detail::eigenspaceOfBlock(g, options.energy, options.maxModes));
}

}  // namespace hf::stats
