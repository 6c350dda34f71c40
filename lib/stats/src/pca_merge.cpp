// Eigenspace merging (Hall, Marshall & Martin 2000; docs/method.md §6).
//
// With Φ = [U_X, ν] orthonormal and ν spanning what [U_Y, d] adds to U_X,
// Φᵀ C Φ is computed from small products only:
//   Φᵀ U_X = [I; 0],  Φᵀ U_Y = [A; B],  Φᵀ d = [a; b]
// where [A a] = U_Xᵀ[U_Y d] and [B b] = νᵀ[U_Y d], with ν built from the
// residual's small Gram matrix. Nothing bigger than D × (modes + 1) is ever formed.
#include "hierface/core/error.hpp"
#include "hierface/stats/pca.hpp"
#include "pca_internal.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace hf::stats {

namespace detail {

namespace {

// A residual direction shorter than this (the columns of [U_Y, d/|d|] have
// unit length) is round-off after two projections: it is dropped.
constexpr double kResidualTolerance = 1e-8;

}  // namespace

Eigenspace mergeEigenspaces(const PcaModel& x, Eigenspace&& y, double energy, int maxModes,
                            Eigen::MatrixXd& workspace)
{
    const Eigen::Index dims = x.dims();
    const Eigen::Index p = x.modes();
    const Eigen::Index q = y.eigenvalues.size();
    const double nx = static_cast<double>(x.count());
    const double ny = static_cast<double>(y.count);
    const double n = nx + ny;
    const Eigen::MatrixXd& ux = x.basis();

    Eigenspace z;
    z.count = x.count() + y.count;
    z.mean = (nx / n) * x.mean() + (ny / n) * y.mean;
    const Eigen::VectorXd d = x.mean() - y.mean;
    const double dNorm = d.norm();
    const double cross = nx * ny / (n * n);
    z.totalVariance = (nx / n) * x.totalVariance() + (ny / n) * y.totalVariance +
                      cross * dNorm * dNorm;

    // H = [U_Y, d/|d|], then its part orthogonal to U_X, projected twice
    // because one classical Gram–Schmidt pass loses orthogonality when U_Y
    // nearly lies in span(U_X), which is the usual case for blocks of one
    // distribution.
    const Eigen::Index h = q + (dNorm > 0.0 ? 1 : 0);
    if (workspace.rows() != dims || workspace.cols() < h) workspace.resize(dims, h);
    Eigen::Ref<Eigen::MatrixXd> hm = workspace.leftCols(h);
    hm.leftCols(q) = y.basis;
    if (h > q) hm.col(q) = d / dNorm;
    y.basis.resize(0, 0);  // no longer needed: free it before ν is built

    Eigen::MatrixXd coeff = ux.transpose() * hm;  // p × h
    hm.noalias() -= ux * coeff;
    const Eigen::MatrixXd second = ux.transpose() * hm;
    hm.noalias() -= ux * second;
    coeff += second;

    // ν: an orthonormal basis of the residual H, from the eigen-decomposition
    // of the small Gram matrix HᵀH (GEMM-bound, unlike a column-pivoted
    // Householder QR of a D × h matrix, which runs at matrix-vector speed):
    // ν = H W Σ^-½ over the eigenvalues above the tolerance, then the same
    // step once more on ν so it is orthonormal to rounding. νᵀH follows.
    Eigen::Index r = 0;
    Eigen::MatrixXd nu(dims, 0);
    Eigen::MatrixXd rTop(0, h);  // νᵀH
    if (h > 0) {
        nu = hm;
        for (int pass = 0; pass < 2 && nu.cols() > 0; ++pass) {
            Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(nu.cols(), nu.cols());
            gram.selfadjointView<Eigen::Lower>().rankUpdate(nu.transpose());
            Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ge(gram);
            if (ge.info() != Eigen::Success)
                throw DataError("the residual basis of an eigenspace merge could not be built.");
            const double floor = kResidualTolerance * kResidualTolerance;
            Eigen::Index keep = 0;
            while (keep < gram.cols() && ge.eigenvalues()(gram.cols() - 1 - keep) > floor) ++keep;
            const Eigen::MatrixXd w = ge.eigenvectors().rightCols(keep) *
                                      ge.eigenvalues().tail(keep).cwiseSqrt().cwiseInverse().asDiagonal();
            nu = (nu * w).eval();
        }
        r = nu.cols();
        rTop = nu.transpose() * hm;
    }

    // Φᵀ C Φ, m × m with m = p + r.
    const Eigen::Index m = p + r;
    Eigen::MatrixXd phiY(m, q);  // Φᵀ U_Y
    phiY.topRows(p) = coeff.leftCols(q);
    phiY.bottomRows(r) = rTop.leftCols(q);
    Eigen::MatrixXd small = Eigen::MatrixXd::Zero(m, m);
    small.topLeftCorner(p, p).diagonal() = (nx / n) * x.eigenvalues();
    small.noalias() += phiY * ((ny / n) * y.eigenvalues).asDiagonal() * phiY.transpose();
    if (h > q) {
        Eigen::VectorXd phiD(m);  // Φᵀ d
        phiD.head(p) = dNorm * coeff.col(q);
        phiD.tail(r) = dNorm * rTop.col(q);
        small.noalias() += cross * phiD * phiD.transpose();
    }

    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(small);
    if (eig.info() != Eigen::Success)
        throw DataError("the eigen-decomposition of a " + std::to_string(m) + " × " +
                        std::to_string(m) + " eigenspace-merge matrix did not converge.");
    const Eigen::VectorXd lambda = eig.eigenvalues().reverse();
    int k = 0;
    if (m > 0 && lambda(0) > 0.0)
        while (k < m && lambda(k) > kZeroEigenvalue * lambda(0)) ++k;
    z.eigenvalues = lambda.head(k);
    k = modesForEnergy(z.eigenvalues, z.totalVariance, energy, maxModes);
    z.eigenvalues.conservativeResize(k);

    const Eigen::MatrixXd rot = eig.eigenvectors().rightCols(k).rowwise().reverse();
    z.basis.noalias() = ux * rot.topRows(p);
    z.basis.noalias() += nu * rot.bottomRows(r);
    return z;
}

}  // namespace detail

PcaModel mergePca(const PcaModel& a, const PcaModel& b, const PcaOptions& options)
{
    detail::validateOptions(options);
    if (a.count() < 1 || b.count() < 1)
        throw InvalidArgument("cannot merge an empty PCA model (count " +
                              std::to_string(a.count() < 1 ? a.count() : b.count()) + ").");
    if (a.dims() != b.dims())
        throw InvalidArgument("cannot merge PCA models of " + std::to_string(a.dims()) +
                              " and " + std::to_string(b.dims()) + " dimensions.");
    // The model with more modes keeps its basis; the other one's is projected.
    const PcaModel& x = a.modes() >= b.modes() ? a : b;
    const PcaModel& y = a.modes() >= b.modes() ? b : a;
    Eigen::MatrixXd workspace;
    return detail::toModel(detail::mergeEigenspaces(x, detail::toEigenspace(y), options.energy,
                                                    options.maxModes, workspace));
}

}  // namespace hf::stats
