// Pieces shared by the PCA fits, the merge and the block builder. Private to
// lib/stats: the public face is hierface/stats/pca.hpp.
#pragma once

#include "hierface/stats/pca.hpp"

#include <Eigen/Core>
#include <cstdint>

namespace hf::stats::detail {

// An eigenspace model Ω = (μ, U, Λ, N) plus the exact trace of its
// covariance; a mutable PcaModel for the internals to move matrices through.
struct Eigenspace {
    Eigen::VectorXd mean;
    Eigen::MatrixXd basis;        // D × k, orthonormal columns
    Eigen::VectorXd eigenvalues;  // k, descending, all > 0
    double totalVariance = 0.0;
    std::int64_t count = 0;
};

// Throws hf::InvalidArgument unless the options are in range.
void validateOptions(const PcaOptions& options);
// Throws hf::InvalidArgument on an empty or non-finite data matrix, naming `what`.
void validateFinite(const Eigen::Ref<const Eigen::MatrixXd>& data, const char* what);

// Fits the eigenspace of the n samples G (D × n) already centred about
// `mean`, by SVD or by Turk–Pentland, keeping the non-zero modes that
// modesForEnergy(energy, maxModes) selects (Turk–Pentland maps back only those).
Eigenspace eigenspaceSvd(const Eigen::Ref<const Eigen::MatrixXd>& g, Eigen::VectorXd mean,
                         double energy, int maxModes);
Eigenspace eigenspaceTurkPentland(const Eigen::Ref<const Eigen::MatrixXd>& g, Eigen::VectorXd mean,
                                  double energy, int maxModes);
// Centres `block` (D × n) in place and fits it by shape (SVD when D < n).
Eigenspace eigenspaceOfBlock(Eigen::Ref<Eigen::MatrixXd> block, double energy, int maxModes);

// Number of leading eigenvalues reaching `energy` of `totalVariance`, capped by
// maxModes (0 = no cap). Uses the same ratio as PcaModel::keptEnergy().
int modesForEnergy(const Eigen::VectorXd& eigenvalues, double totalVariance, double energy,
                   int maxModes);

// Hall–Marshall–Martin merge of X and Y (disjoint samples). Y's basis is
// released as soon as it has been used. `workspace` is scratch space of at
// least D × (modes(Y) + 1) doubles if the caller has it (it is resized when
// smaller) so the block builder can lend its block buffer.
// The result keeps at most maxModes modes (0 = all) reaching `energy`.
Eigenspace mergeEigenspaces(const PcaModel& x, Eigenspace&& y, double energy, int maxModes,
                            Eigen::MatrixXd& workspace);

Eigenspace toEigenspace(const PcaModel& m);
// Normalises signs and wraps into a model.
PcaModel toModel(Eigenspace&& e);

}  // namespace hf::stats::detail
