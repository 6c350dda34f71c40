// Principal component analysis, including the memory-efficient paths of
// docs/method.md §6: Turk–Pentland for N < D and eigenspace merging (Hall,
// Marshall & Martin 2000) for building a model block by block.
//
// Conventions: data matrices hold one SAMPLE PER COLUMN (D × N). The
// covariance is the population one, C = (1/N) Σ (x - μ)(x - μ)ᵀ, so that
// merged and direct models agree exactly.
//
// Numerical zeros: a mode whose eigenvalue is at most kZeroEigenvalue times
// the largest one carries no usable direction (Turk–Pentland recovers it as
// G V / ‖G V‖ from round-off) and is dropped by every fit and merge; its
// variance still counts in totalVariance().
//
// Sign convention: every basis column has its largest-magnitude component
// positive, so a fit is deterministic for given data.
//
// Errors: non-finite values, dimension mismatches and out-of-range options
// throw hf::InvalidArgument; fewer than two samples throws hf::DataError.
//
// Thread safety: PcaModel is a value type; const methods may be called from
// several threads at once. BlockPcaBuilder is not thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace hf::stats {

// Relative size below which an eigenvalue is a numerical zero (see above).
inline constexpr double kZeroEigenvalue = 1e-10;

struct PcaOptions {
    // Keep the fewest modes whose eigenvalues sum to at least this fraction
    // of the total variance (0 < energy <= 1).
    double energy = 0.98;
    // Upper bound on the number of modes kept (0 = no bound).
    int maxModes = 0;
    // Samples per block for BlockPcaBuilder / fitPcaBlockwise (>= 1).
    int blockSize = 1000;
    // The running model of BlockPcaBuilder is truncated after every merge to
    // this energy (should be >= energy; 1 keeps every non-zero mode) and to at
    // most maxWorkingModes modes (0 = blockSize). Variance cut here is lost to
    // the basis but still counted in totalVariance(), so keptEnergy() of the
    // final model stays honest. Peak memory is about
    // D × 2 (maxWorkingModes + blockSize) doubles (the block buffer doubles as
    // the merge's scratch space).
    double workingEnergy = 1.0;
    int maxWorkingModes = 0;
};

class PcaModel {
public:
    PcaModel() = default;  // empty (count 0); only assignable
    // Requires: basis D × k, eigenvalues k non-negative and descending,
    // totalVariance finite >= 0, count >= 1 (else hf::InvalidArgument).
    // The basis is taken as given (orthonormal columns are the caller's duty).
    PcaModel(Eigen::VectorXd mean, Eigen::MatrixXd basis, Eigen::VectorXd eigenvalues,
             double totalVariance, std::int64_t count);

    int dims() const { return static_cast<int>(mean_.size()); }   // D
    int modes() const { return static_cast<int>(eigenvalues_.size()); }  // k
    std::int64_t count() const { return count_; }   // N samples it was built from

    const Eigen::VectorXd& mean() const { return mean_; }
    const Eigen::MatrixXd& basis() const { return basis_; }  // D × k, orthonormal columns
    const Eigen::VectorXd& eigenvalues() const { return eigenvalues_; }  // descending
    // Variance of the data in all D directions (the trace of C), also the
    // part thrown away by truncation.
    double totalVariance() const { return totalVariance_; }
    // Fraction of the total variance the kept modes explain.
    double keptEnergy() const;

    // b = Pᵀ (x - μ); x is D × 1 or D × N (one sample per column).
    Eigen::MatrixXd project(const Eigen::MatrixXd& x) const;
    // Same for one sample into a caller-owned k-vector, without allocating
    // (for per-frame use).
    void project(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> b) const;
    // x = μ + P b; b is k × 1 or k × N.
    Eigen::MatrixXd reconstruct(const Eigen::MatrixXd& b) const;

    // Copy keeping the first `k` modes (k <= modes()).
    PcaModel truncated(int k) const;
    // Copy keeping the fewest modes reaching `energy` of totalVariance().
    PcaModel truncatedToEnergy(double energy, int maxModes = 0) const;

private:
    Eigen::VectorXd mean_;
    Eigen::MatrixXd basis_;
    Eigen::VectorXd eigenvalues_;
    double totalVariance_ = 0.0;
    std::int64_t count_ = 0;
};

// The direct fits require data D × N with D >= 1, N >= 2 and finite values,
// and valid options; they keep every non-zero mode, then truncate by
// options.energy and options.maxModes (blockSize and working* are unused).
//
// Direct PCA through the thin SVD of the centred data. Best when D is small.
PcaModel fitPcaSvd(const Eigen::MatrixXd& data, const PcaOptions& options = {});

// Turk–Pentland: eigen-decompose the N × N Gram matrix GᵀG and map its
// eigenvectors back, P_i = G V_i / ‖G V_i‖. Best when N < D.
PcaModel fitPcaTurkPentland(const Eigen::MatrixXd& data, const PcaOptions& options = {});

// Picks by shape: SVD when D < N, else Turk–Pentland.
PcaModel fitPca(const Eigen::MatrixXd& data, const PcaOptions& options = {});

// Merges two eigenspace models of disjoint sample sets into the model of
// their union (Hall, Marshall & Martin), truncated by `options`.
// Requires equal dims and count >= 1 for both (else hf::InvalidArgument).
// Ensures: count, mean and totalVariance are exact; the basis and
// eigenvalues are exact when neither input was truncated, otherwise those of
// the covariance the two truncated models describe.
PcaModel mergePca(const PcaModel& a, const PcaModel& b, const PcaOptions& options = {});

// Builds a model from samples fed in any number of chunks (thesis A.1.3):
// every blockSize samples are fitted on their own (SVD when D < blockSize,
// else Turk–Pentland) and merged into the running model. Memory is bounded
// by the block and the running model (see PcaOptions), never D × N. The
// result depends only on the sample order, not on how add() calls chunk it.
class BlockPcaBuilder {
public:
    // Requires dims >= 1 and valid options (else hf::InvalidArgument).
    explicit BlockPcaBuilder(int dims, const PcaOptions& options = {});
    // Adds samples (D × n, one per column; a VectorXd or a column block of a
    // bigger matrix binds without a copy). Throws hf::InvalidArgument on a
    // dimension mismatch or non-finite values (the samples are then not added).
    void add(const Eigen::Ref<const Eigen::MatrixXd>& samples);
    // Samples added since construction or the last finish().
    std::int64_t count() const;
    // Folds the last partial block in and returns the model truncated by
    // options.energy / maxModes; the builder is then empty again. Throws
    // hf::DataError when fewer than two samples were added.
    PcaModel finish();

private:
    void flushBlock();
    int dims_;
    PcaOptions options_;
    Eigen::MatrixXd block_;
    int filled_ = 0;
    PcaModel model_;
    bool haveModel_ = false;
};

// Convenience: block-wise PCA over the columns of `data` (same requirements
// as the direct fits).
PcaModel fitPcaBlockwise(const Eigen::MatrixXd& data, const PcaOptions& options = {});

}  // namespace hf::stats
