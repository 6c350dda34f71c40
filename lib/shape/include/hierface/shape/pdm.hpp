// Point distribution model (thesis §4.1.1, docs/method.md §2): shapes aligned by
// generalised Procrustes, then PCA of the flattened aligned shapes,
//   x = x̄ + P b,   b = Pᵀ (x − x̄),
// keeping the fewest modes that explain `energy` of the variance, with each
// b_i limited to ±clampSd·√λ_i when generating.
//
// Thread safety: Pdm is immutable after construction; const methods may be
// called from several threads at once.
#pragma once

#include "hierface/io/model_file_fwd.hpp"
#include "hierface/shape/procrustes.hpp"
#include "hierface/stats/pca.hpp"

#include <string>
#include <vector>

namespace hf::shape {

struct PdmOptions {
    double energy = 0.98;    // variance kept (0, 1]
    int maxModes = 0;        // 0 = no bound
    double clampSd = 3.0;    // |b_i| <= clampSd·√λ_i when generating (> 0)
    bool alignScale = false; // generalised Procrustes with scale (see procrustes.hpp)
    // Also drop modes whose 1 s.d. moves the points by less than this (RMS
    // per point, shape units): a rigid part's aligned shapes vary only by
    // noise, and 98 % of noise is many useless modes. At least one mode is
    // always kept. 0 = off.
    double minPointSd = 0.0;
    // Throws hf::InvalidArgument naming the first bad field.
    void validate() const;
};

// A shape expressed in the model: image shape ≈ pose.apply(generate(b)).
struct PdmFit {
    Eigen::VectorXd b;   // clamped shape parameters
    Similarity pose;     // model frame -> image
    double residual = 0.0;  // Σ ‖pose(generate(b))_i − shape_i‖², pixels²
};

class Pdm {
public:
    Pdm() = default;  // empty; only assignable
    // Requires: at least 2 shapes of equal size (>= 2 points), finite
    // (else hf::InvalidArgument); hf::DataError when PCA cannot be fitted.
    static Pdm train(const std::vector<Shape2d>& shapes, const PdmOptions& options = {});
    // From stored parts. Requires pca.dims() even and >= 4 (else
    // hf::InvalidArgument).
    Pdm(stats::PcaModel pca, double clampSd, bool alignScale);

    int points() const { return pca_.dims() / 2; }
    int modes() const { return pca_.modes(); }
    const stats::PcaModel& pca() const { return pca_; }
    const Eigen::VectorXd& mean() const { return pca_.mean(); }  // flattened x̄
    Shape2d meanShape() const;
    double clampSd() const { return clampSd_; }
    bool alignScale() const { return alignScale_; }
    // clampSd·√λ_i per mode.
    const Eigen::VectorXd& limits() const { return limits_; }

    // Limits every b_i to ±limits()(i) in place; no allocation.
    void clamp(Eigen::Ref<Eigen::VectorXd> b) const;
    // x̄ + P·clamp(b) as a shape. Requires b.size() == modes().
    Shape2d generate(const Eigen::VectorXd& b) const;
    // x = x̄ + P b (b used as given, caller clamps) into a caller-owned
    // 2n-vector; no allocation (for the tracker's inner loop).
    void generateFlat(const Eigen::Ref<const Eigen::VectorXd>& b, Eigen::Ref<Eigen::VectorXd> x) const;

    // Fits shape (same point count) by alternating a Procrustes pose (with
    // scale when alignScale()) and a projection onto the modes, clamped.
    PdmFit fit(const Shape2d& shape, int iterations = 5) const;

    // Datasets mean, basis, eigenvalues + attributes under `group`
    // (created/replaced by the caller's resetGroup or below it).
    void save(io::ModelWriter& writer, const std::string& group) const;
    // Throws hf::FormatError when the group is missing or inconsistent.
    static Pdm load(const io::ModelReader& reader, const std::string& group);

private:
    stats::PcaModel pca_;
    double clampSd_ = 3.0;
    bool alignScale_ = false;
    Eigen::VectorXd limits_;
};

}  // namespace hf::shape
